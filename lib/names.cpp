// Printable names of the library's enums, kept in one place.
#include "lidarwx/features.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/status.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx {

const char* to_string(Status status) {
  switch (status) {
    case Status::ok: return "ok";
    case Status::invalid_argument: return "invalid argument";
    case Status::buffer_full: return "buffer full";
    case Status::unsupported: return "unsupported";
  }
  return "unknown status";
}

const char* to_string(SensorModel model) {
  switch (model) {
    case SensorModel::unknown: return "unknown";
    case SensorModel::vlp16: return "vlp16";
    case SensorModel::puck_hires: return "puck_hires";
    case SensorModel::hdl32e: return "hdl32e";
    case SensorModel::unsupported: return "unsupported";
  }
  return "unknown";
}

const char* feature_name(Feature feature) {
  switch (feature) {
    case Feature::n_echo1: return "n_echo1";
    case Feature::n_echo2: return "n_echo2";
    case Feature::n_echo3: return "n_echo3";
    case Feature::mean_r_echo1: return "mean_r_echo1";
    case Feature::mean_r_echo2: return "mean_r_echo2";
    case Feature::mean_r_echo3: return "mean_r_echo3";
    case Feature::mean_echo: return "mean_echo";
    case Feature::var_echo: return "var_echo";
    case Feature::mean_r: return "mean_r";
    case Feature::mean_phi: return "mean_phi";
    case Feature::mean_theta: return "mean_theta";
    case Feature::var_intensity: return "var_intensity";
    case Feature::mean_intensity: return "mean_intensity";
    case Feature::eig_x: return "eig_x";
    case Feature::eig_y: return "eig_y";
    case Feature::eig_z: return "eig_z";
    case Feature::iso1_r0_i0: return "iso1_r0_i0";
    case Feature::iso1_r0_i1: return "iso1_r0_i1";
    case Feature::iso1_r0_i2: return "iso1_r0_i2";
    case Feature::iso1_r1_i0: return "iso1_r1_i0";
    case Feature::iso1_r1_i1: return "iso1_r1_i1";
    case Feature::iso1_r1_i2: return "iso1_r1_i2";
    case Feature::iso1_r2_i0: return "iso1_r2_i0";
    case Feature::iso1_r2_i1: return "iso1_r2_i1";
    case Feature::iso1_r2_i2: return "iso1_r2_i2";
    case Feature::iso2_r0_i0: return "iso2_r0_i0";
    case Feature::iso2_r0_i1: return "iso2_r0_i1";
    case Feature::iso2_r0_i2: return "iso2_r0_i2";
    case Feature::iso2_r1_i0: return "iso2_r1_i0";
    case Feature::iso2_r1_i1: return "iso2_r1_i1";
    case Feature::iso2_r1_i2: return "iso2_r1_i2";
    case Feature::iso2_r2_i0: return "iso2_r2_i0";
    case Feature::iso2_r2_i1: return "iso2_r2_i1";
    case Feature::iso2_r2_i2: return "iso2_r2_i2";
    case Feature::iso1_r0: return "iso1_r0";
    case Feature::iso1_r1: return "iso1_r1";
    case Feature::iso1_r2: return "iso1_r2";
    case Feature::iso2_r0: return "iso2_r0";
    case Feature::iso2_r1: return "iso2_r1";
    case Feature::iso2_r2: return "iso2_r2";
    case Feature::empty_band0: return "empty_band0";
    case Feature::empty_band1: return "empty_band1";
    case Feature::empty_band2: return "empty_band2";
    case Feature::empty_band3: return "empty_band3";
    case Feature::range_p50: return "range_p50";
    case Feature::range_p90: return "range_p90";
    case Feature::far_share_20m: return "far_share_20m";
    case Feature::far_share_40m: return "far_share_40m";
    case Feature::rel_intensity: return "rel_intensity";
  }
  return "unknown_feature";
}

namespace vlp16 {

const char* to_string(ReturnMode mode) {
  switch (mode) {
    case ReturnMode::strongest: return "strongest";
    case ReturnMode::last: return "last";
    case ReturnMode::dual: return "dual";
  }
  return "unknown";
}

const char* to_string(PacketCheck check) {
  switch (check) {
    case PacketCheck::ok: return "ok";
#define LIDARWX_IGNORE(name)
#define LIDARWX_CHECK_NAME(name, text) \
  case PacketCheck::name: return text;
      LIDARWX_DECODE_COUNTERS(LIDARWX_IGNORE, LIDARWX_CHECK_NAME)
#undef LIDARWX_CHECK_NAME
#undef LIDARWX_IGNORE
  }
  return "unknown check";
}

}  // namespace vlp16
}  // namespace lidarwx
