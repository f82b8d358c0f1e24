// The simulator end to end: recordings in, pcaps and labels out, decoded by the library.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/sim/dataset.hpp"
#include "lidarwx/sim/packet_writer.hpp"
#include "lidarwx/sim/pcap_writer.hpp"
#include "lidarwx/sim/simulation.hpp"
#include "support/pipeline_runner.hpp"
#include "toml_guard.hpp"

namespace lidarwx::sim {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("lidarwx_sim_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

SimulationSpec recording_spec(const std::string& out, WeatherCondition c,
                              vlp16::ReturnMode mode = vlp16::ReturnMode::dual) {
  SimulationSpec s;
  s.input_path = test::test_data_path("rustlidar_strongest_2018.pcap");
  s.condition = c;
  s.output_mode = mode;
  s.seed = 7;
  s.output_path = out;
  return s;
}

test::RunOutput decode(const std::string& path, bool points = true) {
  static SensorPipeline pipeline;
  EXPECT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
  std::vector<host::RecordedDatagram> datagrams;
  std::string error;
  EXPECT_TRUE(host::read_recording(path, host::CaptureOptions{}, &datagrams, &error)) << error;
  test::RunOutput out;
  static PointBuffer<vlp16::kMaxReturnsPerPacket> buffer;
  for (const auto& d : datagrams) {
    buffer.clear();
    const DatagramOutcome o = pipeline.process_datagram(d.bytes.data(), d.bytes.size(),
                                                        d.host_time_us, points ? &buffer : nullptr);
    if (points) {
      out.frame_points.resize(1);
      for (const Point& p : buffer) out.frame_points[0].push_back(p);
    }
    for (std::uint8_t i = 0; i < o.frames_completed; ++i) out.frames.push_back(pipeline.completed_frame(i));
  }
  EXPECT_EQ(pipeline.counters().wrong_size + pipeline.counters().bad_block_flag +
                pipeline.counters().non_monotonic_azimuth + pipeline.counters().dual_pair_mismatch,
            0U);
  return out;
}

TEST(Simulation, ClearWeatherKeepsEveryReturnOfARecording) {
  TempDir dir;
  for (const auto mode : {vlp16::ReturnMode::dual, vlp16::ReturnMode::strongest}) {
    const std::string out = dir.file("clear.pcap");
    SimulationResult r;
    std::string error;
    ASSERT_TRUE(simulate(recording_spec(out, WeatherCondition::clear(), mode), &r, &error)) << error;
    const auto in = decode(test::test_data_path("rustlidar_strongest_2018.pcap"));
    const auto sim = decode(out);
    ASSERT_FALSE(sim.frame_points.empty());
    // Single-return input: every point comes back, once (dual: as an identical pair).
    EXPECT_EQ(sim.frame_points[0].size(), in.frame_points[0].size());
    std::size_t both = 0;
    for (const Point& p : sim.frame_points[0]) both += p.echo == kEchoBoth ? 1U : 0U;
    EXPECT_EQ(both, mode == vlp16::ReturnMode::dual ? sim.frame_points[0].size() : 0U);
  }
}

TEST(Simulation, SameSeedSameBytesOtherSeedOtherBytes) {
  TempDir dir;
  SimulationResult r;
  std::string error;
  auto spec = recording_spec(dir.file("a.pcap"), WeatherCondition::fog(30.0));
  ASSERT_TRUE(simulate(spec, &r, &error)) << error;
  spec.output_path = dir.file("b.pcap");
  ASSERT_TRUE(simulate(spec, &r, &error)) << error;
  EXPECT_EQ(slurp(dir.file("a.pcap")), slurp(dir.file("b.pcap")));
  EXPECT_EQ(slurp(labels_path(dir.file("a.pcap"))).substr(0, 50),
            slurp(labels_path(dir.file("b.pcap"))).substr(0, 50));
  spec.seed = 8;
  spec.output_path = dir.file("c.pcap");
  ASSERT_TRUE(simulate(spec, &r, &error)) << error;
  EXPECT_NE(slurp(dir.file("a.pcap")), slurp(dir.file("c.pcap")));
}

TEST(Simulation, LabelsNameEveryFrameTheLibraryCuts) {
  TempDir dir;
  const std::string out = dir.file("fog.pcap");
  SimulationResult r;
  std::string error;
  ASSERT_TRUE(simulate(recording_spec(out, WeatherCondition::fog(40.0)), &r, &error)) << error;
  std::istringstream labels(slurp(labels_path(out)));
  std::string line;
  std::getline(labels, line);
  EXPECT_EQ(line, "frame,start_time,complete,condition,mor_m,rain_mm_h,seed,source,scene,return_mode");
  std::size_t rows = 0;
  while (std::getline(labels, line)) {
    ++rows;
    EXPECT_NE(line.find(",fog,40,0,7,"), std::string::npos) << line;
    EXPECT_NE(line.find(",recording,dual"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, decode(out, false).frames.size() + 1U);  // + the flushed last frame
  EXPECT_EQ(rows, r.frames);
}

TEST(Simulation, FogAddsNearRangeReturnsThatGrowAsMorFalls) {
  TempDir dir;
  std::size_t previous_near = 0;
  for (const double mor : {200.0, 60.0, 20.0}) {
    const std::string out = dir.file("fog.pcap");
    SimulationResult r;
    std::string error;
    ASSERT_TRUE(simulate(recording_spec(out, WeatherCondition::fog(mor)), &r, &error)) << error;
    std::size_t near = 0;
    const test::RunOutput decoded = decode(out);
    for (const Point& p : decoded.frame_points[0]) {
      near += (p.echo & kEcho1) != 0U && p.distance_mm < 5000U ? 1U : 0U;
    }
    EXPECT_GT(near, previous_near) << "MOR " << mor;
    previous_near = near;
  }
}

TEST(Simulation, BadInputsGiveAnErrorAndLeaveNoFile) {
  TempDir dir;
  const std::string out = dir.file("out.pcap");
  SimulationResult r;
  std::string error;
  SimulationSpec s = recording_spec(out, WeatherCondition::fog(0.0));
  EXPECT_FALSE(simulate(s, &r, &error));
  EXPECT_NE(error.find("MOR"), std::string::npos) << error;
  s.condition = WeatherCondition::rain(-1.0);
  EXPECT_FALSE(simulate(s, &r, &error));
  EXPECT_NE(error.find("rate"), std::string::npos) << error;
  s.condition = WeatherCondition::clear();
  s.input_path = dir.file("missing.pcap");
  EXPECT_FALSE(simulate(s, &r, &error));
  EXPECT_NE(error.find("missing.pcap"), std::string::npos) << error;
  SimulationSpec scene;
  scene.scene = "moon_base";
  scene.frames = 2;
  scene.output_path = out;
  EXPECT_FALSE(simulate(scene, &r, &error));
  EXPECT_NE(error.find("moon_base"), std::string::npos) << error;
  s = recording_spec(dir.file("no_such_dir/out.pcap"), WeatherCondition::clear());
  EXPECT_FALSE(simulate(s, &r, &error));
  EXPECT_NE(error.find("no_such_dir"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
  EXPECT_FALSE(fs::exists(labels_path(out)));
}

TEST(PacketWriter, SingleModesPickTheStrongestByPowerOrTheFarthest) {
  for (const auto mode : {vlp16::ReturnMode::strongest, vlp16::ReturnMode::last}) {
    std::vector<std::array<std::uint8_t, vlp16::kDataPacketSize>> packets;
    PacketWriter w(mode, 0x22, [&packets](const std::uint8_t* p, std::size_t n, double) {
      std::array<std::uint8_t, vlp16::kDataPacketSize> a{};
      std::copy(p, p + n, a.begin());
      packets.push_back(a);
      return true;
    });
    FiringGroup g;
    // A dim echo at 2 m has more power than a bright one at 20 m: 5/4 > 100/400.
    g.firings[0].add({2.0, 5.0, EchoSource::fog, false});
    g.firings[0].add({20.0, 100.0, EchoSource::target, false});
    for (std::uint16_t i = 0; i < 12; ++i) {
      g.azimuth_cdeg = static_cast<std::uint16_t>(100 + 40 * i);
      ASSERT_TRUE(w.add(g));
    }
    ASSERT_EQ(packets.size(), 1U);
    const std::uint16_t d = vlp16::read_u16(vlp16::record_at(packets[0].data(), 0, 0));
    EXPECT_EQ(d, mode == vlp16::ReturnMode::strongest ? 1000 : 10000);
    EXPECT_EQ(packets[0][vlp16::kReturnModeOffset], static_cast<std::uint8_t>(mode));
  }
}

TEST(PacketWriter, DualPacketsHoldSixGroupsAndAPartialTailIsDropped) {
  std::size_t emitted = 0;
  PacketWriter w(vlp16::ReturnMode::dual, 0x22, [&emitted](const std::uint8_t*, std::size_t, double) {
    ++emitted;
    return true;
  });
  FiringGroup g;
  for (int i = 0; i < 14; ++i) ASSERT_TRUE(w.add(g));
  EXPECT_EQ(emitted, 2U);
  EXPECT_EQ(w.finish(), 2U);
}

TEST(PcapWriter, WritesAFileLibpcapReadsBack) {
  TempDir dir;
  PcapWriter pcap;
  std::string error;
  ASSERT_TRUE(pcap.open(dir.file("x.pcap"), &error)) << error;
  std::array<std::uint8_t, vlp16::kDataPacketSize> payload{};
  payload[0] = 0xAB;
  ASSERT_TRUE(pcap.write(payload.data(), payload.size(), 1700000000.25));
  ASSERT_TRUE(pcap.commit(&error)) << error;
  std::vector<host::RecordedDatagram> got;
  ASSERT_TRUE(host::read_recording(dir.file("x.pcap"), host::CaptureOptions{}, &got, &error)) << error;
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].bytes.size(), payload.size());
  EXPECT_EQ(got[0].bytes[0], 0xAB);
  EXPECT_EQ(got[0].host_time_us, 1700000000250000LL);
  EXPECT_EQ(got[0].dst_port, 2368);
}

TEST(PcapWriter, AnAbandonedWriterLeavesNoFile) {
  TempDir dir;
  {
    PcapWriter pcap;
    std::string error;
    ASSERT_TRUE(pcap.open(dir.file("y.pcap"), &error));
  }
  EXPECT_FALSE(fs::exists(dir.file("y.pcap")));
  EXPECT_FALSE(fs::exists(dir.file("y.pcap.partial")));
}

}  // namespace
}  // namespace lidarwx::sim

namespace lidarwx::sim {
namespace {

TEST(Dataset, TheSpecRebuildsTheSameBytesAndSplitsBySource) {
  TempDir dir;
  DatasetSpec spec;
  std::string error;
  ASSERT_TRUE(load_dataset_spec(test::test_data_path("dataset_small.toml"), &spec, &error)) << error;
  EXPECT_EQ(spec.conditions.size(), 3U);
  EXPECT_EQ(spec.modes.size(), 2U);
  ASSERT_TRUE(build_dataset(spec, dir.file("a"), &error)) << error;
  ASSERT_TRUE(build_dataset(spec, dir.file("b"), &error)) << error;
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir.file("a"))) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), dir.file("a"));
    EXPECT_EQ(slurp(entry.path().string()), slurp((fs::path(dir.file("b")) / rel).string()))
        << rel;
    ++files;
  }
  // sources.csv, and per mode frames.csv + (pcap + labels) per run
  EXPECT_EQ(files, 1U + 2U * (1U + 2U * 3U * 2U));
  // Every frame row names its source's split: a source is never in both.
  std::istringstream table(slurp(dir.file("a") + "/dual/frames.csv"));
  std::string line;
  std::getline(table, line);
  std::size_t rows = 0;
  while (std::getline(table, line)) {
    ++rows;
    const bool train = line.rfind("rustlidar,train,", 0) == 0;
    const bool test = line.rfind("road,test,", 0) == 0;
    EXPECT_TRUE(train || test) << line;
  }
  EXPECT_GT(rows, 6U);
}

// The spin rate sets the revolution period: 5, 10 and 20 Hz frames, each a full turn.
TEST(Simulation, TheSceneRpmSetsTheFramePeriod) {
  TempDir dir;
  for (const double rpm : {300.0, 600.0, 1200.0}) {
    SimulationSpec spec;
    spec.scene = "empty_road";
    spec.frames = 3;
    spec.rpm = rpm;
    spec.condition = WeatherCondition::clear();
    spec.output_path = dir.file("rpm.pcap");
    SimulationResult result;
    std::string error;
    ASSERT_TRUE(simulate(spec, &result, &error)) << error;
    std::vector<std::int64_t> starts;
    for (const FrameResult& fr : result.frame_results) {
      if (fr.info.complete) starts.push_back(fr.info.start_time_us);
    }
    ASSERT_GE(starts.size(), 2U) << rpm;
    const double period_us = 60e6 / rpm;
    for (std::size_t i = 1; i < starts.size(); ++i) {
      EXPECT_NEAR(static_cast<double>(starts[i] - starts[i - 1]), period_us, 0.01 * period_us)
          << rpm;
    }
  }
  SimulationSpec bad;
  bad.scene = "empty_road";
  bad.frames = 1;
  bad.rpm = 1500.0;
  bad.output_path = dir.file("bad.pcap");
  SimulationResult result;
  std::string error;
  EXPECT_FALSE(simulate(bad, &result, &error));
  EXPECT_NE(error.find("rpm"), std::string::npos) << error;
}

TEST(Dataset, BadSpecsNameTheKey) {
  TempDir dir;
  const std::string path = dir.file("bad.toml");
  std::ofstream(path) << "name = \"x\"\nseed = 1\nreturn_modes = [\"dual\"]\n[conditions]\n"
                         "fog_mor_m = [0]\n";
  DatasetSpec spec;
  std::string error;
  EXPECT_FALSE(load_dataset_spec(path, &spec, &error));
  EXPECT_NE(error.find("fog_mor_m"), std::string::npos) << error;
  std::ofstream(path) << "name = \"x\"\nseed = 1\nreturn_modes = [\"dual\"]\n[conditions]\n"
                         "clear = true\n[[sources]]\nname = \"a\"\nsplit = \"both\"\nscene = \"empty_road\"\nframes = 1\n";
  EXPECT_FALSE(load_dataset_spec(path, &spec, &error));
  EXPECT_NE(error.find("split"), std::string::npos) << error;
  for (const char* rpm : {"rpm = 2000\nscene = \"empty_road\"\nframes = 1\n",
                          "rpm = 1200\nrecording = \"x.pcap\"\n"}) {
    std::ofstream(path) << "name = \"x\"\nseed = 1\nreturn_modes = [\"dual\"]\n[conditions]\n"
                           "clear = true\n[[sources]]\nname = \"a\"\nsplit = \"train\"\n" << rpm;
    EXPECT_FALSE(load_dataset_spec(path, &spec, &error)) << rpm;
    EXPECT_NE(error.find("rpm"), std::string::npos) << error;
  }
}

// Characters Debian's toml++ 3.3.0 reaches undefined behaviour on are refused before it
// sees them, anywhere in the text (toml_guard.hpp); other non-ASCII text passes.
TEST(Dataset, CharactersTomlCannotReadSafelyAreRefused) {
  const std::string tail =
      "seed = 1\nreturn_modes = [\"dual\"]\n[conditions]\nclear = true\n"
      "[[sources]]\nname = \"a\"\nsplit = \"train\"\nscene = \"empty_road\"\nframes = 1\n";
  DatasetSpec spec;
  std::string error;
  EXPECT_TRUE(parse_dataset_spec("name = \"\u5317\" # \u2014 \u3000\n" + tail, "/d/s.toml",
                                 &spec, &error))
      << error;
  EXPECT_EQ(spec.name, "\u5317");
  const std::initializer_list<std::string> refused = {
      "name = \"caf\u00e9\"\n", "[\u01fb]\nname = \"x\"\n",
      "name = \"\"\"a\\\n\u00a7\"\"\"\n",  // upstream issue 190
      "name = \"x\"\n# \u30ff\n", "name = \"\ufb00\"\n", std::string("name = \"x\0\"\n", 12),
      "name = \"\xcc\"\n", "\u2cbb\n"};  // the last: found by fuzz_daemon_config
  for (const std::string& bad : refused) {
    EXPECT_FALSE(parse_dataset_spec(bad + tail, "/d/s.toml", &spec, &error)) << bad;
    EXPECT_NE(error.find("/d/s.toml: character toml++ 3.3.0 cannot read safely (line "),
              std::string::npos)
        << error;
  }
}

// Every code point toml++ 3.3.0's whitespace test ends in __builtin_unreachable() for is
// refused. The test below mirrors that function (toml++/impl/unicode_autogenerated.h:
// 1018-wide blocks from U+00A0, a mask of the blocks it answers at once, two blocks it
// decides case by case, and three code points that are whitespace).
TEST(TomlGuard, RefusesEveryCodePointTomlPlusPlusCannotTest) {
  const auto unreachable_in_toml = [](char32_t c) {
    if (c < 0xA0 || c > 0xFEFF || c == 0xA0 || c == 0x3000 || c == 0xFEFF) {
      return false;
    }
    const auto block = (static_cast<std::uint64_t>(c) - 0xA0U) / 0x3FAU;
    if (((std::uint64_t{1} << block) & 0x7FFFFFFFFFFFF75EULL) != 0U) {
      return false;
    }
    return block != 5U && block != 7U;
  };
  std::size_t flagged = 0;
  for (char32_t c = 0x80; c <= 0xFFFF; ++c) {
    if ((c >= 0xD800 && c <= 0xDFFF) || !unreachable_in_toml(c)) {
      continue;
    }
    ++flagged;
    std::string utf8;
    if (c < 0x800) {
      utf8 = {static_cast<char>(0xC0 | (c >> 6)), static_cast<char>(0x80 | (c & 0x3F))};
    } else {
      utf8 = {static_cast<char>(0xE0 | (c >> 12)), static_cast<char>(0x80 | ((c >> 6) & 0x3F)),
              static_cast<char>(0x80 | (c & 0x3F))};
    }
    ASSERT_EQ(lidarwx::toml_guard::unsafe_character_line("a = 1\n# " + utf8 + "\n"), 2U)
        << std::hex << static_cast<std::uint32_t>(c);
  }
  EXPECT_EQ(flagged,
            (0x499U - 0xA1U + 1U) + (0x3057U - 0x2C5EU + 1U - 1U) + (0xFEFEU - 0xFB26U + 1U));
}

// A frame count outside uint32 must be refused, not wrapped: -1 would ask for 4294967295
// revolutions and 4294967297 for one.
TEST(Dataset, FrameCountOutOfRangeIsRefused) {
  TempDir dir;
  const std::string path = dir.file("frames.toml");
  for (const char* frames : {"-1", "4294967297"}) {
    std::ofstream(path) << "name = \"x\"\nseed = 1\nreturn_modes = [\"dual\"]\n[conditions]\n"
                           "clear = true\n[[sources]]\nname = \"a\"\nsplit = \"train\"\n"
                           "scene = \"empty_road\"\nframes = " << frames << "\n";
    DatasetSpec spec;
    std::string error;
    EXPECT_FALSE(load_dataset_spec(path, &spec, &error)) << frames;
    EXPECT_NE(error.find("frames"), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace lidarwx::sim
