// Default models: the shipped VLP-16 dual and strongest models, used only when the
// pipeline's settings equal those the model was trained for.
#include "default_models.hpp"

#include "lidarwx/models/vlp16_dual.hpp"
#include "lidarwx/models/vlp16_strongest.hpp"

namespace lidarwx::cli {

const LinearWeatherModel* default_model(const ModelIdentity& identity) {
  for (const ModelImage* image : {&models::kVlp16Dual, &models::kVlp16Strongest}) {
    if (same_identity(identity, image->identity)) {
      return &image->tables;
    }
  }
  return nullptr;
}

}  // namespace lidarwx::cli
