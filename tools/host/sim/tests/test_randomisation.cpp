// Physics and sensor randomisation: per-source variants from the dataset spec's [physics]
// and [sensor] tables, the sensor calibration, and scenes seen by other Velodyne layouts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/sim/dataset.hpp"
#include "lidarwx/sim/resampled_scene_source.hpp"
#include "lidarwx/sim/simulation.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx::sim {
namespace {

namespace fs = std::filesystem;

const std::string kHead =
    "name = \"x\"\nseed = 5\nreturn_modes = [\"dual\"]\n[conditions]\nclear = true\n"
    "[[sources]]\nname = \"a\"\nsplit = \"train\"\nscene = \"empty_road\"\nframes = 1\n";

bool parse(const std::string& tail, DatasetSpec* spec, std::string* error) {
  return parse_dataset_spec(kHead + tail, "/d/s.toml", spec, error);
}

TEST(Randomisation, EachSourceDrawsItsOwnVariantDeterministicallyWithinTheRanges) {
  DatasetSpec spec;
  std::string error;
  ASSERT_TRUE(parse("[physics]\nnear_field_m = [15, 45]\ndrop_reflectivity = "
                    "{ log_uniform = [0.13, 0.8] }\nnoise_sigma = 0.5\n"
                    "[sensor]\nintensity_gain = { log_uniform = [0.05, 2.0] }\n"
                    "rounding = [\"nearest\", \"floor\"]\npitch_deg = [-2, 2]\n",
                    &spec, &error))
      << error;
  std::set<double> near_fields;
  std::size_t below_geometric_mean = 0;
  std::size_t floors = 0;
  for (int i = 0; i < 200; ++i) {
    const std::string name = "source_" + std::to_string(i);
    const PhysicsVariant p = sample_physics(spec.randomisation, spec.seed, name);
    const SensorVariant s = sample_sensor(spec.randomisation, spec.seed, name);
    EXPECT_GE(p.near_field_m, 15.0);
    EXPECT_LE(p.near_field_m, 45.0);
    EXPECT_GE(p.drop_reflectivity, 0.13);
    EXPECT_LE(p.drop_reflectivity, 0.8);
    EXPECT_EQ(p.noise_sigma, 0.5);
    EXPECT_EQ(p.fog_backscatter_times_mor, PhysicsVariant{}.fog_backscatter_times_mor);
    EXPECT_GE(s.intensity_gain, 0.05);
    EXPECT_LE(s.intensity_gain, 2.0);
    EXPECT_GE(s.pitch_deg, -2.0);
    EXPECT_LE(s.pitch_deg, 2.0);
    below_geometric_mean += s.intensity_gain < std::sqrt(0.05 * 2.0) ? 1U : 0U;
    floors += s.rounding == IntensityRounding::floor ? 1U : 0U;
    near_fields.insert(p.near_field_m);
    // Same seed and name, same variant.
    EXPECT_EQ(sample_physics(spec.randomisation, spec.seed, name).near_field_m, p.near_field_m);
    EXPECT_EQ(sample_sensor(spec.randomisation, spec.seed, name).intensity_gain, s.intensity_gain);
  }
  EXPECT_EQ(near_fields.size(), 200U);  // every source its own variant
  // Log-uniform: about half below the geometric mean; both roundings drawn.
  EXPECT_GT(below_geometric_mean, 70U);
  EXPECT_LT(below_geometric_mean, 130U);
  EXPECT_GT(floors, 70U);
  EXPECT_LT(floors, 130U);
  // Another seed, other variants.
  EXPECT_NE(sample_physics(spec.randomisation, spec.seed + 1, "source_0").near_field_m,
            sample_physics(spec.randomisation, spec.seed, "source_0").near_field_m);
}

TEST(Randomisation, WithoutTablesEverySourceHasTheDefaultVariants) {
  DatasetSpec spec;
  std::string error;
  ASSERT_TRUE(parse("", &spec, &error)) << error;
  EXPECT_TRUE(spec.randomisation.empty());
  const PhysicsVariant p = source_physics(spec, spec.sources[0]);
  const SensorVariant s = source_sensor(spec, spec.sources[0]);
  EXPECT_EQ(variant_csv_row(p, s), variant_csv_row(PhysicsVariant{}, SensorVariant{}));
  EXPECT_TRUE(s.is_identity_calibration());
  EXPECT_EQ(spec.sources[0].sensor, "vlp16");
}

// The default variant is the simulator as it was: the same receiver, the same weather.
TEST(Randomisation, TheDefaultVariantChangesNoDraw) {
  const SensorOptics o = PhysicsVariant{}.optics();
  const SensorOptics d{};
  EXPECT_EQ(o.k_far, d.k_far);
  EXPECT_EQ(o.near_field_m, d.near_field_m);
  EXPECT_EQ(o.noise_sigma, d.noise_sigma);
  EXPECT_EQ(o.overlap_start_m, d.overlap_start_m);
  EXPECT_EQ(o.overlap_full_m, d.overlap_full_m);
  for (const WeatherCondition c : {WeatherCondition::fog(30.0), WeatherCondition::rain(30.0)}) {
    const WeatherModel before(c);
    const WeatherModel variant(c, PhysicsVariant{});
    EXPECT_EQ(before.extinction_per_m(), variant.extinction_per_m());
    EXPECT_EQ(before.fog_echo_probability(), variant.fog_echo_probability());
    EXPECT_EQ(before.rain_echo_rate(), variant.rain_echo_rate());
    for (int k = 0; k < 2000; ++k) {
      Firing a;
      a.add(target_echo(5.0 + 0.02 * k, 40.0, k % 3 == 0));
      Firing b = a;
      Rng ra(3, static_cast<std::uint64_t>(k));
      Rng rb(3, static_cast<std::uint64_t>(k));
      before.apply(a, ra);
      variant.apply(b, rb);
      ASSERT_EQ(a.count, b.count);
      for (std::uint8_t i = 0; i < a.count; ++i) {
        EXPECT_EQ(a.echoes[i].range_m, b.echoes[i].range_m);
        EXPECT_EQ(a.echoes[i].intensity, b.echoes[i].intensity);
      }
    }
  }
}

// Every physics field reaches the model: each moves the quantity it is about.
TEST(Randomisation, PhysicsFieldsChangeTheWeather) {
  PhysicsVariant p;
  p.extinction_factor = 0.77;
  EXPECT_NEAR(WeatherModel(WeatherCondition::fog(30.0), p).extinction_per_m(),
              0.77 * std::log(20.0) / 30.0, 1e-12);
  PhysicsVariant bright;
  bright.fog_backscatter_times_mor = 0.092;
  EXPECT_GT(WeatherModel(WeatherCondition::fog(40.0), bright).fog_echo_probability(),
            WeatherModel(WeatherCondition::fog(40.0)).fog_echo_probability());
  PhysicsVariant drops;
  drops.drop_reflectivity = 0.8;
  EXPECT_GT(WeatherModel(WeatherCondition::rain(15.0), drops).rain_echo_rate(),
            WeatherModel(WeatherCondition::rain(15.0)).rain_echo_rate());
  PhysicsVariant n0;
  n0.marshall_palmer_n0_factor = 2.0;
  EXPECT_NEAR(WeatherModel(WeatherCondition::rain(15.0), n0).extinction_per_m(),
              2.0 * WeatherModel(WeatherCondition::rain(15.0)).extinction_per_m(), 1e-12);
  PhysicsVariant wet;
  wet.wet_ground_max_loss = 0.8;
  EXPECT_NEAR(WeatherModel(WeatherCondition::rain(30.0), wet).wet_ground_factor(), 0.2, 1e-12);
  // Forward scattering: a far echo in dense fog keeps more of its intensity.
  PhysicsVariant forward;
  forward.forward_scatter_reduction = 0.5;
  forward.noise_sigma = 0.0;
  PhysicsVariant plain;
  plain.noise_sigma = 0.0;
  Firing a;
  a.add(target_echo(20.0, 250.0));
  Firing b = a;
  Rng r1(1, 1);
  Rng r2(1, 1);
  WeatherModel(WeatherCondition::fog(60.0), plain).apply(a, r1);
  WeatherModel(WeatherCondition::fog(60.0), forward).apply(b, r2);
  ASSERT_GE(a.count, 1U);
  ASSERT_GE(b.count, 1U);
  double ia = 0.0;
  double ib = 0.0;
  for (std::uint8_t i = 0; i < a.count; ++i) if (a.echoes[i].source == EchoSource::target) ia = a.echoes[i].intensity;
  for (std::uint8_t i = 0; i < b.count; ++i) if (b.echoes[i].source == EchoSource::target) ib = b.echoes[i].intensity;
  // alpha R = 0.0499 * 20 ~ 1.0 < onset 2: the same. Beyond the onset, more is kept.
  EXPECT_EQ(ia, ib);
  Firing c;
  c.add(target_echo(20.0, 250.0));
  Firing d = c;
  WeatherModel(WeatherCondition::fog(25.0), plain).apply(c, r1);
  WeatherModel(WeatherCondition::fog(25.0), forward).apply(d, r2);
  double ic = 0.0;
  double id = 0.0;
  for (std::uint8_t i = 0; i < c.count; ++i) if (c.echoes[i].source == EchoSource::target) ic = c.echoes[i].intensity;
  for (std::uint8_t i = 0; i < d.count; ++i) if (d.echoes[i].source == EchoSource::target) id = d.echoes[i].intensity;
  // alpha R = 0.1198 * 20 = 2.40: plain 250 exp(-4.79), forward 250 exp(-2 (2 + 0.5 * 0.40)).
  const double depth = std::log(20.0) / 25.0 * 20.0;
  EXPECT_NEAR(ic, 250.0 * std::exp(-2.0 * depth), 1e-6);
  EXPECT_NEAR(id, 250.0 * std::exp(-2.0 * (2.0 + 0.5 * (depth - 2.0))), 1e-6);
  EXPECT_GT(id, 1.4 * ic);
}

TEST(SensorVariant, GainCurveRoundingClampAndMinimumRangeAsSpecified) {
  SensorVariant s;
  s.intensity_gain = 0.5;
  s.intensity_gamma = 2.0;
  // 255 * 0.5 * (100 / 255)^2 = 19.607...
  EXPECT_NEAR(s.reported_intensity(100.0), 255.0 * 0.5 * (100.0 / 255.0) * (100.0 / 255.0), 1e-12);
  s.rounding = IntensityRounding::floor;
  EXPECT_EQ(s.reported_intensity(100.0), 19.0);
  SensorVariant clamp;
  clamp.intensity_gain = 2.0;
  clamp.intensity_clamp_max = 110.0;
  EXPECT_EQ(clamp.reported_intensity(40.0), 80.0);
  EXPECT_EQ(clamp.reported_intensity(100.0), 110.0);
  SensorVariant blank;
  blank.min_range_m = 2.5;
  Firing f;
  f.add(target_echo(1.2, 30.0));
  f.add(target_echo(2.6, 31.0));
  f.add(target_echo(9.0, 32.0));
  blank.apply(f);
  ASSERT_EQ(f.count, 2U);
  EXPECT_EQ(f.echoes[0].range_m, 2.6);
  EXPECT_EQ(f.echoes[1].intensity, 32.0);
  // The default changes nothing.
  Firing g;
  g.add(target_echo(1.2, 30.4));
  SensorVariant{}.apply(g);
  ASSERT_EQ(g.count, 1U);
  EXPECT_EQ(g.echoes[0].intensity, 30.4);
}

TEST(Randomisation, SpecErrorsNameTheKey) {
  DatasetSpec spec;
  std::string error;
  EXPECT_FALSE(parse("[physics]\nnear_field_m = [45, 15]\n", &spec, &error));
  EXPECT_NE(error.find("physics.near_field_m"), std::string::npos) << error;
  EXPECT_NE(error.find("lo 45 > hi 15"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_FALSE(parse("[physics]\nnear_feild_m = [15, 45]\n", &spec, &error));
  EXPECT_NE(error.find("physics.near_feild_m: unknown key"), std::string::npos) << error;
  EXPECT_FALSE(parse("[sensor]\nintensity_gain = { log_uniform = [0, 2] }\n", &spec, &error));
  EXPECT_NE(error.find("sensor.intensity_gain"), std::string::npos) << error;
  EXPECT_FALSE(parse("[sensor]\nrounding = [\"ceil\"]\n", &spec, &error));
  EXPECT_NE(error.find("sensor.rounding"), std::string::npos) << error;
  EXPECT_FALSE(parse("[physics]\ndrop_reflectivity = [0.1, 3]\n", &spec, &error));
  EXPECT_NE(error.find("physics.drop_reflectivity"), std::string::npos) << error;
  EXPECT_FALSE(parse("layout = \"hdl99\"\n", &spec, &error));
  EXPECT_NE(error.find("sources[0].layout"), std::string::npos) << error;
  EXPECT_FALSE(parse("colour = 1\n", &spec, &error));
  EXPECT_NE(error.find("sources[0].colour: unknown key"), std::string::npos) << error;
  ASSERT_TRUE(parse("layout = \"hdl64e\"\n", &spec, &error)) << error;
  EXPECT_EQ(spec.sources[0].sensor, "hdl64e_resampled");
  EXPECT_FALSE(parse("[extra]\nx = 1\n", &spec, &error));
  EXPECT_NE(error.find("extra: unknown key"), std::string::npos) << error;
}

TEST(ResampledScene, ElevationTablesHaveTheirBeamCountsAndSpan) {
  EXPECT_EQ(beam_elevations_deg(BeamLayout::hdl32e).size(), 32U);
  EXPECT_EQ(beam_elevations_deg(BeamLayout::hdl64e).size(), 64U);
  EXPECT_EQ(beam_elevations_deg(BeamLayout::vls128).size(), 128U);
  EXPECT_NEAR(beam_elevations_deg(BeamLayout::hdl32e).front(), -30.67, 1e-9);
  EXPECT_NEAR(beam_elevations_deg(BeamLayout::hdl32e).back(), 10.67, 1e-2);
  EXPECT_NEAR(beam_elevations_deg(BeamLayout::hdl64e).front(), -8.0 - 1.0 / 3.0, 1e-9);
  EXPECT_NEAR(beam_elevations_deg(BeamLayout::vls128).back(), 15.0, 1e-9);
}

// A scene ray-cast by a 64-beam sensor in fog, resampled: VLP-16 packets that decode into
// complete frames with returns, and fog near the sensor.
TEST(ResampledScene, A64BeamSceneGivesVlp16PacketsThatDecode) {
  const fs::path dir = fs::temp_directory_path() / "lidarwx_sim_resampled64";
  fs::create_directories(dir);
  SimulationSpec spec;
  spec.scene = "empty_road";
  spec.frames = 2;
  spec.condition = WeatherCondition::fog(30.0);
  spec.sensor.layout = BeamLayout::hdl64e;
  spec.seed = 9;
  spec.output_path = (dir / "hdl64.pcap").string();
  SimulationResult result;
  std::string error;
  ASSERT_TRUE(simulate(spec, &result, &error)) << error;
  EXPECT_GE(result.complete_frames, 2U);
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
  std::vector<host::RecordedDatagram> datagrams;
  ASSERT_TRUE(host::read_recording(spec.output_path, host::CaptureOptions{}, &datagrams, &error))
      << error;
  std::size_t complete_with_returns = 0;
  for (const auto& d : datagrams) {
    const DatagramOutcome o =
        pipeline.process_datagram(d.bytes.data(), d.bytes.size(), d.host_time_us);
    for (std::uint8_t i = 0; i < o.frames_completed; ++i) {
      const FrameResult& f = pipeline.completed_frame(i);
      complete_with_returns += f.info.complete && f.features.valid(Feature::mean_r_echo1) ? 1U : 0U;
    }
  }
  EXPECT_GE(complete_with_returns, 2U);
  const DecodeCounters& c = pipeline.counters();
  EXPECT_EQ(c.wrong_size + c.bad_block_flag + c.non_monotonic_azimuth + c.dual_pair_mismatch, 0U);
  // A recording cannot be ray-cast by another layout.
  SimulationSpec bad = spec;
  bad.scene.clear();
  bad.input_path = test::test_data_path("rustlidar_strongest_2018.pcap");
  EXPECT_FALSE(simulate(bad, &result, &error));
  EXPECT_NE(error.find("layout"), std::string::npos) << error;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lidarwx::sim

namespace lidarwx::sim {
namespace {

// v1 keeps loading with the default variants; v2 randomises and names every sensor group.
TEST(Randomisation, TheCommittedSpecsLoad) {
  const std::string dir = test::test_data_path("../../tools/data/datasets/");
  DatasetSpec v1;
  DatasetSpec v2;
  std::string error;
  ASSERT_TRUE(load_dataset_spec(dir + "weather_v1.toml", &v1, &error)) << error;
  EXPECT_TRUE(v1.randomisation.empty());
  ASSERT_TRUE(load_dataset_spec(dir + "weather_v2.toml", &v2, &error)) << error;
  EXPECT_GE(v2.randomisation.physics.size(), 13U);
  EXPECT_GE(v2.randomisation.sensor.size(), 7U);
  std::set<std::string> groups;
  for (const DatasetSource& s : v2.sources) groups.insert(s.sensor);
  for (const char* g : {"vlp16", "hdl32e_resampled", "hdl64e_resampled", "vls128_resampled",
                        "hdl32e_real", "vlp32c_real"}) {
    EXPECT_EQ(groups.count(g), 1U) << g;
  }
}

}  // namespace
}  // namespace lidarwx::sim
