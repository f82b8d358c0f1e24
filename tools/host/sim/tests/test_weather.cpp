// Weather model: unit tests of the physics, and a trend harness on synthetic firings that
// checks the observations of Heinzler et al. 2019 the simulator is calibrated against
// (docs/simulation.md, "Measured trends", lists the numbers these tests print).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "lidarwx/sim/firing.hpp"
#include "lidarwx/sim/rng.hpp"
#include "lidarwx/sim/sensor_optics.hpp"
#include "lidarwx/sim/weather.hpp"

namespace lidarwx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr std::uint64_t kSeed = 20190609;

Firing firing_with(std::initializer_list<SimEcho> echoes) {
  Firing f;
  for (const SimEcho& e : echoes) {
    f.add(e);
  }
  return f;
}

bool same_echoes(const Firing& a, const Firing& b) {
  if (a.count != b.count || a.laser != b.laser || a.elevation_deg != b.elevation_deg ||
      a.azimuth_deg != b.azimuth_deg) {
    return false;
  }
  for (std::size_t i = 0; i < a.count; ++i) {
    const SimEcho& x = a.echoes[i];
    const SimEcho& y = b.echoes[i];
    if (x.range_m != y.range_m || x.intensity != y.intensity || x.source != y.source ||
        x.ground != y.ground) {
      return false;
    }
  }
  return true;
}

std::size_t count_source(const Firing& f, EchoSource s) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < f.count; ++i) {
    n += f.echoes[i].source == s ? 1U : 0U;
  }
  return n;
}

// ---- what the packet writer makes of a firing (dual return) -----------------------------
// Same rule as vlp16::set_dual_from_echoes on the byte-rounded values: last = farthest,
// strongest by intensity / range^2 (ties: nearer); when the strongest is the last, echo 1
// is the second strongest, or the same echo (an identical pair, counted as both).
struct Reported {
  double range_m = 0.0;
  double intensity = 0.0;  ///< the byte the packet carries
  EchoSource source = EchoSource::target;
};
struct DualReturns {
  bool any = false;
  bool identical = false;
  Reported echo1;
  Reported echo2;
};

Reported reported(const SimEcho& e) {
  return {std::round(e.range_m / 0.002) * 0.002, std::clamp(std::round(e.intensity), 0.0, 255.0),
          e.source};
}

bool stronger(const Reported& a, const Reported& b) {
  const double pa = a.intensity * b.range_m * b.range_m;
  const double pb = b.intensity * a.range_m * a.range_m;
  return pa > pb || (pa == pb && a.range_m < b.range_m);
}

DualReturns dual_returns(const Firing& f) {
  DualReturns out;
  std::array<Reported, kMaxEchoesPerFiring> r{};
  for (std::size_t i = 0; i < f.count; ++i) {
    r[i] = reported(f.echoes[i]);
  }
  int last = -1;
  int strongest = -1;
  for (int i = 0; i < f.count; ++i) {
    if (last < 0 || r[i].range_m > r[last].range_m) last = i;
    if (strongest < 0 || stronger(r[i], r[strongest])) strongest = i;
  }
  if (last < 0) {
    return out;
  }
  out.any = true;
  if (strongest == last) {
    int second = -1;
    for (int i = 0; i < f.count; ++i) {
      if (i == last || r[i].range_m == r[last].range_m) continue;
      if (second < 0 || stronger(r[i], r[second])) second = i;
    }
    strongest = second >= 0 ? second : last;
  }
  out.identical = strongest == last;
  out.echo1 = r[strongest];
  out.echo2 = r[last];
  return out;
}

// ---- synthetic targets ------------------------------------------------------------------
// Car rear (paint, glass, tyres, plates, tail-light reflectors): 85 % diffuse bytes
// log-uniform in [10, 60], 15 % retro-reflective parts uniform in [100, 255].
double car_intensity(Rng& rng) {
  if (rng.uniform() < 0.85) {
    return std::exp(std::log(10.0) + rng.uniform() * (std::log(60.0) - std::log(10.0)));
  }
  return 100.0 + 155.0 * rng.uniform();
}
// Unreflective pedestrian (dark clothes, no vest): bytes uniform in [5, 15].
double pedestrian_intensity(Rng& rng) { return 5.0 + 10.0 * rng.uniform(); }
// Asphalt: bytes uniform in [8, 20].
double asphalt_intensity(Rng& rng) { return 8.0 + 12.0 * rng.uniform(); }

struct TargetResult {
  double kept = 0.0;        ///< firings with the target detected, relative to clear air
  double only_echo2 = 0.0;  ///< of those: the target is the last return but not echo 1
};

/// n firings of one target at range_m: detected in clear air as a ray caster would
/// (SensorOptics::detected), then the weather applied.
template <typename Reflectivity>
TargetResult single_target(const WeatherCondition& c, double range_m, Reflectivity reflectivity,
                           std::size_t n = 20000) {
  const WeatherModel model(c);
  const SensorOptics& optics = model.optics();
  std::size_t clear = 0;
  std::size_t kept = 0;
  std::size_t only2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Rng scene(kSeed, i);
    const double intensity = reflectivity(scene);
    if (!optics.detected(intensity, range_m, scene)) {
      continue;
    }
    ++clear;
    Firing f = firing_with({target_echo(range_m, intensity)});
    Rng rng(kSeed + 1, i);
    model.apply(f, rng);
    if (count_source(f, EchoSource::target) == 0) {
      continue;
    }
    ++kept;
    const DualReturns d = dual_returns(f);
    only2 +=
        (d.echo2.source == EchoSource::target && d.echo1.source != EchoSource::target) ? 1U : 0U;
  }
  TargetResult r;
  r.kept = clear > 0 ? static_cast<double>(kept) / static_cast<double>(clear) : 0.0;
  r.only_echo2 = kept > 0 ? static_cast<double>(only2) / static_cast<double>(kept) : 0.0;
  return r;
}

/// A VLP-16 at 1.8 m over a flat road, forward half turn (-90..90 deg, 0.2 deg steps), with
/// a car's rear face at x = 19 m in the ego lane (|y| <= 0.9 m, 0..1.5 m above the road).
struct SceneStats {
  std::size_t firings = 0;
  std::size_t roi_echo1 = 0;
  std::size_t roi_echo1_within_5m = 0;
  std::size_t roi_points = 0;          ///< echo 1 + echo 2 (an identical pair counts twice)
  std::size_t distinct_pairs = 0;      ///< firings with two different returns (anywhere)
  std::size_t roi_echo2_distinct = 0;  ///< echo-2 points in the ROI from such firings
  std::size_t weather_echoes = 0;
  std::size_t weather_echoes_within_5m = 0;
  double intensity_sum = 0.0;
  double intensity_sq = 0.0;
  double intensity_mean() const {
    return roi_points > 0 ? intensity_sum / static_cast<double>(roi_points) : 0.0;
  }
  double intensity_variance() const {
    if (roi_points == 0) return 0.0;
    const double m = intensity_sum / static_cast<double>(roi_points);
    return intensity_sq / static_cast<double>(roi_points) - m * m;
  }
  double echo1_within_5m() const {
    return roi_echo1 > 0 ? static_cast<double>(roi_echo1_within_5m) / static_cast<double>(roi_echo1)
                         : 0.0;
  }
};

bool in_roi(const Reported& p, double elevation_deg, double azimuth_deg) {
  const double horizontal = p.range_m * std::cos(elevation_deg * kDegToRad);
  const double x = horizontal * std::cos(azimuth_deg * kDegToRad);
  const double y = horizontal * std::sin(azimuth_deg * kDegToRad);
  return x >= 0.0 && x <= 20.0 && std::fabs(y) <= 1.5;
}

SceneStats road_scene(const WeatherCondition& c, int frames = 3) {
  const WeatherModel model(c);
  const SensorOptics& optics = model.optics();
  constexpr double kHeight = 1.8;
  SceneStats s;
  std::uint64_t stream = 0;
  for (int frame = 0; frame < frames; ++frame) {
    for (int a = -450; a < 450; ++a) {
      const double az = 0.2 * a + 0.1 * frame;
      for (int laser = 0; laser < 16; ++laser) {
        const double el = -15.0 + 2.0 * laser;
        ++stream;
        Rng scene(kSeed, stream);
        Firing f;
        f.laser = static_cast<std::uint8_t>(laser);
        f.elevation_deg = el;
        f.azimuth_deg = az;
        const double ce = std::cos(el * kDegToRad);
        const double se = std::sin(el * kDegToRad);
        const double dx = ce * std::cos(az * kDegToRad);
        const double dy = ce * std::sin(az * kDegToRad);
        const double t_ground = se < 0.0 ? kHeight / -se : 1e9;
        double t_car = 1e9;
        if (dx > 0.0) {
          const double t = 19.0 / dx;
          const double z = kHeight + t * se;
          if (std::fabs(t * dy) <= 0.9 && z >= 0.0 && z <= 1.5) t_car = t;
        }
        if (t_car < t_ground) {
          const double i = car_intensity(scene);
          if (optics.detected(i, t_car, scene)) f.add(target_echo(t_car, i));
        } else if (t_ground < optics.max_range_m) {
          const double i = asphalt_intensity(scene);
          if (optics.detected(i, t_ground, scene)) f.add(target_echo(t_ground, i, true));
        }
        Rng rng(kSeed + 7, stream);
        model.apply(f, rng);
        ++s.firings;
        for (std::size_t k = 0; k < f.count; ++k) {
          if (f.echoes[k].source != EchoSource::target) {
            ++s.weather_echoes;
            s.weather_echoes_within_5m += f.echoes[k].range_m <= 5.0 ? 1U : 0U;
          }
        }
        const DualReturns d = dual_returns(f);
        if (!d.any) continue;
        const bool roi1 = in_roi(d.echo1, el, az);
        const bool roi2 = in_roi(d.echo2, el, az);
        if (roi1) {
          ++s.roi_echo1;
          s.roi_echo1_within_5m += d.echo1.range_m <= 5.0 ? 1U : 0U;
          ++s.roi_points;
          s.intensity_sum += d.echo1.intensity;
          s.intensity_sq += d.echo1.intensity * d.echo1.intensity;
        }
        s.distinct_pairs += d.identical ? 0U : 1U;
        s.roi_echo2_distinct += roi2 && !d.identical ? 1U : 0U;
        if (roi2) {
          ++s.roi_points;
          s.intensity_sum += d.echo2.intensity;
          s.intensity_sq += d.echo2.intensity * d.echo2.intensity;
        }
      }
    }
  }
  return s;
}

/// Weather echoes per firing with no hard target (open sky).
struct OpenSky {
  double rate = 0.0;        ///< weather echoes per firing
  double within_5m = 0.0;   ///< fraction of them within 5 m
  double mean_range = 0.0;  ///< m
  double mean_intensity = 0.0;
};

OpenSky open_sky(const WeatherCondition& c, std::size_t n) {
  const WeatherModel model(c);
  std::size_t echoes = 0;
  std::size_t near = 0;
  double range = 0.0;
  double intensity = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Firing f;
    Rng rng(kSeed, i);
    model.apply(f, rng);
    for (std::size_t k = 0; k < f.count; ++k) {
      ++echoes;
      near += f.echoes[k].range_m <= 5.0 ? 1U : 0U;
      range += f.echoes[k].range_m;
      intensity += f.echoes[k].intensity;
    }
  }
  OpenSky o;
  const double e = static_cast<double>(echoes);
  o.rate = e / static_cast<double>(n);
  if (echoes > 0) {
    o.within_5m = static_cast<double>(near) / e;
    o.mean_range = range / e;
    o.mean_intensity = intensity / e;
  }
  return o;
}

double weather_echo_rate(const WeatherCondition& c, std::size_t n) { return open_sky(c, n).rate; }

// ======================================================================================
// Unit tests
// ======================================================================================

TEST(WeatherModel, NamesAndExtinction) {
  EXPECT_STREQ(to_string(WeatherCondition::Kind::clear), "clear");
  EXPECT_STREQ(to_string(WeatherCondition::Kind::rain), "rain");
  EXPECT_STREQ(to_string(WeatherCondition::Kind::fog), "fog");
  EXPECT_EQ(WeatherModel(WeatherCondition::clear()).extinction_per_m(), 0.0);
  // WMO MOR: 5 % transmission over the MOR.
  const WeatherModel fog(WeatherCondition::fog(30.0));
  EXPECT_NEAR(fog.extinction_per_m(), std::log(20.0) / 30.0, 1e-15);
  EXPECT_NEAR(std::exp(-fog.extinction_per_m() * 30.0), 0.05, 1e-12);
  EXPECT_EQ(fog.condition().kind, WeatherCondition::Kind::fog);
}

TEST(WeatherModel, RejectsInvalidParameters) {
  EXPECT_THROW(WeatherModel(WeatherCondition::fog(0.0)), std::invalid_argument);
  EXPECT_THROW(WeatherModel(WeatherCondition::fog(-5.0)), std::invalid_argument);
  EXPECT_THROW(WeatherModel(WeatherCondition::fog(std::nan(""))), std::invalid_argument);
  EXPECT_THROW(WeatherModel(WeatherCondition::rain(-1.0)), std::invalid_argument);
  EXPECT_THROW(WeatherModel(WeatherCondition::rain(INFINITY)), std::invalid_argument);
  EXPECT_NO_THROW(WeatherModel(WeatherCondition::rain(0.0)));
}

TEST(WeatherModel, ClearLeavesFiringsExactlyUnchanged) {
  const WeatherModel clear(WeatherCondition::clear());
  const WeatherModel no_rain(WeatherCondition::rain(0.0));
  for (std::uint64_t i = 0; i < 1000; ++i) {
    Rng make(kSeed, i);
    Firing f;
    f.laser = static_cast<std::uint8_t>(i % 16);
    f.elevation_deg = -15.0 + 2.0 * static_cast<double>(i % 16);
    f.azimuth_deg = 0.37 * static_cast<double>(i);
    const auto n = static_cast<std::size_t>(make.uniform() * 9.0);
    for (std::size_t k = 0; k < n; ++k) {
      f.add(target_echo(1.0 + 120.0 * make.uniform(), 255.0 * make.uniform(), make.uniform() < 0.5));
    }
    Firing g = f;
    Rng rng(1, i);
    clear.apply(g, rng);
    EXPECT_TRUE(same_echoes(f, g));
    no_rain.apply(g, rng);
    EXPECT_TRUE(same_echoes(f, g));
  }
}

TEST(WeatherModel, FogAttenuatesTwoWayAndMonotonicallyInMor) {
  // A bright echo at 10.1 m stays detected; its intensity is I exp(-2 alpha R).
  double previous = 200.0;
  for (double mor : {1000.0, 200.0, 80.0, 40.0, 20.0}) {
    const WeatherModel model(WeatherCondition::fog(mor));
    Firing f = firing_with({target_echo(10.1, 200.0)});
    Rng rng(kSeed, 3);
    model.apply(f, rng);
    double target = -1.0;
    for (std::size_t k = 0; k < f.count; ++k) {
      if (f.echoes[k].source == EchoSource::target) target = f.echoes[k].intensity;
    }
    ASSERT_GT(target, 0.0) << "MOR " << mor;
    EXPECT_NEAR(target / (200.0 * std::exp(-2.0 * std::log(20.0) / mor * 10.1)), 1.0, 1e-9);
    EXPECT_LT(target, previous);
    previous = target;
  }
}

TEST(WeatherModel, FogEchoRateGrowsAsMorFalls) {
  // Denser fog: more fog echoes, nearer the sensor.
  double previous_rate = -1.0;
  double previous_range = 1e9;
  for (double mor : {200.0, 80.0, 40.0, 20.0}) {
    const OpenSky o = open_sky(WeatherCondition::fog(mor), 40000);
    const double model = WeatherModel(WeatherCondition::fog(mor)).fog_echo_probability();
    std::printf(
        "[ trend    ] fog MOR %3.0f: fog echoes per open-sky firing %.4f (model %.4f), "
        "within 5 m %.3f, mean range %.2f m, mean intensity %.2f\n",
        mor, o.rate, model, o.within_5m, o.mean_range, o.mean_intensity);
    EXPECT_GT(o.rate, previous_rate) << "MOR " << mor;
    EXPECT_LT(o.mean_range, previous_range) << "MOR " << mor;
    EXPECT_NEAR(o.rate, model, 0.01);
    if (mor <= 40.0) {
      EXPECT_GT(o.within_5m, 0.95) << "MOR " << mor;
      EXPECT_GT(o.rate, 0.5) << "MOR " << mor;
      EXPECT_LT(o.mean_intensity, 5.0) << "low intensity";
    }
    previous_rate = o.rate;
    previous_range = o.mean_range;
  }
  EXPECT_LT(weather_echo_rate(WeatherCondition::fog(200.0), 40000), 0.02);
  EXPECT_EQ(weather_echo_rate(WeatherCondition::fog(2000.0), 40000), 0.0);
}

TEST(WeatherModel, FogEchoesAreValidSoftReturns) {
  const WeatherModel model(WeatherCondition::fog(25.0));
  const SensorOptics& o = model.optics();
  std::size_t fog = 0;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    Firing f;
    Rng rng(kSeed, i);
    model.apply(f, rng);
    ASSERT_LE(f.count, 1U);
    if (f.count == 1) {
      ++fog;
      const SimEcho& e = f.echoes[0];
      EXPECT_EQ(e.source, EchoSource::fog);
      EXPECT_FALSE(e.ground);
      EXPECT_GT(e.range_m, o.overlap_start_m);
      EXPECT_LE(e.range_m, o.max_range_m);
      EXPECT_DOUBLE_EQ(e.intensity, model.fog_echo_intensity(e.range_m));
      EXPECT_GT(e.intensity, 0.0);
    }
  }
  EXPECT_GT(fog, 0U);
}

TEST(WeatherModel, FogIntensityIsTheSoftTargetIntegral) {
  // Independent reference: the Hahner et al. soft-target return, integrated directly,
  // I(Ra) = 100 pi Ra^2 * int sin^2(pi (R - Ra + h) / 2h) beta xi(R) exp(-2 alpha R) / R^2 dR
  // over |R - Ra| <= h, h = c tau_H / 2.
  for (double mor : {20.0, 50.0, 150.0}) {
    const WeatherModel model(WeatherCondition::fog(mor));
    const SensorOptics& o = model.optics();
    const double alpha = std::log(20.0) / mor;
    const double beta = 0.046 / mor;
    const double h = 299792458.0 * 20e-9 / 2.0;
    for (double ra : {1.2, 1.5, 2.5, 4.0, 10.0, 20.0}) {
      const double lo = std::max(o.overlap_start_m, ra - h);
      const double hi = ra + h;
      const int n = 20000;
      const double step = (hi - lo) / n;
      double sum = 0.0;
      for (int i = 0; i < n; ++i) {
        const double r = lo + (i + 0.5) * step;
        const double w = std::sin(kPi * (r - ra + h) / (2.0 * h));
        sum += w * w * beta * o.overlap(r) * std::exp(-2.0 * alpha * r) / (r * r) * step;
      }
      const double reference = 100.0 * kPi * ra * ra * sum;
      EXPECT_NEAR(model.fog_echo_intensity(ra) / reference, 1.0, 0.01)
          << "MOR " << mor << " at " << ra;
    }
    // Far from the sensor the return tends to that of a slab one half pulse length deep:
    // 100 pi beta h exp(-2 alpha R), to second order in the pulse length.
    const double slab = 100.0 * kPi * beta * h * std::exp(-2.0 * alpha * 40.0);
    EXPECT_NEAR(model.fog_echo_intensity(40.0) / slab, 1.0, 0.08) << "MOR " << mor;
  }
}

TEST(WeatherModel, FogDetectionIsSensorOpticsDetection) {
  // A fog return is detected when detected() would accept it at its best range (largest
  // signal / threshold) and reported where it first crosses the noisy threshold.
  for (double mor : {25.0, 60.0}) {
    const WeatherModel model(WeatherCondition::fog(mor));
    const SensorOptics& o = model.optics();
    double best_range = 0.0;
    double best_ratio = 0.0;
    for (double r = 0.905; r < 30.0; r += 0.01) {
      const double ratio = model.fog_echo_intensity(r) * o.overlap(r) / o.threshold(r);
      if (ratio > best_ratio) {
        best_ratio = ratio;
        best_range = r;
      }
    }
    Rng mc(5, 5);
    std::size_t hits = 0;
    const std::size_t n = 200000;
    for (std::size_t k = 0; k < n; ++k) {
      hits += o.detected(model.fog_echo_intensity(best_range), best_range, mc) ? 1U : 0U;
    }
    const double p = static_cast<double>(hits) / static_cast<double>(n);
    EXPECT_NEAR(model.fog_echo_probability(), p, 0.005) << mor;
    EXPECT_NEAR(weather_echo_rate(WeatherCondition::fog(mor), n), p, 0.006) << mor;
    // Reported ranges lie on the rising branch, in front of the best range.
    for (std::uint64_t i = 0; i < 5000; ++i) {
      Firing f;
      Rng rng(kSeed, i);
      model.apply(f, rng);
      if (f.count == 1) {
        EXPECT_LE(f.echoes[0].range_m, best_range + 0.02);
      }
    }
  }
}

TEST(WeatherModel, FogEchoNeverBeyondTheFirstHardTarget) {
  const WeatherModel model(WeatherCondition::fog(20.0));
  for (double hard : {1.2, 2.0, 3.0, 4.0, 6.0, 8.0}) {
    std::size_t fog = 0;
    for (std::uint64_t i = 0; i < 5000; ++i) {
      Firing f = firing_with({target_echo(hard, 250.0), target_echo(hard + 10.0, 250.0)});
      Rng rng(kSeed, i);
      model.apply(f, rng);
      for (std::size_t k = 0; k < f.count; ++k) {
        if (f.echoes[k].source == EchoSource::fog) {
          ++fog;
          EXPECT_LT(f.echoes[k].range_m, hard) << hard;
        }
      }
    }
    if (hard <= 3.0) {
      EXPECT_EQ(fog, 0U) << "a fog peak within one pulse length merges into the hard return";
    }
    if (hard >= 8.0) {
      EXPECT_GT(fog, 1000U);
    }
  }
}

TEST(WeatherModel, SurvivalMatchesDirectDetectionOfTheAttenuatedEcho) {
  // Clear-air detection followed by apply() must detect an echo as often as
  // SensorOptics::detected() would at the attenuated intensity.
  struct Case {
    WeatherCondition c;
    double range;
    double intensity;
  };
  for (const Case& k : {Case{WeatherCondition::fog(30.0), 19.0, 60.0},
                        Case{WeatherCondition::fog(60.0), 18.0, 10.0},
                        Case{WeatherCondition::fog(80.0), 40.0, 80.0},
                        Case{WeatherCondition::rain(55.0), 98.0, 10.0}}) {
    const WeatherModel model(k.c);
    const SensorOptics& o = model.optics();
    const double factor = std::exp(-2.0 * model.extinction_per_m() * k.range);
    std::size_t pipeline = 0;
    std::size_t direct = 0;
    const std::size_t n = 100000;
    for (std::uint64_t i = 0; i < n; ++i) {
      Rng rng(kSeed, i);
      if (o.detected(k.intensity, k.range, rng)) {
        Firing f = firing_with({target_echo(k.range, k.intensity)});
        model.apply(f, rng);
        pipeline += count_source(f, EchoSource::target);
      }
      direct += o.detected(k.intensity * factor, k.range, rng) ? 1U : 0U;
    }
    const double a = static_cast<double>(pipeline) / static_cast<double>(n);
    const double b = static_cast<double>(direct) / static_cast<double>(n);
    EXPECT_NEAR(a, b, 4.0 * std::sqrt(b * (1.0 - b) / static_cast<double>(n)) + 0.002)
        << to_string(k.c.kind) << " at " << k.range << " m";
  }
}

TEST(WeatherModel, RainExtinctionFromMarshallPalmer) {
  // alpha = pi N0 / Lambda^3 * 1e-6 /m, Lambda = 4.1 R^-0.21 /mm.
  const double lambda = 4.1 * std::pow(10.0, -0.21);
  const double expected = kPi * 8000.0 / (lambda * lambda * lambda) * 1e-6;
  const WeatherModel model(WeatherCondition::rain(10.0));
  EXPECT_NEAR(model.extinction_per_m(), expected, 1e-15);
  EXPECT_NEAR(model.extinction_per_m(), 1.555e-3, 0.005e-3);
  // Same order as the FSO rain laws (1.076 R^0.67 and 1.58 R^0.63 dB/km), far below the
  // Goodin-type 0.01 R^0.6 /m.
  const double db_per_km = model.extinction_per_m() * 1000.0 * 10.0 / std::log(10.0);
  EXPECT_NEAR(db_per_km, 1.58 * std::pow(10.0, 0.63), 0.05);
  EXPECT_GT(db_per_km, 1.076 * std::pow(10.0, 0.67));
  EXPECT_LT(model.extinction_per_m() * 20.0, 0.01 * std::pow(10.0, 0.6));
  EXPECT_LT(WeatherModel(WeatherCondition::rain(5.0)).extinction_per_m(), model.extinction_per_m());
}

TEST(WeatherModel, RainEchoRateGrowsWithRate) {
  double previous = 0.0;
  for (double rate : {5.0, 20.0, 55.0}) {
    const OpenSky o = open_sky(WeatherCondition::rain(rate), 200000);
    const WeatherModel model(WeatherCondition::rain(rate));
    std::printf(
        "[ trend    ] rain %2.0f mm/h: drop echoes per open-sky firing %.5f (model %.5f), "
        "within 5 m %.3f, mean range %.2f m, mean intensity %.2f, alpha %.3g /m, wet "
        "factor %.3f\n",
        rate, o.rate, model.rain_echo_rate(), o.within_5m, o.mean_range, o.mean_intensity,
        model.extinction_per_m(), model.wet_ground_factor());
    EXPECT_GT(o.rate, previous) << rate;
    EXPECT_NEAR(o.rate, model.rain_echo_rate(), 0.15 * model.rain_echo_rate() + 2e-4);
    EXPECT_LT(o.rate, 0.1) << "rain returns are sparse";
    EXPECT_GT(o.within_5m, 0.6) << "rain returns are near";
    EXPECT_LT(o.mean_intensity, 5.0) << "low intensity";
    previous = o.rate;
  }
}

TEST(WeatherModel, RainDropsOccludeAndWetGroundDarkens) {
  const WeatherModel model(WeatherCondition::rain(55.0));
  EXPECT_DOUBLE_EQ(model.wet_ground_factor(), 0.5);
  EXPECT_DOUBLE_EQ(WeatherModel(WeatherCondition::rain(5.0)).wet_ground_factor(), 0.875);
  const double alpha = model.extinction_per_m();
  std::size_t with_drop = 0;
  for (std::uint64_t i = 0; i < 100000; ++i) {
    Firing f = firing_with({target_echo(30.0, 200.0), target_echo(12.0, 100.0, true)});
    Rng rng(kSeed, i);
    model.apply(f, rng);
    double drop_loss = 1.0;
    for (std::size_t k = 0; k < f.count; ++k) {
      const SimEcho& e = f.echoes[k];
      if (e.source == EchoSource::rain) {
        EXPECT_LT(e.range_m, 12.0 - 2.9);
        EXPECT_GT(e.range_m, model.optics().overlap_start_m);
        drop_loss = 0.0;  // some power removed
      }
    }
    for (std::size_t k = 0; k < f.count; ++k) {
      const SimEcho& e = f.echoes[k];
      if (e.source != EchoSource::target) continue;
      const double clean = (e.ground ? 100.0 * 0.5 : 200.0) * std::exp(-2.0 * alpha * e.range_m);
      if (drop_loss == 1.0) {
        EXPECT_NEAR(e.intensity / clean, 1.0, 1e-9);
      } else {
        EXPECT_LT(e.intensity, clean);
        EXPECT_GT(e.intensity, 0.5 * clean);
      }
    }
    with_drop += drop_loss == 0.0 ? 1U : 0U;
  }
  EXPECT_GT(with_drop, 100U);
}

TEST(WeatherModel, DeterministicForTheSameRngState) {
  for (const WeatherCondition& c :
       {WeatherCondition::fog(25.0), WeatherCondition::fog(80.0), WeatherCondition::rain(55.0)}) {
    const WeatherModel a(c);
    const WeatherModel b(c);
    std::size_t changed = 0;
    for (std::uint64_t i = 0; i < 20000; ++i) {
      Rng make(kSeed, i);
      Firing f =
          firing_with({target_echo(2.0 + 40.0 * make.uniform(), 60.0 * make.uniform(), i % 2 == 0)});
      Firing g = f;
      Firing h = f;
      Rng r1(99, i);
      Rng r2(99, i);
      Rng r3(100, i);
      a.apply(f, r1);
      b.apply(g, r2);
      a.apply(h, r3);
      ASSERT_TRUE(same_echoes(f, g)) << to_string(c.kind) << " firing " << i;
      changed += same_echoes(f, h) ? 0U : 1U;
    }
    EXPECT_GT(changed, 0U) << "another seed gives other weather";
  }
}

TEST(WeatherModel, EchoCapAndRangesRespected) {
  const WeatherModel fog(WeatherCondition::fog(40.0));
  const WeatherModel rain(WeatherCondition::rain(200.0));
  std::size_t fogs_with_room = 0;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    Firing full;
    for (std::size_t k = 0; k < kMaxEchoesPerFiring; ++k) {
      full.add(target_echo(8.0 + static_cast<double>(k), 255.0));
    }
    Firing f = full;
    Rng rng(kSeed, i);
    fog.apply(f, rng);
    ASSERT_EQ(f.count, kMaxEchoesPerFiring);
    EXPECT_EQ(count_source(f, EchoSource::fog), 0U) << "no room: hard echoes are kept first";
    Firing room = full;
    room.count = 7;
    fog.apply(room, rng);
    ASSERT_LE(room.count, kMaxEchoesPerFiring);
    fogs_with_room += count_source(room, EchoSource::fog);
    Firing seven = full;
    seven.count = 7;
    rain.apply(seven, rng);
    ASSERT_LE(seven.count, kMaxEchoesPerFiring);
    Firing empty;
    rain.apply(empty, rng);
    ASSERT_LE(empty.count, kMaxEchoesPerFiring);
    for (std::size_t k = 0; k < empty.count; ++k) {
      EXPECT_GT(empty.echoes[k].range_m, rain.optics().overlap_start_m);
      EXPECT_LE(empty.echoes[k].range_m, rain.optics().max_range_m);
      if (k > 0) {
        EXPECT_GE(empty.echoes[k].range_m, empty.echoes[k - 1].range_m);
      }
    }
  }
  EXPECT_GT(fogs_with_room, 10000U);
}

// ======================================================================================
// Trend harness: the paper's observations on synthetic firings
// ======================================================================================

TEST(WeatherTrends, CarAt19mInDenseFog) {
  const TargetResult clear = single_target(WeatherCondition::clear(), 19.0, car_intensity);
  EXPECT_DOUBLE_EQ(clear.kept, 1.0);
  EXPECT_DOUBLE_EQ(clear.only_echo2, 0.0);
  double band = 0.0;
  double previous = 0.0;
  for (double mor : {20.0, 25.0, 30.0, 40.0, 60.0}) {
    const TargetResult r = single_target(WeatherCondition::fog(mor), 19.0, car_intensity);
    std::printf("[ trend    ] car 19 m, MOR %2.0f: points kept %.3f, of these only echo 2 %.3f\n",
                mor, r.kept, r.only_echo2);
    EXPECT_GT(r.kept, previous) << mor;
    previous = r.kept;
    if (mor <= 30.0) {
      band += r.kept / 3.0;
      EXPECT_GT(r.only_echo2, 0.5) << "objects behind fog are mostly seen as echo 2";
    }
  }
  std::printf("[ trend    ] car 19 m, MOR 20-30 mean kept %.3f (paper: median 0.36)\n", band);
  EXPECT_GT(band, 0.08);
  EXPECT_LT(band, 0.6);
}

TEST(WeatherTrends, UnreflectivePedestrianVanishesInDenseFog) {
  for (double range : {10.0, 15.0, 18.0}) {
    for (double mor : {20.0, 30.0, 40.0, 50.0, 60.0}) {
      const TargetResult r = single_target(WeatherCondition::fog(mor), range, pedestrian_intensity);
      std::printf("[ trend    ] pedestrian %2.0f m, MOR %2.0f: points kept %.3f\n", range, mor,
                  r.kept);
      if (range >= 18.0 && mor < 40.0) {
        EXPECT_LT(r.kept, 0.02) << "paper: density 0 below MOR 40 m (pedestrian at ~18 m)";
      }
      if (range >= 15.0 && mor <= 30.0) {
        EXPECT_LT(r.kept, 0.1);
      }
      if (range >= 18.0 && mor <= 40.0) {
        EXPECT_LT(r.kept, 0.2);
      }
    }
  }
}

TEST(WeatherTrends, RoadSceneInFogAndRain) {
  struct Row {
    const char* name;
    WeatherCondition c;
  };
  const Row rows[] = {
      {"clear", WeatherCondition::clear()},     {"fog 200", WeatherCondition::fog(200.0)},
      {"fog 80", WeatherCondition::fog(80.0)},  {"fog 40", WeatherCondition::fog(40.0)},
      {"fog 30", WeatherCondition::fog(30.0)},  {"fog 20", WeatherCondition::fog(20.0)},
      {"rain 5", WeatherCondition::rain(5.0)},  {"rain 20", WeatherCondition::rain(20.0)},
      {"rain 55", WeatherCondition::rain(55.0)}};
  std::vector<SceneStats> stats;
  auto per_firing = [](std::size_t n, const SceneStats& s) {
    return static_cast<double>(n) / static_cast<double>(s.firings);
  };
  for (const Row& row : rows) {
    stats.push_back(road_scene(row.c));
    const SceneStats& s = stats.back();
    std::printf(
        "[ trend    ] road+car %-8s: ROI N1 %6zu, N1 within 5 m %.3f, ROI points %6zu, "
        "intensity mean %6.2f variance %7.2f, distinct echo-2 in ROI %5zu, firings with "
        "two returns %.4f, weather echoes per firing %.4f\n",
        row.name, s.roi_echo1, s.echo1_within_5m(), s.roi_points, s.intensity_mean(),
        s.intensity_variance(), s.roi_echo2_distinct, per_firing(s.distinct_pairs, s),
        per_firing(s.weather_echoes, s));
  }
  const SceneStats& clear = stats[0];
  EXPECT_EQ(clear.roi_echo1_within_5m, 0U);
  EXPECT_EQ(clear.weather_echoes, 0U);
  // Dense fog: nearly all echo-1 returns in the ROI within 5 m.
  for (std::size_t i : {3U, 4U, 5U}) {
    EXPECT_GT(stats[i].echo1_within_5m(), 0.9) << rows[i].name;
  }
  // Intensity variance falls as the MOR falls.
  for (std::size_t i = 1; i <= 5; ++i) {
    EXPECT_LT(stats[i].intensity_variance(), stats[i - 1].intensity_variance()) << rows[i].name;
  }
  // Fog: objects seen as second echoes.
  EXPECT_GT(per_firing(stats[3].distinct_pairs, stats[3]), 0.2);
  // Rain: sparse near returns and few second echoes (far fewer than in dense fog), both
  // growing with the rate; the echo-1 returns in the ROI stay mostly on the road.
  for (std::size_t i : {6U, 7U, 8U}) {
    const SceneStats& s = stats[i];
    EXPECT_LT(per_firing(s.distinct_pairs, s), 0.05) << rows[i].name;
    EXPECT_LT(5 * s.distinct_pairs, stats[3].distinct_pairs) << rows[i].name;
    EXPECT_LT(per_firing(s.weather_echoes, s), 0.1) << rows[i].name;
    EXPECT_LT(s.echo1_within_5m(), 0.5) << rows[i].name;
    EXPECT_GT(s.weather_echoes, 0U) << rows[i].name;
    EXPECT_GT(
        static_cast<double>(s.weather_echoes_within_5m) / static_cast<double>(s.weather_echoes),
        0.6);
  }
  EXPECT_LT(stats[6].weather_echoes, stats[7].weather_echoes);
  EXPECT_LT(stats[7].weather_echoes, stats[8].weather_echoes);
  EXPECT_LT(stats[6].distinct_pairs, stats[8].distinct_pairs);
  EXPECT_GT(stats[8].roi_echo2_distinct, clear.roi_echo2_distinct);
}

}  // namespace
}  // namespace lidarwx::sim
