// Default models: the shipped VLP-16 dual and strongest models, used only when the
// pipeline's settings equal those the model was trained for.
#include "default_models.hpp"

#include "lidarwx/models/vlp16_dual.hpp"
#include "lidarwx/models/vlp16_strongest.hpp"

namespace lidarwx::cli {
namespace {

bool same(const ModelIdentity& a, const ModelIdentity& b) {
  return a.sensor == b.sensor && a.return_mode == b.return_mode &&
         a.dual_counting == b.dual_counting && a.feature_version == b.feature_version &&
         a.roi.x_min_mm == b.roi.x_min_mm && a.roi.x_max_mm == b.roi.x_max_mm &&
         a.roi.y_min_mm == b.roi.y_min_mm && a.roi.y_max_mm == b.roi.y_max_mm &&
         a.roi.z_min_mm == b.roi.z_min_mm && a.roi.z_max_mm == b.roi.z_max_mm &&
         a.roi.min_range_mm == b.roi.min_range_mm;
}

}  // namespace

const LinearWeatherModel* default_model(const ModelIdentity& identity) {
  if (same(identity, models::kVlp16DualIdentity)) {
    return &models::kVlp16Dual;
  }
  if (same(identity, models::kVlp16StrongestIdentity)) {
    return &models::kVlp16Strongest;
  }
  return nullptr;
}

}  // namespace lidarwx::cli
