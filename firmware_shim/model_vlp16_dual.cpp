// The shipped VLP-16 dual-return model for the C API, in a unit of its own so that
// --gc-sections keeps it only in images that name it.
#include "c_shim_internal.hpp"
#include "lidarwx/models/vlp16_dual.hpp"

namespace {
constexpr lidarwx_model kModel{&lidarwx::models::kVlp16Dual};
}  // namespace

extern "C" const lidarwx_model_t* lidarwx_model_vlp16_dual(void) { return &kModel; }
