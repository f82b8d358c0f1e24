#include "lidarwx/linux/model_file.hpp"

#include "lidarwx/linux/read_file.hpp"

namespace lidarwx::host {

bool read_model_bytes(const std::string& path, std::vector<std::uint8_t>* bytes,
                      std::string* error) {
  // A model has kModelFileSize bytes: read one more so a longer file is "too long", never
  // the whole of a mistaken multi-gigabyte path.
  std::string text;
  if (!read_small_file(path, kModelFileSize + 1, "model file", &text, error)) {
    return false;
  }
  if (text.empty()) {
    *error = path + ": empty file, not a model";
    return false;
  }
  bytes->assign(text.begin(), text.end());
  return true;
}

std::string model_check_error(const std::string& path, ModelCheck check, std::size_t size) {
  std::string text = path + ": " + to_string(check);
  if (check == ModelCheck::too_short || check == ModelCheck::too_long) {
    text += ": " + std::to_string(size) + (check == ModelCheck::too_long ? "+" : "") +
            " bytes, a model file has " + std::to_string(kModelFileSize);
  }
  return text;
}

bool load_model_file(const std::string& path, const ModelIdentity& expected,
                     LinearWeatherModel* model, std::string* error) {
  std::vector<std::uint8_t> bytes;
  if (!read_model_bytes(path, &bytes, error)) {
    return false;
  }
  const ModelCheck check = parse_model(bytes.data(), bytes.size(), expected, model);
  if (check != ModelCheck::ok) {
    *error = model_check_error(path, check, bytes.size());
    return false;
  }
  return true;
}

}  // namespace lidarwx::host
