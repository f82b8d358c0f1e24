// Scene generator, ray caster and the spinning-sensor source: analytic geometry, the cull,
// determinism, scenario promises, motion, retro-reflectors, vegetation, throughput.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "lidarwx/sim/scene.hpp"
#include "lidarwx/sim/scene_source.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace sim = lidarwx::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Velodyne convention: azimuth clockwise from +x.
sim::Vec3 direction(double elevation_deg, double azimuth_deg) {
  const double el = elevation_deg * kPi / 180.0;
  const double az = azimuth_deg * kPi / 180.0;
  return {std::cos(el) * std::cos(az), -std::cos(el) * std::sin(az), std::sin(el)};
}

sim::Surface surface(double reflectivity, double leaf_density = 0.0) {
  sim::Surface s;
  s.reflectivity = reflectivity;
  s.leaf_density_per_m = leaf_density;
  return s;
}

sim::Box box(double x, double y, double z, double hx, double hy, double hz, double refl) {
  sim::Box b;
  b.center = {x, y, z};
  b.half = {hx, hy, hz};
  b.surface = surface(refl);
  return b;
}

sim::RayEchoes cast(const sim::Scene& scene, const sim::Vec3& o, const sim::Vec3& d,
                    double t = 0.0, std::uint64_t stream = 0) {
  sim::Rng rng(7, stream);
  sim::RayEchoes e;
  scene.cast(o, d, t, rng, e);
  return e;
}

// Non-ground echoes of one revolution inside the paper's near ego-lane region, in the
// sensor frame (the scenario's mount: the world frame shifted down by the mount height).
struct RoiStats {
  int points = 0;
  double mean_x = 0.0;
  double mean_y = 0.0;
};

RoiStats roi_stats(sim::Scene scene, double scene_start_s) {
  sim::SceneSourceConfig config;
  config.scene_start_s = scene_start_s;
  config.extra_cdeg = 0;
  config.mount_height_m = scene.info().mount_height_m;
  sim::SceneSource source(std::move(scene), config, 1, 3);
  RoiStats s;
  sim::FiringGroup g;
  while (source.next(g)) {
    for (const sim::Firing& f : g.firings) {
      for (std::size_t i = 0; i < f.count; ++i) {
        const sim::SimEcho& e = f.echoes[i];
        sim::Vec3 o;
        sim::Vec3 d;
        source.ray(f.laser, f.azimuth_deg, &o, &d);
        const double x = o.x + e.range_m * d.x;
        const double y = o.y + e.range_m * d.y;
        if (!e.ground && x >= 5.0 && x <= 20.0 && std::fabs(y) < 1.5) {
          ++s.points;
          s.mean_x += x;
          s.mean_y += y;
        }
      }
    }
  }
  if (s.points > 0) {
    s.mean_x /= s.points;
    s.mean_y /= s.points;
  }
  return s;
}

}  // namespace

TEST(Scene, NamesRoundTrip) {
  for (sim::ScenarioType t : sim::kScenarioTypes) {
    sim::ScenarioType parsed{};
    ASSERT_TRUE(sim::parse_scenario(sim::to_string(t), &parsed));
    EXPECT_EQ(parsed, t);
    EXPECT_NE(sim::scenario_names().find(sim::to_string(t)), std::string::npos);
  }
  EXPECT_FALSE(sim::is_scenario("highway"));
}

TEST(Scene, FlatGroundGivesAnalyticRanges) {
  sim::Scene scene;  // ground only, reflectivity 12, no texture
  const double h = 1.8;
  for (int el = -15; el <= 15; el += 2) {
    for (double az = 0.0; az < 360.0; az += 7.3) {
      const sim::RayEchoes e = cast(scene, {0.0, 0.0, h}, direction(el, az));
      if (el > 0) {
        EXPECT_EQ(e.count, 0U);
        continue;
      }
      const double s = std::sin(-el * kPi / 180.0);
      ASSERT_EQ(e.count, 1U);
      EXPECT_NEAR(e.echoes[0].range_m, h / s, 1e-3) << "el " << el;
      EXPECT_NEAR(e.echoes[0].intensity, 12.0 * s, 1e-9);  // Lambertian: cos = sin(-el)
      EXPECT_TRUE(e.echoes[0].ground);
    }
  }
}

TEST(SceneSource, FlatGroundRangesIncludeTheLaserOffsets) {
  sim::SceneSourceConfig config;
  config.detect = false;
  sim::SceneSource source(sim::Scene{}, config, 1, 1);
  const lidarwx::LaserGeometry& geo = lidarwx::kVlp16Geometry;
  sim::FiringGroup g;
  int checked = 0;
  while (source.next(g)) {
    for (const sim::Firing& f : g.firings) {
      const double el = geo.elevation_cdeg[f.laser] * 0.01;
      if (el > 0.0) {
        EXPECT_EQ(f.count, 0U);
        continue;
      }
      // The decoder puts the beam origin at the vertical offset: z = R sin(el) + offset.
      const double offset = static_cast<double>(geo.vertical_offset_q[f.laser]) * 0.002 *
                            0x1.0p-30;
      ASSERT_EQ(f.count, 1U);
      EXPECT_NEAR(f.echoes[0].range_m, (1.8 + offset) / std::sin(-el * kPi / 180.0), 1e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
}

TEST(SceneSource, MountPitchTiltsTheBeamsDown) {
  sim::SceneSourceConfig config;
  config.detect = false;
  config.pitch_deg = 5.0;
  config.start_azimuth_cdeg = 0;
  sim::SceneSource source(sim::Scene{}, config, 1, 1);
  sim::FiringGroup g;
  ASSERT_TRUE(source.next(g));
  const sim::Firing& f = g.firings[0];  // laser 0, -15 deg, azimuth 0: straight ahead
  ASSERT_EQ(f.azimuth_deg, 0.0);
  ASSERT_EQ(f.count, 1U);
  const double offset =
      static_cast<double>(lidarwx::kVlp16Geometry.vertical_offset_q[0]) * 0.002 * 0x1.0p-30;
  const double p = 5.0 * kPi / 180.0;
  const double expected = (1.8 + offset * std::cos(p)) / std::sin(20.0 * kPi / 180.0);
  EXPECT_NEAR(f.echoes[0].range_m, expected, 1e-3);
}

TEST(Scene, BoxAndCylinderAtKnownPositions) {
  sim::Scene scene;
  scene.add(box(12.0, 0.0, 1.0, 1.0, 1.0, 1.0, 40.0));  // front face at x = 11
  sim::Cylinder c;
  c.x = 0.0;
  c.y = 10.0;  // to the left: azimuth 270
  c.z_min = 0.0;
  c.z_max = 2.0;
  c.radius = 0.5;
  c.surface = surface(20.0);
  scene.add(c);
  sim::Box retro = box(-10.0, 0.0, 1.5, 0.05, 2.0, 1.0, 220.0);  // behind: azimuth 180
  retro.yaw_rad = 0.4;
  scene.add(retro);
  for (bool indexed : {false, true}) {
    if (indexed) {
      scene.prepare(0.0, 0.0, 0.0, 1.0);
    }
    for (double az : {0.0, 2.0, -4.0}) {
      const sim::RayEchoes e = cast(scene, {0.0, 0.0, 1.8}, direction(0.0, az));
      ASSERT_EQ(e.count, 1U);
      const double ca = std::cos(az * kPi / 180.0);
      EXPECT_NEAR(e.echoes[0].range_m, 11.0 / ca, 1e-9);
      EXPECT_NEAR(e.echoes[0].intensity, 40.0 * ca, 1e-9);
      EXPECT_FALSE(e.echoes[0].ground);
    }
    const sim::RayEchoes side = cast(scene, {0.0, 0.0, 1.8}, direction(0.0, 270.0));
    ASSERT_EQ(side.count, 1U);
    EXPECT_NEAR(side.echoes[0].range_m, 9.5, 1e-9);
    EXPECT_NEAR(side.echoes[0].intensity, 20.0, 1e-9);
    // Retro-reflection has no angle dependence: 0.4 rad off the normal, still 220.
    const sim::RayEchoes back = cast(scene, {0.0, 0.0, 1.8}, direction(0.0, 180.0));
    ASSERT_EQ(back.count, 1U);
    EXPECT_NEAR(back.echoes[0].range_m, (10.0 - 0.05 / std::cos(0.4)), 1e-9);
    EXPECT_DOUBLE_EQ(back.echoes[0].intensity, 220.0);
  }
}

TEST(Scene, CulledCastMatchesBruteForce) {
  for (sim::ScenarioType type : sim::kScenarioTypes) {
    const sim::Scene plain = sim::Scene::generate(type, 11);
    sim::Scene indexed = plain;
    indexed.prepare(0.0, 0.0, 0.0, 0.5);
    sim::Rng pick(99, static_cast<std::uint64_t>(type));
    for (int i = 0; i < 20000; ++i) {
      // Origins within the index's tolerance of the viewpoint, as a tilted sensor's are.
      const sim::Vec3 o{0.02 * (pick.uniform() - 0.5), 0.02 * (pick.uniform() - 0.5),
                        1.8 + 0.02 * (pick.uniform() - 0.5)};
      const sim::Vec3 d = direction(-16.0 + 32.0 * pick.uniform(), 360.0 * pick.uniform());
      const double t = 0.5 * pick.uniform();
      const sim::RayEchoes a = cast(plain, o, d, t, static_cast<std::uint64_t>(i));
      const sim::RayEchoes b = cast(indexed, o, d, t, static_cast<std::uint64_t>(i));
      ASSERT_EQ(a.count, b.count) << sim::to_string(type) << " ray " << i;
      for (std::size_t k = 0; k < a.count; ++k) {
        ASSERT_EQ(a.echoes[k].range_m, b.echoes[k].range_m);
        ASSERT_EQ(a.echoes[k].intensity, b.echoes[k].intensity);
      }
    }
    // The cull pays off in large scenes; a hall's four walls are in every sector.
    if (plain.primitive_count() > 100) {
      EXPECT_LT(indexed.mean_candidates(), 0.2 * static_cast<double>(plain.primitive_count()))
          << sim::to_string(type);
    }
  }
}

TEST(SceneSource, GroupsFollowTheSensorTiming) {
  sim::SceneSourceConfig config;
  sim::SceneSource source(sim::Scene::generate(sim::ScenarioType::inner_city, 1), config, 2, 1);
  // 600 rpm: 39.81 cdeg per 110.592 us block; two turns plus the 11-degree tail.
  EXPECT_EQ(source.total_groups(),
            static_cast<std::uint64_t>(std::ceil((72000.0 + 1100.0) / 39.81312)));
  sim::FiringGroup g;
  std::uint64_t n = 0;
  std::uint32_t expected_azimuth = 17900;
  while (source.next(g)) {
    EXPECT_EQ(g.azimuth_cdeg, expected_azimuth);
    EXPECT_GE(g.step_cdeg, 39);
    EXPECT_LE(g.step_cdeg, 40);
    EXPECT_EQ(g.timestamp_us, 800000000U + static_cast<std::uint32_t>(n * 110592U / 1000U));
    EXPECT_DOUBLE_EQ(g.time_s, 1700000000.0 + static_cast<double>(n) * 110.592e-6);
    for (std::uint32_t k = 0; k < 32; ++k) {
      EXPECT_EQ(g.firings[k].laser, k % 16);
      EXPECT_EQ(g.firings[k].elevation_deg,
                lidarwx::kVlp16Geometry.elevation_cdeg[k % 16] * 0.01);
      EXPECT_EQ(g.firings[k].azimuth_deg,
                lidarwx::vlp16::interpolate_azimuth(g.azimuth_cdeg, g.step_cdeg, k) * 0.01);
    }
    expected_azimuth = (g.azimuth_cdeg + g.step_cdeg) % 36000U;
    ++n;
  }
  EXPECT_EQ(n, source.total_groups());
  EXPECT_FALSE(source.next(g));
}

TEST(SceneSource, SameSeedSameEchoesOtherSeedOtherScene) {
  auto run = [](std::uint64_t seed) {
    std::vector<sim::FiringGroup> groups;
    auto source = sim::make_scene_source("inner_city", 1, seed);
    sim::FiringGroup g;
    while (source->next(g)) {
      groups.push_back(g);
    }
    return groups;
  };
  const auto a = run(5);
  const auto b = run(5);
  const auto c = run(6);
  ASSERT_EQ(a.size(), b.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t k = 0; k < 32; ++k) {
      const sim::Firing& fa = a[i].firings[k];
      const sim::Firing& fb = b[i].firings[k];
      const sim::Firing& fc = c[i].firings[k];
      ASSERT_EQ(fa.count, fb.count);
      for (std::size_t e = 0; e < fa.count; ++e) {
        ASSERT_EQ(fa.echoes[e].range_m, fb.echoes[e].range_m);  // bit for bit
        ASSERT_EQ(fa.echoes[e].intensity, fb.echoes[e].intensity);
        ASSERT_EQ(fa.echoes[e].ground, fb.echoes[e].ground);
      }
      differing += fa.count != fc.count ||
                   (fa.count > 0 && fa.echoes[0].range_m != fc.echoes[0].range_m);
    }
  }
  EXPECT_GT(differing, 1000U);
  for (sim::ScenarioType t : sim::kScenarioTypes) {
    const sim::Scene one = sim::Scene::generate(t, 1);
    const sim::Scene two = sim::Scene::generate(t, 2);
    int differ = 0;
    for (int i = 0; i < 3600; ++i) {
      const sim::Vec3 d = direction(-15.0 + 2.0 * (i % 16), 0.1 * i);
      const sim::RayEchoes a1 = cast(one, {0.0, 0.0, 1.8}, d);
      const sim::RayEchoes a2 = cast(two, {0.0, 0.0, 1.8}, d);
      differ += a1.count != a2.count ||
                (a1.count > 0 && (a1.echoes[0].range_m != a2.echoes[0].range_m ||
                                  a1.echoes[0].intensity != a2.echoes[0].intensity));
    }
    EXPECT_GT(differ, 360) << sim::to_string(t);
  }
}

TEST(Scene, EveryScenarioKeepsItsEgoLanePromise) {
  for (sim::ScenarioType type : sim::kScenarioTypes) {
    if (type == sim::ScenarioType::indoor_hall || type == sim::ScenarioType::bench) {
      continue;  // no road: furniture may hide the front wall, and that is the point of it
    }
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      sim::Scene scene = sim::Scene::generate(type, seed);
      const sim::ScenarioInfo info = scene.info();
      EXPECT_EQ(info.type, type);
      if (type != sim::ScenarioType::empty_road && type != sim::ScenarioType::inner_city &&
          type != sim::ScenarioType::roof_mount) {
        EXPECT_TRUE(info.ego_lane_object) << sim::to_string(type);
      }
      const RoiStats s = roi_stats(std::move(scene), info.ego_lane_from_s);
      if (info.ego_lane_object) {  // 150 seeds tried: at least 24 (a dark pedestrian at 15 m)
        EXPECT_GE(s.points, 10) << sim::to_string(type) << " seed " << seed;
      } else {
        EXPECT_EQ(s.points, 0) << sim::to_string(type) << " seed " << seed;
      }
    }
  }
}

TEST(Scene, MovingObjectsMoveBetweenFrames) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const sim::Scene approaching = sim::Scene::generate(sim::ScenarioType::approaching_car, seed);
    const RoiStats a0 = roi_stats(approaching, 0.0);
    const RoiStats a1 = roi_stats(approaching, 1.0);  // frame 10 at 10 Hz
    EXPECT_LT(a1.mean_x, a0.mean_x - 0.5);
    const sim::Scene leaving = sim::Scene::generate(sim::ScenarioType::leaving_car, seed);
    const RoiStats l0 = roi_stats(leaving, 0.0);
    const RoiStats l1 = roi_stats(leaving, 1.0);
    EXPECT_GT(l1.mean_x, l0.mean_x + 0.5);
    const sim::Scene crossing =
        sim::Scene::generate(sim::ScenarioType::crossing_pedestrian, seed);
    const RoiStats c0 = roi_stats(crossing, 0.0);
    const RoiStats c1 = roi_stats(crossing, 0.5);
    EXPECT_GT(c1.mean_y, c0.mean_y + 0.3);
  }
  // Consecutive frames of one source differ too: the oncoming traffic of a jam moves.
  auto source = sim::make_scene_source("traffic_jam", 3, 4);
  std::vector<sim::FiringGroup> groups;
  sim::FiringGroup g;
  while (source->next(g)) {
    groups.push_back(g);
  }
  const std::size_t per_turn = 905;
  std::size_t changed = 0;
  for (std::size_t i = 0; i + 2 * per_turn < groups.size(); ++i) {
    for (std::size_t k = 0; k < 32; ++k) {
      const sim::Firing& f0 = groups[i].firings[k];
      const sim::Firing& f2 = groups[i + 2 * per_turn].firings[k];
      changed += f0.count != f2.count ||
                 (f0.count > 0 && std::fabs(f0.echoes[0].range_m - f2.echoes[0].range_m) > 1.0);
    }
  }
  EXPECT_GT(changed, 50U);
}

TEST(Scene, RetroReflectorsReturnAbove100) {
  for (sim::ScenarioType type : {sim::ScenarioType::traffic_jam,
                                 sim::ScenarioType::approaching_car,
                                 sim::ScenarioType::leaving_car}) {
    auto source = sim::make_scene_source(sim::to_string(type), 1, 2);
    sim::FiringGroup g;
    int retro = 0;
    double max_diffuse = 0.0;
    while (source->next(g)) {
      for (const sim::Firing& f : g.firings) {
        for (std::size_t i = 0; i < f.count; ++i) {
          retro += f.echoes[i].intensity > 100.0;
          if (f.echoes[i].intensity <= 100.0) {
            max_diffuse = std::max(max_diffuse, f.echoes[i].intensity);
          }
        }
      }
    }
    EXPECT_GT(retro, 5) << sim::to_string(type);
    EXPECT_LE(max_diffuse, 100.0);
  }
}

TEST(Scene, VegetationGivesSeveralEchoesNearestFirst) {
  sim::Scene scene;
  sim::Box hedge = box(11.0, 0.0, 1.0, 1.0, 3.0, 1.0, 45.0);  // x 10..12
  hedge.surface = surface(45.0, 1.0);
  scene.add(hedge);
  scene.add(box(20.5, 0.0, 2.0, 0.5, 5.0, 2.0, 30.0));  // wall at x = 20
  scene.prepare(0.0, 0.0, 0.0, 1.0);
  int multi = 0;
  int wall_through_hedge = 0;
  int stopped_in_hedge = 0;
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const sim::RayEchoes e = cast(scene, {0.0, 0.0, 1.0}, direction(0.0, 0.0), 0.0, i);
    multi += e.count >= 2;
    for (std::size_t k = 1; k < e.count; ++k) {
      EXPECT_LT(e.echoes[k - 1].range_m, e.echoes[k].range_m);
    }
    for (std::size_t k = 0; k < e.count; ++k) {
      const double r = e.echoes[k].range_m;
      EXPECT_TRUE((r >= 10.0 && r <= 12.0) || r == 20.0) << r;
    }
    if (e.count > 0 && e.echoes[e.count - 1].range_m == 20.0) {
      ++wall_through_hedge;
      EXPECT_LE(e.echoes[e.count - 1].intensity, 30.0);
    } else {
      ++stopped_in_hedge;
    }
  }
  EXPECT_GT(multi, 200);
  EXPECT_GT(wall_through_hedge, 100);
  EXPECT_GT(stopped_in_hedge, 10);
}

// Throughput, printed and never asserted: a VLP-16 fires ~289 000 times per second.
TEST(Scene, CastThroughput) {
  for (sim::ScenarioType type : {sim::ScenarioType::inner_city, sim::ScenarioType::traffic_jam}) {
    sim::Scene scene = sim::Scene::generate(type, 3);
    scene.prepare(0.0, 0.0, 0.0, 0.1);
    std::size_t echoes = 0;
    const std::size_t rays = 400000;
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < rays; ++i) {
      const double az = 360.0 * static_cast<double>(i) / static_cast<double>(rays);
      sim::Rng rng(1, i);
      sim::RayEchoes e;
      scene.cast({0.0, 0.0, 1.8}, direction(-15.0 + 2.0 * static_cast<double>(i % 16), az),
                 0.05, rng, e);
      echoes += e.count;
    }
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("[ info ] %s: %zu primitives, %.1f candidates per sector, %.2f M casts/s, "
                "%.2f echoes per ray\n",
                sim::to_string(type), scene.primitive_count(), scene.mean_candidates(),
                static_cast<double>(rays) / s * 1e-6,
                static_cast<double>(echoes) / static_cast<double>(rays));

    auto source = sim::make_scene_source(sim::to_string(type), 5, 3);
    sim::FiringGroup g;
    const auto start2 = std::chrono::steady_clock::now();
    while (source->next(g)) {
    }
    const double s2 =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start2).count();
    const double sensor_s = static_cast<double>(source->total_groups()) * 110.592e-6;
    std::printf("[ info ] %s: SceneSource %.2f M firings/s, %.0fx real time\n",
                sim::to_string(type),
                static_cast<double>(source->total_groups()) * 32.0 / s2 * 1e-6, sensor_s / s2);
  }
}
