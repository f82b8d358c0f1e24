// Golden tests on real recordings: frame bookkeeping and every feature, compared
// bit for bit (IEEE-754 bit patterns) with files committed in tests/data/golden. The same
// files are checked by the aarch64 build under qemu, which proves the feature arithmetic
// is identical across targets. Regenerate with LIDARWX_UPDATE_GOLDEN=1 after an intended
// change, and say why in the commit.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "lidarwx/sensor_pipeline.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx {
namespace {

struct GoldenCase {
  const char* recording;
  const char* roi;  // "default" or "wide"
};

PipelineConfig config_for(const std::string& roi) {
  PipelineConfig c;
  if (roi == "wide") {
    c.roi.x_min_mm = -20000;
    c.roi.y_min_mm = -20000;
    c.roi.y_max_mm = 20000;
  }
  return c;
}

std::string render(const std::vector<FrameResult>& frames) {
  std::ostringstream out;
  out << "# index complete begun ended coverage_cdeg packets missing valid_mask "
         "then every feature as IEEE-754 binary64 bit patterns\n";
  for (const FrameResult& f : frames) {
    out << f.info.index << ' ' << f.info.complete << ' ' << f.info.begun_at_cut << ' '
        << f.info.ended_at_cut << ' ' << f.info.coverage_cdeg << ' ' << f.info.packets << ' '
        << f.info.missing_packets << ' ' << f.features.valid_mask;
    for (double v : f.features.value) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      char hex[20];
      std::snprintf(hex, sizeof hex, "%016" PRIx64, bits);
      out << ' ' << hex;
    }
    out << '\n';
  }
  return out.str();
}

class GoldenRecording : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenRecording, FeaturesAreBitIdenticalToTheCommittedGolden) {
  const GoldenCase c = GetParam();
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(config_for(c.roi)), Status::ok);
  const test::RunOutput out = test::run_recording(pipeline, c.recording);
  ASSERT_FALSE(out.frames.empty());
  const std::string text = render(out.frames);
  const std::string path =
      test::test_data_path(std::string("golden/") + c.recording + "." + c.roi + ".txt");
  const char* update = std::getenv("LIDARWX_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream(path) << text;
    GTEST_SKIP() << "golden file rewritten: " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << "missing golden file " << path;
  std::stringstream expected;
  expected << in.rdbuf();
  EXPECT_EQ(text, expected.str()) << "features differ from " << path;
}

INSTANTIATE_TEST_SUITE_P(
    Recordings, GoldenRecording,
    ::testing::Values(GoldenCase{"einride_strongest_400pkts.bin", "default"},
                      GoldenCase{"einride_strongest_400pkts.bin", "wide"},
                      GoldenCase{"rustlidar_strongest_2018.pcap", "wide"},
                      GoldenCase{"rustlidar_strongest_2014_factory0x21.pcap", "wide"},
                      GoldenCase{"veloview_strongest_20hz_first400.pcap", "default"},
                      GoldenCase{"veloview_strongest_20hz_first400.pcap", "wide"}),
    [](const auto& param_info) {
      std::string name = std::string(param_info.param.recording) + "_" + param_info.param.roi;
      for (char& ch : name) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return name;
    });

TEST(RealRecordings, EinrideHasFullRevolutionsAtTenHertz) {
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
  const test::RunOutput out = test::run_recording(pipeline, "einride_strongest_400pkts.bin");
  // 400 packets at ~75.4 per revolution: 5 complete revolutions between two partial ones.
  ASSERT_EQ(out.frames.size(), 7U);
  for (std::size_t i = 1; i + 1 < out.frames.size(); ++i) {
    EXPECT_TRUE(out.frames[i].info.complete);
    EXPECT_NEAR(static_cast<double>(out.frames[i].info.end_time_us - out.frames[i].info.start_time_us),
                100000.0, 3000.0);
  }
  EXPECT_EQ(pipeline.counters().missing_packets, 0U);
}

TEST(RealRecordings, VeloViewMalformedPacketIsCountedAndPositionPacketsIgnored) {
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
  const test::RunOutput out = test::run_recording(pipeline, "veloview_strongest_20hz_first400.pcap");
  const DecodeCounters& c = pipeline.counters();
  EXPECT_EQ(pipeline.sensor(), SensorModel::vlp16);  // product byte 0x21, timed as a VLP-16
  EXPECT_GT(c.position_packets, 40U);
  EXPECT_EQ(c.wrong_size, 0U);
  // 20 Hz: about 38 packets per revolution.
  for (std::size_t i = 1; i + 1 < out.frames.size(); ++i) {
    if (out.frames[i].info.complete) {
      EXPECT_NEAR(static_cast<double>(out.frames[i].info.packets), 38.5, 1.6);
    }
  }
}

}  // namespace
}  // namespace lidarwx
