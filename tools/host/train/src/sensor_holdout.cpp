// Leave-one-sensor-out scores: how a model does on a sensor (or resampled geometry) it has
// never seen, the question real recordings of other sensors ask.
#include <algorithm>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {

std::vector<GroupHoldout> leave_one_sensor_out(const std::vector<Frame>& frames,
                                               Classifier family, double cost, FeatureSet set) {
  std::vector<std::string> groups;
  for (const Frame& f : frames) {
    if (std::find(groups.begin(), groups.end(), f.sensor) == groups.end()) {
      groups.push_back(f.sensor);
    }
  }
  std::vector<GroupHoldout> out;
  for (const std::string& group : groups) {
    std::vector<Frame> train;
    std::vector<const Frame*> held_out;
    for (const Frame& f : frames) {
      if (f.sensor == group) {
        held_out.push_back(&f);
      } else {
        train.push_back(f);
      }
    }
    if (train.empty()) {
      continue;
    }
    const FloatModel model =
        family == Classifier::softmax ? fit_softmax(train, cost, set) : fit(train, cost, set);
    GroupHoldout result;
    result.group = group;
    result.train_frames = train.size();
    for (const Frame* f : held_out) {
      result.confusion.add(f->cls, predict(model, f->features));
    }
    out.push_back(result);
  }
  return out;
}

}  // namespace lidarwx::train
