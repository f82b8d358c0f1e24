// Whether a frame resembles the training data at all: the "not assessable" test.
//
// A linear classifier gives every input a class, also inputs unlike anything it was trained
// on (another sensor's intensity scale, a wall at 1 m): there it answers confidently and
// wrongly. Two checks on the standardised features z (Q16.16, the ones the class heads use):
//
//  * feature range: z_f outside [z_min_f, z_max_f] (the training range widened by the
//    trainer's margin). Reason feature_range; feature = the f furthest outside.
//  * distance: class-conditional Gaussian (Mahalanobis) distance
//        d_c^2 = || W_c (z - m_c) ||^2,   W_c = chol(Sigma_c + shrinkage)^-1 (lower triangular)
//    and the frame's distance d^2 = min_c d_c^2 (it must resemble at least one class).
//    d^2 > threshold: reason distance; feature = the row i of W_c of the nearest class with
//    the largest (W_c (z - m_c))_i^2, i.e. feature i given features 0..i-1.
//  The range check is reported first (it names one feature exactly).
//
// Fixed point (all shifts round half up, as in weather_model.hpp):
//   m_c, z_min, z_max: Q16.16 int32 (|m_c| <= 2^23 by parse check);
//   W_c: Q15.16 int32, row-major lower triangle (kNoveltyTriangle entries);
//   e_f = z_f - m_c,f: |e| <= 2^24;
//   y_i = sat(rshift(sum_{j<=i} int64(W_ij) e_j, 16), +-kNoveltyYLimitQ16)   Q16.16
//     |W e| <= 2^31 * 2^24 = 2^55 per term, kFeatureCount terms < 2^61: no int64 overflow;
//   d_c^2 = sum_i int64(y_i)^2 in Q32.32: y_i^2 <= 2^48, kFeatureCount terms < 2^54;
//   distance_q16 = sat32(rshift(d^2, 16)) (Q16.16, saturates at 32768.0).
// A feature with W_c(f, f) = 0 is inactive in class c: its row and column must be zero
// (novelty_in_range), and the distance skips it exactly. The trainer leaves every feature
// the class heads do not use inactive.
// No heap, no floating point. Time: kClassCount * (kFeatureCount + U (U + 1) / 2)
// multiply-adds and checks per frame for U active features (U <= kFeatureCount).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lidarwx/features.hpp"

namespace lidarwx {

inline constexpr std::size_t kNoveltyClassCount = 3;  ///< one Gaussian per WeatherClass
inline constexpr std::size_t kNoveltyTriangle = kFeatureCount * (kFeatureCount + 1) / 2;
inline constexpr std::int32_t kNoveltyYLimitQ16 = 1 << 24;     ///< |y_i| saturates at 256.0
inline constexpr std::int32_t kNoveltyMeanLimitQ16 = 1 << 23;  ///< |m_c| <= 128.0

/// Index of W(i, j), j <= i, in the row-major lower triangle.
constexpr std::size_t novelty_triangle_index(std::size_t i, std::size_t j) {
  return i * (i + 1U) / 2U + j;
}

/// One class's Gaussian: mean and whitening matrix of the standardised features.
struct NoveltyGaussian {
  std::array<std::int32_t, kFeatureCount> mean_q16{};       ///< Q16.16
  std::array<std::int32_t, kNoveltyTriangle> whiten_q16{};  ///< Q15.16, lower triangle
};

/// The novelty tables of a model (model file block: docs/model-format.md).
struct NoveltyModel {
  /// 0: the check is off (every frame assessable); otherwise d^2 above it is novel. Q16.16.
  std::int32_t distance_threshold_q16 = 0;
  std::array<std::int32_t, kFeatureCount> z_min_q16{};  ///< Q16.16, <= z_max_q16
  std::array<std::int32_t, kFeatureCount> z_max_q16{};
  std::array<NoveltyGaussian, kNoveltyClassCount> classes{};
};

/// Feature f at position f: the view of a full NoveltyModel lists every feature.
constexpr std::array<std::uint8_t, kFeatureCount> make_all_novelty_features() {
  std::array<std::uint8_t, kFeatureCount> all{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    all[f] = static_cast<std::uint8_t>(f);
  }
  return all;
}
inline constexpr std::array<std::uint8_t, kFeatureCount> kAllNoveltyFeatures =
    make_all_novelty_features();

/// The novelty tables as assess_novelty() reads them: the ranges of every feature, and the
/// Gaussians over a list of U features (ascending) only, mean and whitening triangle indexed
/// by the position in that list. A full NoveltyModel is the view with every feature
/// (novelty_view); a compiled-in model (PackedNovelty) lists only the features that are
/// active in some class: the others have zero rows and columns (novelty_in_range), so
/// dropping them changes no result.
struct NoveltyView {
  std::int32_t distance_threshold_q16 = 0;
  const std::array<std::int32_t, kFeatureCount>* z_min_q16 = nullptr;
  const std::array<std::int32_t, kFeatureCount>* z_max_q16 = nullptr;
  std::size_t feature_count = 0;                                   ///< U <= kFeatureCount
  const std::uint8_t* features = nullptr;                          ///< U feature indexes, ascending
  std::array<const std::int32_t*, kNoveltyClassCount> mean_q16{};  ///< U per class
  std::array<const std::int32_t*, kNoveltyClassCount> whiten_q16{};  ///< U (U + 1) / 2
};

/// A model's novelty tables over U features (capacity chosen by the generated header).
template <std::size_t U>
struct PackedNovelty {
  static_assert(U <= kFeatureCount, "at most every feature");
  std::int32_t distance_threshold_q16 = 0;
  std::array<std::int32_t, kFeatureCount> z_min_q16{};
  std::array<std::int32_t, kFeatureCount> z_max_q16{};
  std::array<std::uint8_t, U> features{};
  std::array<std::array<std::int32_t, U>, kNoveltyClassCount> mean_q16{};
  std::array<std::array<std::int32_t, U*(U + 1) / 2>, kNoveltyClassCount> whiten_q16{};
};

constexpr NoveltyView novelty_view(const NoveltyModel& model) {
  NoveltyView v;
  v.distance_threshold_q16 = model.distance_threshold_q16;
  v.z_min_q16 = &model.z_min_q16;
  v.z_max_q16 = &model.z_max_q16;
  v.feature_count = kFeatureCount;
  v.features = kAllNoveltyFeatures.data();
  for (std::size_t c = 0; c < kNoveltyClassCount; ++c) {
    v.mean_q16[c] = model.classes[c].mean_q16.data();
    v.whiten_q16[c] = model.classes[c].whiten_q16.data();
  }
  return v;
}

template <std::size_t U>
constexpr NoveltyView novelty_view(const PackedNovelty<U>& packed) {
  NoveltyView v;
  v.distance_threshold_q16 = packed.distance_threshold_q16;
  v.z_min_q16 = &packed.z_min_q16;
  v.z_max_q16 = &packed.z_max_q16;
  v.feature_count = U;
  v.features = packed.features.data();
  for (std::size_t c = 0; c < kNoveltyClassCount; ++c) {
    v.mean_q16[c] = packed.mean_q16[c].data();
    v.whiten_q16[c] = packed.whiten_q16[c].data();
  }
  return v;
}

enum class NoveltyReason : std::uint8_t { none = 0, distance = 1, feature_range = 2 };
const char* to_string(NoveltyReason reason);

struct NoveltyResult {
  bool assessable = true;
  NoveltyReason reason = NoveltyReason::none;
  std::int32_t distance_q16 = 0;  ///< min_c d_c^2, Q16.16 saturated; 0 when the check is off
  std::uint8_t feature = 0;       ///< the feature that contributed most (see above)
};

/// True when the threshold is >= 0, every z_min <= z_max and every |mean| <= 128.0.
bool novelty_in_range(const NoveltyModel& model);
/// The same for a view; also: every table present, the features ascending and in range.
bool novelty_in_range(const NoveltyView& view);

/// The two checks on the standardised features z (Q16.16).
NoveltyResult assess_novelty(const std::array<std::int32_t, kFeatureCount>& z,
                             const NoveltyModel& model);
/// The same from a view: for a view of the same tables, the same result.
NoveltyResult assess_novelty(const std::array<std::int32_t, kFeatureCount>& z,
                             const NoveltyView& view);

}  // namespace lidarwx
