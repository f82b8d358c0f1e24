// The default weather models compiled into the host tools (models/*.lwxm, as constexpr
// tables in include/lidarwx/models/). nullptr when there is none for the identity.
#pragma once

#include "lidarwx/weather_model.hpp"

namespace lidarwx::cli {

const LinearWeatherModel* default_model(const ModelIdentity& identity);

}  // namespace lidarwx::cli
