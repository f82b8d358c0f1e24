// Reading a weather model file (.lwxm) on a host: one place that turns every way a path can
// be wrong (a directory, missing, unreadable, empty, truncated, corrupted, for another
// identity) into a one-line "PATH: reason", for every tool that takes --model.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lidarwx/weather_model.hpp"

namespace lidarwx::host {

/// Reads the whole file (at most one byte more than a model). False with *error =
/// "PATH: reason" for a directory, a file that cannot be opened or read, an empty file.
bool read_model_bytes(const std::string& path, std::vector<std::uint8_t>* bytes,
                      std::string* error);

/// "PATH: reason" for a failed parse_model / read_model_identity of `size` bytes; a wrong
/// size also says how many bytes a model file has.
std::string model_check_error(const std::string& path, ModelCheck check, std::size_t size);

/// read_model_bytes + parse_model against `expected`.
bool load_model_file(const std::string& path, const ModelIdentity& expected,
                     LinearWeatherModel* model, std::string* error);

}  // namespace lidarwx::host
