// Fixture for the static_analysis_*_reports_findings tests: each function is a finding on
// purpose, so the runner must fail on this file (cmake/run_static_analysis.py).
#include <cstdint>

// clang-tidy bugprone-incorrect-roundings: 0.49999999999999994 + 0.5 rounds up to 1.
std::int32_t round_by_adding_half(double v) { return static_cast<std::int32_t>(v + 0.5); }

// cppcheck arrayIndexOutOfBounds.
std::int32_t past_the_end() {
  const std::int32_t values[4] = {0, 1, 2, 3};
  std::int32_t sum = 0;
  for (int i = 0; i <= 4; ++i) {
    sum += values[i];
  }
  return sum;
}
