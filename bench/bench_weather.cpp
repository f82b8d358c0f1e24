// Per-firing cost of WeatherModel::apply() (docs/simulation.md, "Cost"). The firings look like
// a dual-return stream: 3/4 with a road or object echo at 5-45 m, 1/3 with a second echo at
// 50-90 m, the rest empty. Run a Release build.
#include <chrono>
#include <cstdio>
#include <vector>

#include "lidarwx/sim/weather.hpp"

namespace {

using namespace lidarwx::sim;

constexpr std::uint64_t kSeed = 20190609;

}  // namespace

int main() {
  std::vector<Firing> firings(4096);
  for (std::size_t i = 0; i < firings.size(); ++i) {
    Rng make(kSeed, i);
    if (i % 4 != 0) {
      firings[i].add(target_echo(5.0 + 40.0 * make.uniform(), 5.0 + 50.0 * make.uniform(), i % 2 == 0));
    }
    if (i % 3 == 0) {
      firings[i].add(target_echo(50.0 + 40.0 * make.uniform(), 30.0 + 50.0 * make.uniform()));
    }
  }
  constexpr std::size_t kN = 4000000;
  auto measure = [&](const WeatherModel* model, std::size_t* echoes) {
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < kN; ++i) {
      Firing f = firings[i & 4095U];
      Rng rng(kSeed, i);
      if (model != nullptr) model->apply(f, rng);
      *echoes += f.count + (rng.next_u64() & 1U);  // keeps the loop from being optimised out
    }
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(kN);
  };
  std::size_t sink = 0;
  const double baseline = measure(nullptr, &sink);
  std::printf("baseline (firing copy + Rng) %.1f ns\n", baseline);
  struct Row {
    const char* name;
    WeatherCondition c;
  };
  for (const Row& row :
       {Row{"clear", WeatherCondition::clear()}, Row{"rain 1", WeatherCondition::rain(1.0)},
        Row{"rain 5", WeatherCondition::rain(5.0)}, Row{"rain 20", WeatherCondition::rain(20.0)},
        Row{"rain 55", WeatherCondition::rain(55.0)},
        Row{"fog 1000", WeatherCondition::fog(1000.0)},
        Row{"fog 200", WeatherCondition::fog(200.0)}, Row{"fog 80", WeatherCondition::fog(80.0)},
        Row{"fog 40", WeatherCondition::fog(40.0)}, Row{"fog 25", WeatherCondition::fog(25.0)}}) {
    const auto t0 = std::chrono::steady_clock::now();
    const WeatherModel model(row.c);
    const auto t1 = std::chrono::steady_clock::now();
    std::size_t echoes = 0;
    const double ns = measure(&model, &echoes);
    std::printf("%-8s apply %.1f ns per firing (total %.1f), tables %.2f ms\n", row.name,
                ns - baseline, ns, std::chrono::duration<double, std::milli>(t1 - t0).count());
    sink += echoes;
  }
  return sink > 0 ? 0 : 1;
}
