// Default models: the shipped VLP-16 dual and strongest models, used only when the
// pipeline's settings equal those the model was trained for.
#include "default_models.hpp"

#include "lidarwx/models/vlp16_dual.hpp"
#include "lidarwx/models/vlp16_strongest.hpp"

namespace lidarwx::cli {

const LinearWeatherModel* default_model(const ModelIdentity& identity) {
  if (same_identity(identity, models::kVlp16DualIdentity)) {
    return &models::kVlp16Dual;
  }
  if (same_identity(identity, models::kVlp16StrongestIdentity)) {
    return &models::kVlp16Strongest;
  }
  return nullptr;
}

}  // namespace lidarwx::cli
