// Fog and rain on one firing. Every formula and parameter is derived and sourced in
// docs/simulation.md ("Fog", "Rain", "Wet surfaces", "Detection model"); the comments here
// say what a number is, the document says why it has that value and how sure it is.
#include "lidarwx/sim/weather.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace lidarwx::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSpeedOfLight_m_s = 299792458.0;

// ---- fog (Hahner et al. 2021 soft-target model) --------------------------------------
constexpr double kPulseHalfPowerWidth_s = 20e-9;   ///< tau_H
/// Half the pulse length in range: the sin^2 pulse lasts 2 tau_H, i.e. c tau_H in range.
constexpr double kPulseHalfLength_m = kSpeedOfLight_m_s * kPulseHalfPowerWidth_s / 2.0;
/// Two returns closer than the pulse's half-power length in range merge into one (the
/// hard one); a weather echo must lie at least this far in front of the first hard target.
constexpr double kMergeSeparation_m = kPulseHalfLength_m;
constexpr double kFogGridStep_m = 0.005;  ///< integration grid of the soft return
constexpr double kFogGridEnd_m = 75.0;
constexpr double kFogTableStep_m = 0.01;  ///< apparent-range bins of the fog echo
constexpr double kFogTableEnd_m = 60.0;
constexpr std::size_t kFogQuantiles = 4096;  ///< inverse-CDF table of the fog echo range

// ---- rain ---------------------------------------------------------------------------
// Marshall-Palmer; PhysicsVariant scales N0 and Lambda.
constexpr double kMarshallPalmerN0 = 8000.0;  ///< m^-3 mm^-1
constexpr double kMarshallPalmerA = 4.1;      ///< Lambda = 4.1 R^-0.21 mm^-1
constexpr double kMarshallPalmerB = -0.21;
constexpr double kDropMinDiameter_mm = 0.3;  ///< smaller drops are never detectable
constexpr double kDropMaxDiameter_mm = 6.0;  ///< larger drops break up
// VLP-16 beam, datasheet-order values: exit aperture (full width) and full divergence.
constexpr double kApertureH_mm = 12.7;
constexpr double kApertureV_mm = 9.0;
constexpr double kDivergenceH_mrad = 3.0;  ///< mrad x m = mm of growth per metre
constexpr double kDivergenceV_mrad = 1.5;
constexpr double kRainCellRange_m = 0.1;       ///< drop statistics table: range step
constexpr double kRainCellDiameter_mm = 0.05;  ///< and diameter step
constexpr double kRainTableEnd_m = 60.0;
/// A table cell is used when a drop in it is detected with at least this probability at
/// its most favourable corner; the cells left out add < 1e-6 echoes per firing.
constexpr double kRainCandidateMinProbability = 1e-7;
constexpr unsigned kMaxProposedDrops = 64;
constexpr std::size_t kRainGuideSize = 4096;  ///< guide table for sampling a cell
// Wet road: intensity factor 1 - max_loss min(1, R / 20 mm/h).
constexpr double kWetGroundSaturation_mm_h = 20.0;

// ---- detection ------------------------------------------------------------------------
/// A recorded byte of 0 means a reflectivity below half a byte.
constexpr double kMinRecordedIntensity = 0.5;
constexpr double kPhiLo = -8.0;  ///< Phi table domain and step
constexpr double kPhiHi = 5.0;
constexpr double kPhiStep = 1.0 / 128.0;
constexpr double kPhiInvStep = 128.0;
constexpr double kAttenuationTableEnd_m = 250.0;

/// log of the standard normal CDF, accurate over the whole real line.
double log_normal_cdf(double x) {
  if (x > -30.0) {
    return std::log(0.5 * std::erfc(-x / std::sqrt(2.0)));
  }
  const double x2 = x * x;
  return -0.5 * x2 - std::log(-x) - 0.91893853320467274 + std::log1p(-1.0 / x2 + 3.0 / (x2 * x2));
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

/// Probability that SensorOptics::detected() accepts this echo.
double detection_probability(const SensorOptics& o, double intensity, double range_m) {
  if (range_m <= o.overlap_start_m || range_m > o.max_range_m || intensity <= 0.0) {
    return 0.0;
  }
  const double s = intensity * o.overlap(range_m);
  const double thr = o.threshold(range_m);
  if (o.noise_sigma <= 0.0) {
    return s >= thr ? 1.0 : 0.0;
  }
  return normal_cdf(std::log(s / thr) / o.noise_sigma);
}

/// Beam cross-section (ellipse of the full widths), mm^2; divergence scaled by `div`.
double beam_area_mm2(double range_m, double div) {
  return kPi / 4.0 * (kApertureH_mm + div * kDivergenceH_mrad * range_m) *
         (kApertureV_mm + div * kDivergenceV_mrad * range_m);
}

/// Integral of the beam cross-section over [r0, r1], mm^2 m.
double beam_volume_mm2_m(double r0, double r1, double div) {
  const double dh = div * kDivergenceH_mrad;
  const double dv = div * kDivergenceV_mrad;
  const double c0 = kApertureH_mm * kApertureV_mm;
  const double c1 = kApertureH_mm * dv + kApertureV_mm * dh;
  const double c2 = dh * dv;
  auto primitive = [&](double r) { return c0 * r + c1 * r * r / 2.0 + c2 * r * r * r / 3.0; };
  return kPi / 4.0 * (primitive(r1) - primitive(r0));
}

struct RainCell {
  double range_lo_m;
  double diameter_lo_mm;
  double best_probability;  ///< detection probability at the cell's most favourable corner
  double mean;              ///< expected drops per firing in the cell (all sizes, detected or not)
};

/// Detected drops per open-sky firing in one cell: its mean times the detection
/// probability of a drop at the cell's centre.
double rain_cell_echoes(const SensorOptics& o, const PhysicsVariant& physics, const RainCell& c) {
  const double r_end = std::min(kRainTableEnd_m, o.max_range_m);
  const double r_hi = std::min(r_end, c.range_lo_m + kRainCellRange_m);
  const double d_hi = c.diameter_lo_mm + kRainCellDiameter_mm;
  const double d_mid = 0.5 * (c.diameter_lo_mm + d_hi);
  const double r_mid = 0.5 * (c.range_lo_m + r_hi);
  const double i_mid =
      100.0 * physics.drop_reflectivity *
      std::min(1.0, kPi / 4.0 * d_mid * d_mid / beam_area_mm2(r_mid, physics.beam_divergence_factor));
  return c.mean * detection_probability(o, i_mid, r_mid);
}

struct Drop {
  double range_m;
  double intensity;
  double covered;  ///< fraction of the beam cross-section the drop covers
};

}  // namespace

struct WeatherModel::Tables {
  SensorOptics optics;
  PhysicsVariant physics;
  double inv_sigma = 0.0;

  // Hard-echo survival: margins on signal / threshold, and a Phi table.
  double keep_margin = 0.0;  ///< above: Phi(a1) > 1 - 4e-6, keep without a draw
  double drop_margin = 0.0;  ///< below, when the old echo was above sure_margin: drop
  double sure_margin = 0.0;
  std::vector<double> phi;  ///< Phi on [kPhiLo, kPhiHi]

  // Two-way attenuation exp(-2 alpha R): table at multiples of atten_step, times a
  // 6th-order Taylor series for the remainder (|y| <= 0.1: relative error < 3e-11).
  double alpha = 0.0;
  double atten_step_m = 0.25;
  std::vector<double> atten;

  // Fog.
  double fog_probability = 0.0;
  std::vector<double> fog_range_quantile;  ///< kFogQuantiles + 1 ranges
  double fog_bin0_center_m = 0.0;
  std::vector<double> fog_intensity;  ///< at the bin centres

  // Rain.
  double rain_lambda_per_mm = 0.0;
  double rain_cell_mass = 0.0;  ///< 1 - exp(-Lambda dD), for sampling D inside a cell
  double proposal_mean = 0.0;   ///< expected proposals per firing
  double proposal_p0 = 1.0;     ///< exp(-proposal_mean)
  std::vector<RainCell> cells;
  std::vector<double> cell_cdf;           ///< cumulative expected proposals per firing
  std::vector<std::uint32_t> cell_guide;  ///< first cell with cdf > k / kRainGuideSize of the total
  double wet_factor = 1.0;
  double log_wet_factor = 0.0;

  double lookup_phi(double a) const {
    if (a >= kPhiHi) {
      return 1.0;
    }
    const double pos = (a - kPhiLo) * kPhiInvStep;
    const auto i = static_cast<std::size_t>(pos);
    const double frac = pos - static_cast<double>(i);
    return phi[i] + frac * (phi[i + 1] - phi[i]);
  }

  /// ln of the two-way transmission to range R: -2 alpha R, less beyond the onset depth
  /// when the variant has multiple forward scattering.
  double log_transmission(double range_m) const {
    const double depth = alpha * range_m;
    const double m = physics.forward_scatter_reduction;
    if (m > 0.0 && depth > kForwardScatterOnsetDepth) {
      return -2.0 * (kForwardScatterOnsetDepth + (depth - kForwardScatterOnsetDepth) * (1.0 - m));
    }
    return -2.0 * depth;
  }

  /// exp(log_factor) for log_factor = log_transmission(R).
  double attenuation(double range_m, double log_factor) const {
    if (physics.forward_scatter_reduction > 0.0) {
      return std::exp(log_factor);
    }
    const double pos = range_m / atten_step_m;
    if (!(pos >= 0.0) || pos >= static_cast<double>(atten.size())) {
      return std::exp(log_factor);
    }
    const auto i = static_cast<std::size_t>(pos);
    const double y = -2.0 * alpha * (range_m - static_cast<double>(i) * atten_step_m);
    return atten[i] *
           (1.0 + y * (1.0 + y * (1.0 / 2.0 +
                                  y * (1.0 / 6.0 +
                                       y * (1.0 / 24.0 + y * (1.0 / 120.0 + y * (1.0 / 720.0)))))));
  }

  /// Keeps an echo detected in clear air at intensity i0 whose intensity is now
  /// i0 * factor (factor in (0, 1], log_factor = ln factor): probability
  /// Phi(a1) / Phi(a0), the detection probability at the new intensity given detection at
  /// the old one under the same threshold noise.
  bool keep(double i0, double range_m, double factor, double log_factor, Rng& rng) const {
    if (factor >= 1.0) {
      return true;
    }
    const double xi = range_m >= optics.overlap_full_m ? 1.0 : optics.overlap(range_m);
    const double s0 = std::max(i0, kMinRecordedIntensity) * xi;
    if (s0 <= 0.0) {
      return true;  // outside the overlap: not an echo this receiver model makes; leave it
    }
    const double thr = optics.threshold(range_m);
    const double s1 = s0 * factor;
    if (inv_sigma <= 0.0) {
      return s1 >= thr;
    }
    if (s1 >= thr * keep_margin) {
      return true;
    }
    if (s1 <= thr * drop_margin && s0 >= thr * sure_margin) {
      return false;
    }
    const double a0 = std::log(s0 / thr) * inv_sigma;
    const double a1 = a0 + log_factor * inv_sigma;
    const double u = rng.uniform();
    if (a1 > kPhiLo) {
      return u * lookup_phi(std::min(a0, kPhiHi)) < lookup_phi(a1);
    }
    return std::log(u) < log_normal_cdf(a1) - log_normal_cdf(a0);  // deep tails, rare
  }

  double fog_range(double v) const {
    const double x = v * static_cast<double>(kFogQuantiles);
    const auto k = std::min(static_cast<std::size_t>(x), kFogQuantiles - 1);
    const double frac = x - static_cast<double>(k);
    return fog_range_quantile[k] + frac * (fog_range_quantile[k + 1] - fog_range_quantile[k]);
  }

  double fog_intensity_at(double range_m) const {
    if (fog_intensity.empty()) {
      return 0.0;
    }
    const double pos = (range_m - fog_bin0_center_m) / kFogTableStep_m;
    if (pos <= 0.0) {
      return fog_intensity.front();
    }
    const auto i = static_cast<std::size_t>(pos);
    if (i + 1 >= fog_intensity.size()) {
      return fog_intensity.back();
    }
    const double frac = pos - static_cast<double>(i);
    return fog_intensity[i] + frac * (fog_intensity[i + 1] - fog_intensity[i]);
  }

  void build_detection(double extinction) {
    const double s = optics.noise_sigma;
    inv_sigma = s > 0.0 ? 1.0 / s : 0.0;
    keep_margin = std::exp(4.5 * s);
    drop_margin = std::exp(-8.0 * s);
    sure_margin = std::exp(-3.0 * s);
    const auto n = static_cast<std::size_t>((kPhiHi - kPhiLo) / kPhiStep) + 2;
    phi.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      phi[i] = normal_cdf(kPhiLo + static_cast<double>(i) * kPhiStep);
    }
    alpha = extinction;
    // Steps short enough that 2 alpha step <= 0.1; the table reaches past any echo range.
    atten_step_m = alpha > 0.0 ? std::min(0.25, 0.05 / alpha) : 0.25;
    const auto m = static_cast<std::size_t>(std::ceil(kAttenuationTableEnd_m / atten_step_m)) + 1;
    atten.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      atten[i] = std::exp(-2.0 * alpha * static_cast<double>(i) * atten_step_m);
    }
  }

  void build_fog(double mor_m) {
    const double beta = physics.fog_backscatter_times_mor / mor_m;
    const double h = kPulseHalfLength_m;
    const double kappa = kPi / h;
    // Channel times target: g(R) = beta xi(R) exp(-2 alpha R) / R^2 on a fine grid, with
    // prefix sums of g, g cos(kappa R), g sin(kappa R): the sin^2 pulse window is then
    // O(1) per apparent range.
    const double r_start = optics.overlap_start_m;
    const auto n = static_cast<std::size_t>((kFogGridEnd_m - r_start) / kFogGridStep_m);
    std::vector<double> s0(n + 1, 0.0);
    std::vector<double> sc(n + 1, 0.0);
    std::vector<double> ss(n + 1, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
      const double r = r_start + (static_cast<double>(j) + 0.5) * kFogGridStep_m;
      const double g =
          beta * optics.overlap(r) * std::exp(log_transmission(r)) / (r * r) * kFogGridStep_m;
      s0[j + 1] = s0[j] + g;
      sc[j + 1] = sc[j] + g * std::cos(kappa * r);
      ss[j + 1] = ss[j] + g * std::sin(kappa * r);
    }
    auto grid_index = [&](double r) {
      const double pos = (r - r_start) / kFogGridStep_m + 0.5;
      if (pos <= 0.0) {
        return std::size_t{0};
      }
      return std::min(n, static_cast<std::size_t>(std::ceil(pos - 1.0)));
    };
    // Received power (per unit P0 C_A) of the fog return at apparent range ra.
    auto soft_power = [&](double ra) {
      const std::size_t lo = grid_index(ra - h);
      const std::size_t hi = grid_index(ra + h);
      if (hi <= lo) {
        return 0.0;
      }
      const double phase = kappa * (ra - h);
      const double v = 0.5 * ((s0[hi] - s0[lo]) - std::cos(phase) * (sc[hi] - sc[lo]) -
                              std::sin(phase) * (ss[hi] - ss[lo]));
      return std::max(0.0, v);
    };

    // Apparent-range bins from the start of the overlap. Per bin: the intensity the sensor
    // reports for the soft return (peak power converted as for a hard target at ra:
    // P = (rho / pi) / ra^2, byte = 100 rho) and the signal-to-threshold ratio, kept as
    // a running maximum (the rising branch, where the return first crosses the threshold).
    const double first = optics.overlap_start_m;
    const auto bins = static_cast<std::size_t>((kFogTableEnd_m - first) / kFogTableStep_m);
    fog_bin0_center_m = first + 0.5 * kFogTableStep_m;
    fog_intensity.resize(bins);
    // Detection: one threshold-noise draw z per firing; the return is detected when its
    // best signal-to-threshold ratio exceeds exp(sigma z), the test detected() makes at
    // the best range, and reported where it first crosses exp(sigma z). So the reported
    // range has the CDF F(R) = Phi(ln(max ratio up to R) / sigma).
    std::vector<double> cdf(bins, 0.0);
    double best = 0.0;
    for (std::size_t j = 0; j < bins; ++j) {
      const double ra = fog_bin0_center_m + static_cast<double>(j) * kFogTableStep_m;
      const double intensity = 100.0 * kPi * ra * ra * soft_power(ra);
      fog_intensity[j] = intensity;
      const double ratio = intensity * optics.overlap(ra) / optics.threshold(ra);
      if (ratio > best) {
        best = ratio;
      }
      cdf[j] = inv_sigma > 0.0 ? (best > 0.0 ? normal_cdf(std::log(best) * inv_sigma) : 0.0)
                               : (best >= 1.0 ? 1.0 : 0.0);
    }
    fog_probability = bins > 0 ? cdf[bins - 1] : 0.0;
    fog_range_quantile.assign(kFogQuantiles + 1, fog_bin0_center_m);
    if (!(fog_probability > 0.0)) {
      fog_probability = 0.0;
      return;
    }
    for (std::size_t k = 0; k <= kFogQuantiles; ++k) {
      const double target =
          fog_probability * static_cast<double>(k) / static_cast<double>(kFogQuantiles);
      const auto it = std::lower_bound(cdf.begin(), cdf.end(), target);
      const auto j = static_cast<std::size_t>(
          std::min<std::ptrdiff_t>(it - cdf.begin(), static_cast<std::ptrdiff_t>(bins) - 1));
      double r = fog_bin0_center_m + static_cast<double>(j) * kFogTableStep_m;
      if (j > 0 && cdf[j] > cdf[j - 1]) {
        const double frac = std::clamp((target - cdf[j - 1]) / (cdf[j] - cdf[j - 1]), 0.0, 1.0);
        r -= (1.0 - frac) * kFogTableStep_m;
      }
      fog_range_quantile[k] = r;
    }
  }

  void build_rain(double rate_mm_h) {
    const double lambda = physics.marshall_palmer_lambda_factor * kMarshallPalmerA *
                          std::pow(rate_mm_h, kMarshallPalmerB);
    const double n0 = physics.marshall_palmer_n0_factor * kMarshallPalmerN0;
    const double div = physics.beam_divergence_factor;
    const double rho = physics.drop_reflectivity;
    rain_lambda_per_mm = lambda;
    rain_cell_mass = -std::expm1(-lambda * kRainCellDiameter_mm);
    const double r0 = optics.overlap_start_m;
    const double r_end = std::min(kRainTableEnd_m, optics.max_range_m);
    const auto nr = static_cast<std::size_t>(std::ceil((r_end - r0) / kRainCellRange_m));
    const auto nd = static_cast<std::size_t>(
        std::ceil((kDropMaxDiameter_mm - kDropMinDiameter_mm) / kRainCellDiameter_mm));
    // Drops per m^3 in each diameter cell: the same for every range row.
    std::vector<double> per_m3_of(nd);
    for (std::size_t id = 0; id < nd; ++id) {
      const double d_lo = kDropMinDiameter_mm + static_cast<double>(id) * kRainCellDiameter_mm;
      const double d_hi = d_lo + kRainCellDiameter_mm;
      per_m3_of[id] = n0 / lambda * (std::exp(-lambda * d_lo) - std::exp(-lambda * d_hi));
    }
    double cumulative = 0.0;
    for (std::size_t ir = 0; ir < nr; ++ir) {
      const double r_lo = r0 + static_cast<double>(ir) * kRainCellRange_m;
      const double r_hi = std::min(r_end, r_lo + kRainCellRange_m);
      const double volume_m3 = beam_volume_mm2_m(r_lo, r_hi, div) * 1e-6;
      const double thr = optics.threshold(r_lo);
      bool any = false;
      // Largest drops first: the detection bound falls with the diameter.
      for (std::size_t id = nd; id-- > 0;) {
        const double d_lo = kDropMinDiameter_mm + static_cast<double>(id) * kRainCellDiameter_mm;
        const double d_hi = d_lo + kRainCellDiameter_mm;
        // Most favourable corner: largest drop, narrowest beam, lowest threshold, fullest
        // overlap.
        const double best = 100.0 * rho *
                            std::min(1.0, kPi / 4.0 * d_hi * d_hi / beam_area_mm2(r_lo, div)) *
                            optics.overlap(r_hi);
        const double p_best =
            inv_sigma > 0.0 ? (best > 0.0 ? normal_cdf(std::log(best / thr) * inv_sigma) : 0.0)
                            : (best >= thr ? 1.0 : 0.0);
        if (!(p_best >= kRainCandidateMinProbability)) {
          break;
        }
        any = true;
        const double mean = per_m3_of[id] * volume_m3;
        // Thinned proposal: drops are proposed at rate mean * p_best and accepted with
        // p / p_best, so detected drops arrive at rate mean * p.
        cumulative += mean * p_best;
        cells.push_back(RainCell{r_lo, d_lo, p_best, mean});
        cell_cdf.push_back(cumulative);
      }
      if (!any && r_lo > 2.0 * optics.overlap_full_m) {
        break;  // past the farthest range where the largest drop can be detected
      }
    }
    proposal_mean = cumulative;
    proposal_p0 = std::exp(-cumulative);
    cell_guide.assign(kRainGuideSize, 0U);
    std::size_t c = 0;
    for (std::size_t k = 0; k < kRainGuideSize && !cell_cdf.empty(); ++k) {
      const double level =
          cumulative * static_cast<double>(k) / static_cast<double>(kRainGuideSize);
      while (c + 1 < cell_cdf.size() && cell_cdf[c] <= level) {
        ++c;
      }
      cell_guide[k] = static_cast<std::uint32_t>(c);
    }
    const double loss = physics.wet_ground_max_loss * std::min(1.0, rate_mm_h / kWetGroundSaturation_mm_h);
    wet_factor = 1.0 - loss;
    log_wet_factor = std::log1p(-loss);
  }
};

const char* to_string(WeatherCondition::Kind kind) {
  switch (kind) {
    case WeatherCondition::Kind::clear: return "clear";
    case WeatherCondition::Kind::rain: return "rain";
    case WeatherCondition::Kind::fog: return "fog";
  }
  return "unknown";
}

WeatherModel::WeatherModel(const WeatherCondition& condition)
    : WeatherModel(condition, SensorOptics{}) {}

WeatherModel::WeatherModel(const WeatherCondition& condition, const SensorOptics& optics)
    : WeatherModel(condition, optics, PhysicsVariant{}) {}

WeatherModel::WeatherModel(const WeatherCondition& condition, const PhysicsVariant& physics)
    : WeatherModel(condition, physics.optics(), physics) {}

WeatherModel::WeatherModel(const WeatherCondition& condition, const SensorOptics& optics,
                           const PhysicsVariant& physics)
    : condition_(condition) {
  auto tables = std::make_shared<Tables>();
  tables->optics = optics;
  tables->physics = physics;
  switch (condition.kind) {
    case WeatherCondition::Kind::clear: tables->build_detection(0.0); break;
    case WeatherCondition::Kind::fog:
      if (!(condition.mor_m > 0.0 && std::isfinite(condition.mor_m))) {
        throw std::invalid_argument("fog: the MOR must be a positive finite number of metres");
      }
      // WMO MOR: 5 % transmission, alpha = ln 20 / MOR; taken as valid at 905 nm.
      alpha_ = physics.extinction_factor * std::log(20.0) / condition.mor_m;
      tables->build_detection(alpha_);
      tables->build_fog(condition.mor_m);
      break;
    case WeatherCondition::Kind::rain:
      if (!(condition.rain_mm_h >= 0.0 && std::isfinite(condition.rain_mm_h))) {
        throw std::invalid_argument("rain: the rate must be a non-negative finite number of mm/h");
      }
      if (condition.rain_mm_h > 0.0) {
        const double lambda = physics.marshall_palmer_lambda_factor * kMarshallPalmerA *
                              std::pow(condition.rain_mm_h, kMarshallPalmerB);
        // Geometric optics, extinction efficiency 2, Marshall-Palmer drops:
        // alpha = 2 * int (pi D^2 / 4) N0 exp(-Lambda D) dD = pi N0 / Lambda^3 (mm^2 m^-3).
        alpha_ = kPi * physics.marshall_palmer_n0_factor * kMarshallPalmerN0 /
                 (lambda * lambda * lambda) * 1e-6;
        tables->build_detection(alpha_);
        tables->build_rain(condition.rain_mm_h);
      }
      break;
  }
  tables_ = std::move(tables);
}

const SensorOptics& WeatherModel::optics() const { return tables_->optics; }

double WeatherModel::fog_echo_probability() const {
  return condition_.kind == WeatherCondition::Kind::fog ? tables_->fog_probability : 0.0;
}

double WeatherModel::fog_echo_intensity(double range_m) const {
  if (condition_.kind != WeatherCondition::Kind::fog ||
      range_m <= tables_->optics.overlap_start_m || range_m > kFogTableEnd_m) {
    return 0.0;
  }
  return tables_->fog_intensity_at(range_m);
}

double WeatherModel::rain_echo_rate() const {
  if (condition_.kind != WeatherCondition::Kind::rain) {
    return 0.0;
  }
  // Summed on demand, in table order (the simulation never needs it).
  double echoes = 0.0;
  for (const RainCell& c : tables_->cells) {
    echoes += rain_cell_echoes(tables_->optics, tables_->physics, c);
  }
  return echoes;
}

double WeatherModel::wet_ground_factor() const {
  return condition_.kind == WeatherCondition::Kind::rain ? tables_->wet_factor : 1.0;
}

void WeatherModel::apply(Firing& firing, Rng& rng) const {
  switch (condition_.kind) {
    case WeatherCondition::Kind::clear: return;
    case WeatherCondition::Kind::fog: apply_fog(firing, rng); return;
    case WeatherCondition::Kind::rain:
      if (condition_.rain_mm_h > 0.0) {
        apply_rain(firing, rng);
      }
      return;
  }
}

void WeatherModel::apply_fog(Firing& firing, Rng& rng) const {
  const Tables& t = *tables_;
  double nearest = std::numeric_limits<double>::infinity();
  const std::uint8_t before = std::min<std::uint8_t>(firing.count, kMaxEchoesPerFiring);
  std::uint8_t kept = 0;
  for (std::uint8_t i = 0; i < before; ++i) {
    SimEcho e = firing.echoes[i];
    nearest = std::min(nearest, e.range_m);
    const double log_factor = t.log_transmission(e.range_m);
    const double factor = t.attenuation(e.range_m, log_factor);
    if (t.keep(e.intensity, e.range_m, factor, log_factor, rng)) {
      e.intensity *= factor;
      firing.echoes[kept++] = e;
    }
  }
  for (std::uint8_t i = kept; i < before; ++i) {
    firing.echoes[i] = SimEcho{};
  }
  firing.count = kept;

  // One draw decides detection and, rescaled, picks the range from the conditional
  // distribution of detected fog returns.
  const double u = rng.uniform();
  if (u < t.fog_probability) {
    const double r = t.fog_range(u / t.fog_probability);
    if (r <= nearest - kMergeSeparation_m && r > t.optics.overlap_start_m &&
        r <= t.optics.max_range_m) {
      SimEcho fog;
      fog.range_m = r;
      fog.intensity = t.fog_intensity_at(r);
      fog.source = EchoSource::fog;
      firing.add(fog);  // dropped when the firing is full (hard echoes have priority)
    }
  }
}

void WeatherModel::apply_rain(Firing& firing, Rng& rng) const {
  const Tables& t = *tables_;
  const SensorOptics& o = t.optics;
  const std::uint8_t before = std::min<std::uint8_t>(firing.count, kMaxEchoesPerFiring);
  double nearest = std::numeric_limits<double>::infinity();
  for (std::uint8_t i = 0; i < before; ++i) {
    nearest = std::min(nearest, firing.echoes[i].range_m);
  }

  // Drops: a Poisson number of proposals (Knuth, exp(-mean) precomputed), each drawn from
  // the table of (range, diameter) cells, weighted by N(D) dD x beam volume x the cell's
  // best detection probability, then accepted with (detection probability) / (best): the
  // detected drops are those SensorOptics::detected() would accept among all drops.
  std::array<Drop, kMaxEchoesPerFiring> drops;  // only [0, n_drops) is read
  std::size_t n_drops = 0;
  unsigned proposals = 0;
  for (double p = rng.uniform(); p > t.proposal_p0 && proposals < kMaxProposedDrops;
       p *= rng.uniform()) {
    ++proposals;
  }
  for (unsigned k = 0; k < proposals; ++k) {
    const double u = rng.uniform();
    const double x = u * t.proposal_mean;
    // Guide table: the first cell of this slice of the CDF, then a short linear search.
    std::size_t idx =
        t.cell_guide[static_cast<std::size_t>(u * static_cast<double>(kRainGuideSize))];
    const std::size_t last_cell = t.cell_cdf.size() - 1;
    while (idx < last_cell && t.cell_cdf[idx] <= x) {
      ++idx;
    }
    const double lo = idx == 0 ? 0.0 : t.cell_cdf[idx - 1];
    const double w = t.cell_cdf[idx] - lo;
    const double v = w > 0.0 ? std::clamp((x - lo) / w, 0.0, 1.0) : 0.5;
    const RainCell& cell = t.cells[idx];
    const double r = cell.range_lo_m + rng.uniform() * kRainCellRange_m;
    const double accept = rng.uniform();
    if (r > nearest - kMergeSeparation_m || r <= o.overlap_start_m || r > o.max_range_m) {
      continue;  // behind (or merged with) the first hard target: not a separate return
    }
    // The diameter only for proposals in front of the first hard target (the draws above
    // happen for every proposal, in the same order).
    const double d_mm =
        cell.diameter_lo_mm - std::log1p(-v * t.rain_cell_mass) / t.rain_lambda_per_mm;
    const double covered =
        std::min(1.0, (kPi / 4.0 * d_mm * d_mm) / beam_area_mm2(r, t.physics.beam_divergence_factor));
    const double intensity = 100.0 * t.physics.drop_reflectivity * covered;
    if (!(accept * cell.best_probability < detection_probability(o, intensity, r))) {
      continue;
    }
    // Keep the nearest kMaxEchoesPerFiring drops, sorted by range.
    std::size_t pos = n_drops;
    while (pos > 0 && drops[pos - 1].range_m > r) {
      --pos;
    }
    if (pos >= drops.size()) {
      continue;
    }
    const std::size_t last = std::min(n_drops, drops.size() - 1);
    for (std::size_t j = last; j > pos; --j) {
      drops[j] = drops[j - 1];
    }
    drops[pos] = Drop{r, intensity, covered};
    n_drops = std::min(n_drops + 1, drops.size());
  }

  std::uint8_t kept = 0;
  for (std::uint8_t i = 0; i < before; ++i) {
    SimEcho e = firing.echoes[i];
    double log_factor = t.log_transmission(e.range_m);
    double factor = t.attenuation(e.range_m, log_factor);
    if (e.ground) {
      factor *= t.wet_factor;
      log_factor += t.log_wet_factor;
    }
    for (std::size_t j = 0; j < n_drops && drops[j].range_m < e.range_m; ++j) {
      factor *= 1.0 - drops[j].covered;
      log_factor += std::log1p(-drops[j].covered);
    }
    if (t.keep(e.intensity, e.range_m, factor, log_factor, rng)) {
      e.intensity *= factor;
      firing.echoes[kept++] = e;
    }
  }
  for (std::uint8_t i = kept; i < before; ++i) {
    firing.echoes[i] = SimEcho{};
  }
  firing.count = kept;

  for (std::size_t j = 0; j < n_drops; ++j) {
    SimEcho drop;
    drop.range_m = drops[j].range_m;
    drop.intensity = drops[j].intensity;
    drop.source = EchoSource::rain;
    if (!firing.add(drop)) {
      break;  // full: the farther drops are the ones left out
    }
  }
}

}  // namespace lidarwx::sim
