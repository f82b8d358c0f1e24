// Leave-one-sensor-out: the sensor column of frames.csv and the per-group held-out scores.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

std::string header(bool with_sensor) {
  std::string h = with_sensor ? "source,split,sensor,condition,mor_m,rain_mm_h,frame,complete,start_time"
                              : "source,split,condition,mor_m,rain_mm_h,frame,complete,start_time";
  for (std::size_t f = 0; f < kFeatureCount; ++f) h += "," + std::string(feature_name(static_cast<Feature>(f)));
  return h + ",valid_mask\n";
}

std::string row(const std::string& lead, double value) {
  std::string r = lead + ",0,0,0,1,0";
  for (std::size_t f = 0; f < kFeatureCount; ++f) r += "," + std::to_string(value);
  return r + ",1\n";
}

TEST(SensorColumn, ReadWhenPresentVlp16WhenAbsent) {
  std::vector<Frame> frames;
  std::string error;
  std::istringstream with(header(true) + row("a,train,hdl64e_resampled,fog", 1.0));
  ASSERT_TRUE(read_frames(with, "x.csv", &frames, &error)) << error;
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].sensor, "hdl64e_resampled");
  EXPECT_EQ(frames[0].cls, WeatherClass::fog);
  std::istringstream without(header(false) + row("a,train,rain", 1.0));
  ASSERT_TRUE(read_frames(without, "x.csv", &frames, &error)) << error;
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].sensor, "vlp16");
}

// Three groups show class c in feature c; "alien" shows it in feature 3 + c, where the
// others show nothing. Held out, the alien group is guessed; the others, held out, are
// still recognised by the two groups like them.
TEST(SensorHoldout, AGroupUnlikeTheOthersScoresLowWhenHeldOut) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Frame> frames;
  for (const char* group : {"vlp16", "hdl32e_resampled", "hdl64e_resampled", "alien"}) {
    for (std::size_t c = 0; c < kClassCount; ++c) {
      for (int i = 0; i < 30; ++i) {
        Frame f;
        f.source = std::string(group) + "_src";
        f.split = "train";
        f.sensor = group;
        f.cls = static_cast<WeatherClass>(c);
        const std::size_t shown = std::string(group) == "alien" ? kClassCount + c : c;
        for (std::size_t k = 0; k < kFeatureCount; ++k) {
          f.features.value[k] = (k == shown ? 40.0 : 10.0) + noise(rng);
        }
        f.features.valid_mask = ~std::uint64_t{0} >> (64U - kFeatureCount);
        frames.push_back(f);
      }
    }
  }
  const std::vector<GroupHoldout> scores =
      leave_one_sensor_out(frames, Classifier::softmax, 1.0, FeatureSet::all);
  ASSERT_EQ(scores.size(), 4U);
  for (const GroupHoldout& g : scores) {
    EXPECT_EQ(g.train_frames, 3U * 3U * 30U) << g.group;
    std::size_t n = 0;
    for (std::size_t c = 0; c < kClassCount; ++c) n += g.confusion.samples(c);
    EXPECT_EQ(n, 3U * 30U) << g.group;
    if (g.group == "alien") {
      EXPECT_LT(g.confusion.mean_iou(), 0.5) << g.group;
    } else {
      EXPECT_GT(g.confusion.mean_iou(), 0.95) << g.group;
    }
  }
}

}  // namespace
}  // namespace lidarwx::train
