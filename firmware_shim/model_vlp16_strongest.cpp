// The shipped VLP-16 strongest-return model for the C API, in a unit of its own so that
// --gc-sections keeps it only in images that name it.
#include "c_shim_internal.hpp"
#include "lidarwx/models/vlp16_strongest.hpp"

namespace {
constexpr lidarwx_model kModel{&lidarwx::models::kVlp16Strongest};
}  // namespace

extern "C" const lidarwx_model_t* lidarwx_model_vlp16_strongest(void) { return &kModel; }
