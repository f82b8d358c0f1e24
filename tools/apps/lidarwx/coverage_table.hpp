// The interval-coverage table printed by `lidarwx train` (leave-one-source-out) and
// `lidarwx eval` (test split).
#pragma once

#include "lidarwx/train/training.hpp"

namespace lidarwx {

/// One line per condition level and a total: frames, coverage of [low, high], median
/// factor error of the point value. `what` names the head, `unit` the level's unit.
void print_coverage_table(const char* what, const char* unit,
                          const train::CoverageReport& report);

}  // namespace lidarwx
