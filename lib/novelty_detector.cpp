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

ClassDistance class_distance(const std::array<std::int32_t, kFeatureCount>& z, const NoveltyView& v,
                             std::size_t c) {
  // Only the active rows count: a feature the class heads do not use has W(i, i) = 0 and,
  // checked by novelty_in_range, a zero row and column, so skipping it is exact. Positions
  // p in the view's feature list; the view of a full model has feature p at position p.
  const std::int32_t* mean = v.mean_q16[c];
  const std::int32_t* whiten = v.whiten_q16[c];
  std::array<std::uint8_t, kFeatureCount> active{};
  std::size_t n = 0;
  std::array<std::int64_t, kFeatureCount> e{};
  for (std::size_t p = 0; p < v.feature_count; ++p) {
    if (whiten[novelty_triangle_index(p, p)] != 0) {
      active[n++] = static_cast<std::uint8_t>(p);
      e[p] = static_cast<std::int64_t>(z[v.features[p]]) - mean[p];  // |e| <= 2^24
    }
  }
  ClassDistance out;
  std::int64_t top = 0;  // the first row with the largest y_i^2; row 0 when every y_i is 0
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t i = active[a];
    const std::size_t row = novelty_triangle_index(i, 0);
    std::int64_t acc = 0;
    for (std::size_t b = 0; b <= a; ++b) {
      acc += static_cast<std::int64_t>(whiten[row + active[b]]) * e[active[b]];
    }
    const std::int64_t y = clamp(round_shift(acc, 16), -std::int64_t{kNoveltyYLimitQ16},
                                 std::int64_t{kNoveltyYLimitQ16});
    const std::int64_t y2 = y * y;
    out.d2_q32 += y2;
    if (y2 > top) {
      top = y2;
      out.top_row = v.features[i];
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

bool novelty_in_range(const NoveltyModel& model) { return novelty_in_range(novelty_view(model)); }

bool novelty_in_range(const NoveltyView& v) {
  if (v.distance_threshold_q16 < 0 || v.z_min_q16 == nullptr || v.z_max_q16 == nullptr ||
      v.feature_count > kFeatureCount || (v.feature_count != 0U && v.features == nullptr)) {
    return false;
  }
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    if ((*v.z_min_q16)[f] > (*v.z_max_q16)[f]) {
      return false;
    }
  }
  for (std::size_t p = 0; p < v.feature_count; ++p) {
    if (v.features[p] >= kFeatureCount || (p > 0U && v.features[p] <= v.features[p - 1U])) {
      return false;
    }
  }
  if (v.feature_count == 0U) {
    return true;
  }
  for (std::size_t c = 0; c < kNoveltyClassCount; ++c) {
    const std::int32_t* mean = v.mean_q16[c];
    const std::int32_t* whiten = v.whiten_q16[c];
    if (mean == nullptr || whiten == nullptr) {
      return false;
    }
    for (std::size_t p = 0; p < v.feature_count; ++p) {
      if (mean[p] > kNoveltyMeanLimitQ16 || mean[p] < -kNoveltyMeanLimitQ16) {
        return false;
      }
    }
    // An inactive feature (W(f, f) = 0) has a zero row and column: assess_novelty skips it.
    for (std::size_t p = 0; p < v.feature_count; ++p) {
      if (whiten[novelty_triangle_index(p, p)] != 0) {
        continue;
      }
      for (std::size_t k = 0; k < v.feature_count; ++k) {
        const std::size_t at = k < p ? novelty_triangle_index(p, k) : novelty_triangle_index(k, p);
        if (whiten[at] != 0) {
          return false;
        }
      }
    }
  }
  return true;
}

NoveltyResult assess_novelty(const std::array<std::int32_t, kFeatureCount>& z,
                             const NoveltyModel& model) {
  return assess_novelty(z, novelty_view(model));
}

NoveltyResult assess_novelty(const std::array<std::int32_t, kFeatureCount>& z,
                             const NoveltyView& v) {
  NoveltyResult result;
  if (v.distance_threshold_q16 == 0) {
    return result;  // no novelty tables: every frame is assessable
  }
  ClassDistance nearest;
  for (std::size_t c = 0; c < kNoveltyClassCount; ++c) {
    const ClassDistance d = class_distance(z, v, c);
    if (c == 0U || d.d2_q32 < nearest.d2_q32) {
      nearest = d;
    }
  }
  const std::int64_t d2_q16 = round_shift(nearest.d2_q32, 16);
  result.distance_q16 = saturate<std::int32_t>(d2_q16);

  std::int64_t worst_excess = 0;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    const std::int64_t below = static_cast<std::int64_t>((*v.z_min_q16)[f]) - z[f];
    const std::int64_t above = static_cast<std::int64_t>(z[f]) - (*v.z_max_q16)[f];
    const std::int64_t excess = below > above ? below : above;
    if (excess > worst_excess) {
      worst_excess = excess;
      result.feature = static_cast<std::uint8_t>(f);
    }
  }
  if (worst_excess > 0) {
    result.assessable = false;
    result.reason = NoveltyReason::feature_range;
  } else if (result.distance_q16 > v.distance_threshold_q16) {
    result.assessable = false;
    result.reason = NoveltyReason::distance;
    result.feature = nearest.top_row;
  } else {
    result.feature = nearest.top_row;
  }
  return result;
}

}  // namespace lidarwx
