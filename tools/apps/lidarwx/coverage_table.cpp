#include "coverage_table.hpp"

#include <cstdio>

namespace lidarwx {

void print_coverage_table(const char* what, const char* unit,
                          const train::CoverageReport& report) {
  std::printf("%s: 10th..90th percentile interval coverage (nominal 0.80) and median factor "
              "error of the point value\n", what);
  for (const train::CoverageRow& row : report.levels) {
    std::printf("  %6g %-5s frames %5zu  coverage %.3f  median factor %.3f\n", row.level, unit,
                row.frames, row.coverage(), row.median_factor_error);
  }
  std::printf("  %-12s frames %5zu  coverage %.3f  median factor %.3f\n", "all",
              report.total.frames, report.total.coverage(), report.total.median_factor_error);
}

}  // namespace lidarwx
