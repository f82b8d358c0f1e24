// Novelty checks of a frame's standardised features. Formats and bounds: novelty_detector.hpp.
#include "lidarwx/novelty_detector.hpp"

#include "lidarwx/fixed_point.hpp"

namespace lidarwx {
namespace {

// |W e| <= 2^31 * 2^24 per term, kFeatureCount terms: the row accumulator stays below 2^63.
static_assert(kFeatureCount * (std::uint64_t{1} << 55) < (std::uint64_t{1} << 63),
              "novelty row accumulator may overflow");
// y_i^2 <= 2^48, kFeatureCount terms: the squared distance stays below 2^63.
static_assert(kFeatureCount * (std::uint64_t{1} << 48) < (std::uint64_t{1} << 63),
              "novelty distance may overflow");

struct ClassDistance {
  std::int64_t d2_q32 = 0;   ///< Q32.32
  std::uint8_t top_row = 0;  ///< row with the largest y_i^2
};

ClassDistance class_distance(const std::array<std::int32_t, kFeatureCount>& z,
                             const NoveltyGaussian& g) {
  // Only the active rows count: a feature the class heads do not use has W(i, i) = 0 and,
  // checked by novelty_in_range, a zero row and column, so skipping it is exact.
  std::array<std::uint8_t, kFeatureCount> active{};
  std::size_t n = 0;
  std::array<std::int64_t, kFeatureCount> e{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    if (g.whiten_q16[novelty_triangle_index(f, f)] != 0) {
      active[n++] = static_cast<std::uint8_t>(f);
      e[f] = static_cast<std::int64_t>(z[f]) - g.mean_q16[f];  // |e| <= 2^24 (checked tables)
    }
  }
  ClassDistance out;
  std::int64_t top = 0;  // the first row with the largest y_i^2; row 0 when every y_i is 0
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t i = active[a];
    const std::size_t row = novelty_triangle_index(i, 0);
    std::int64_t acc = 0;
    for (std::size_t b = 0; b <= a; ++b) {
      acc += static_cast<std::int64_t>(g.whiten_q16[row + active[b]]) * e[active[b]];
    }
    const std::int64_t y = clamp(round_shift(acc, 16), -std::int64_t{kNoveltyYLimitQ16},
                                 std::int64_t{kNoveltyYLimitQ16});
    const std::int64_t y2 = y * y;
    out.d2_q32 += y2;
    if (y2 > top) {
      top = y2;
      out.top_row = static_cast<std::uint8_t>(i);
    }
  }
  return out;
}

}  // namespace

const char* to_string(NoveltyReason reason) {
  switch (reason) {
    case NoveltyReason::none: return "none";
    case NoveltyReason::distance: return "distance";
    case NoveltyReason::feature_range: return "feature_range";
  }
  return "unknown";
}

bool novelty_in_range(const NoveltyModel& model) {
  if (model.distance_threshold_q16 < 0) {
    return false;
  }
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    if (model.z_min_q16[f] > model.z_max_q16[f]) {
      return false;
    }
  }
  for (const NoveltyGaussian& g : model.classes) {
    for (const std::int32_t m : g.mean_q16) {
      if (m > kNoveltyMeanLimitQ16 || m < -kNoveltyMeanLimitQ16) {
        return false;
      }
    }
    // An inactive feature (W(f, f) = 0) has a zero row and column: assess_novelty skips it.
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      if (g.whiten_q16[novelty_triangle_index(f, f)] != 0) {
        continue;
      }
      for (std::size_t k = 0; k < kFeatureCount; ++k) {
        const std::size_t at = k < f ? novelty_triangle_index(f, k) : novelty_triangle_index(k, f);
        if (g.whiten_q16[at] != 0) {
          return false;
        }
      }
    }
  }
  return true;
}

NoveltyResult assess_novelty(const std::array<std::int32_t, kFeatureCount>& z,
                             const NoveltyModel& model) {
  NoveltyResult result;
  if (model.distance_threshold_q16 == 0) {
    return result;  // no novelty tables: every frame is assessable
  }
  ClassDistance nearest;
  for (std::size_t c = 0; c < kNoveltyClassCount; ++c) {
    const ClassDistance d = class_distance(z, model.classes[c]);
    if (c == 0U || d.d2_q32 < nearest.d2_q32) {
      nearest = d;
    }
  }
  const std::int64_t d2_q16 = round_shift(nearest.d2_q32, 16);
  result.distance_q16 = saturate<std::int32_t>(d2_q16);

  std::int64_t worst_excess = 0;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    const std::int64_t below = static_cast<std::int64_t>(model.z_min_q16[f]) - z[f];
    const std::int64_t above = static_cast<std::int64_t>(z[f]) - model.z_max_q16[f];
    const std::int64_t excess = below > above ? below : above;
    if (excess > worst_excess) {
      worst_excess = excess;
      result.feature = static_cast<std::uint8_t>(f);
    }
  }
  if (worst_excess > 0) {
    result.assessable = false;
    result.reason = NoveltyReason::feature_range;
  } else if (result.distance_q16 > model.distance_threshold_q16) {
    result.assessable = false;
    result.reason = NoveltyReason::distance;
    result.feature = nearest.top_row;
  } else {
    result.feature = nearest.top_row;
  }
  return result;
}

}  // namespace lidarwx
