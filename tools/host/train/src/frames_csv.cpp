// Reading the frames.csv of `lidarwx dataset build`.
#include <cstdlib>
#include <fstream>
#include <istream>
#include <sstream>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) {
    cells.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') {
    cells.emplace_back();
  }
  return cells;
}

bool parse_class(const std::string& text, WeatherClass* cls) {
  for (std::size_t c = 0; c < kClassCount; ++c) {
    if (text == to_string(static_cast<WeatherClass>(c))) {
      *cls = static_cast<WeatherClass>(c);
      return true;
    }
  }
  return false;
}

}  // namespace

bool read_frames(const std::string& path, std::vector<Frame>* frames, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  return read_frames(in, path, frames, error);
}

bool read_frames(std::istream& in, const std::string& path, std::vector<Frame>* frames,
                 std::string* error) {
  std::string line;
  if (!std::getline(in, line)) {
    *error = path + ": empty file";
    return false;
  }
  const std::vector<std::string> header = split_csv(line);
  auto column = [&header](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) {
        return static_cast<long>(i);
      }
    }
    return -1L;
  };
  const long source = column("source"), split = column("split"), condition = column("condition"),
             complete = column("complete"), mask = column("valid_mask"),
             mor = column("mor_m"), rain = column("rain_mm_h"),
             sensor = column("sensor");  // optional: datasets before sensor randomisation
  std::array<long, kFeatureCount> feature{};
  bool ok = source >= 0 && split >= 0 && condition >= 0 && complete >= 0 && mask >= 0;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    feature[f] = column(feature_name(static_cast<Feature>(f)));
    ok = ok && feature[f] >= 0;
  }
  if (!ok) {
    *error = path + ": missing columns (not a lidarwx frames.csv)";
    return false;
  }
  frames->clear();
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    const std::vector<std::string> cells = split_csv(line);
    auto cell = [&cells](long i) { return cells[static_cast<std::size_t>(i)]; };
    if (cells.size() != header.size()) {
      *error = path + ": line " + std::to_string(row) + ": wrong number of columns";
      return false;
    }
    if (cell(complete) != "1") {
      continue;
    }
    Frame frame;
    frame.source = cell(source);
    frame.split = cell(split);
    if (sensor >= 0) {
      frame.sensor = cell(sensor);
    }
    if (!parse_class(cell(condition), &frame.cls)) {
      *error = path + ": line " + std::to_string(row) + ": unknown condition " + cell(condition);
      return false;
    }
    frame.mor_m = mor >= 0 ? std::strtod(cell(mor).c_str(), nullptr) : 0.0;
    frame.rain_mm_h = rain >= 0 ? std::strtod(cell(rain).c_str(), nullptr) : 0.0;
    frame.features.valid_mask = std::strtoull(cell(mask).c_str(), nullptr, 10);
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      frame.features.value[f] = std::strtod(cell(feature[f]).c_str(), nullptr);
    }
    frames->push_back(std::move(frame));
  }
  return true;
}

std::vector<Frame> select_split(const std::vector<Frame>& frames, const std::string& split) {
  std::vector<Frame> out;
  for (const Frame& frame : frames) {
    if (frame.split == split) {
      out.push_back(frame);
    }
  }
  return out;
}

}  // namespace lidarwx::train
