// Default models: the shipped VLP-16 dual and strongest models, used only when the
// pipeline's settings equal those the model was trained for.
#include "default_models.hpp"

#include <array>

#include "lidarwx/models/vlp16_dual.hpp"
#include "lidarwx/models/vlp16_strongest.hpp"

namespace lidarwx::cli {

const LinearWeatherModel* default_model(const ModelIdentity& identity) {
  // The compiled images carry packed novelty tables; the tools use the full tables, as
  // the model files hold them (expand_model gives exactly those).
  static const std::array<ModelImage, 2> images = [] {
    std::array<ModelImage, 2> out{};
    expand_model(models::kVlp16Dual, &out[0]);
    expand_model(models::kVlp16Strongest, &out[1]);
    return out;
  }();
  for (const ModelImage& image : images) {
    if (same_identity(identity, image.identity)) {
      return &image.tables;
    }
  }
  return nullptr;
}

}  // namespace lidarwx::cli
