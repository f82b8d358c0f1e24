#include "lidarwx/sensor_model.hpp"

namespace lidarwx {

const LaserGeometry* laser_geometry(SensorModel model) {
  switch (model) {
    case SensorModel::vlp16: return &kVlp16Geometry;
    case SensorModel::puck_hires: return &kPuckHiResGeometry;
    case SensorModel::unknown:
    case SensorModel::hdl32e:
    case SensorModel::unsupported: return nullptr;
  }
  return nullptr;
}

}  // namespace lidarwx
