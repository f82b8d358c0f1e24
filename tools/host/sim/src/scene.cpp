#include "lidarwx/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace lidarwx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSectorsPerRad = static_cast<double>(Scene::kBuckets) / (2.0 * kPi);
/// Mean |cos| between a ray and randomly oriented leaves.
constexpr double kLeafOrientation = 0.5;
/// A beam with less than this fraction of its power left ends (nothing behind is seen).
constexpr double kMinBeamFraction = 0.02;
constexpr std::size_t kMaxVegetationSpans = 4;
constexpr std::size_t kMaxLeaves = 8;
/// Sector ranges are widened by this much, more than twice the error of fast_atan2 (used
/// both for the ranges and for the ray's sector).
constexpr double kSectorMarginRad = 1e-4;

constexpr const char* kNames[] = {"empty_road",      "traffic_jam", "inner_city",
                                  "approaching_car", "leaving_car", "crossing_pedestrian",
                                  "indoor_hall",     "roof_mount",  "bench"};

std::uint64_t hash_cell(std::int64_t ix, std::int64_t iy, std::uint64_t seed) {
  std::uint64_t z = seed ^ (static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ULL) ^
                    (static_cast<std::uint64_t>(iy) * 0xC2B2AE3D27D4EB4FULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

// atan2 within 1.2e-5 rad (Abramowitz and Stegun 4.4.49 after octant reduction), 4x faster
// than std::atan2. It only assigns sectors; kSectorMarginRad absorbs its error.
[[gnu::always_inline]] inline double fast_atan2(double y, double x) {
  const double ax = std::fabs(x);
  const double ay = std::fabs(y);
  const double a = std::min(ax, ay) / std::max(ax, ay);
  const double s = a * a;
  double r =
      a * (0.9998660 + s * (-0.3302995 + s * (0.1801410 + s * (-0.0851330 + s * 0.0208351))));
  r = ay > ax ? 0.5 * kPi - r : r;
  r = x < 0.0 ? kPi - r : r;
  return y < 0.0 ? -r : r;
}

/// An angle difference of two atan2 results, wrapped into [-pi, pi].
double wrap_pi(double a) { return a > kPi ? a - 2.0 * kPi : a < -kPi ? a + 2.0 * kPi : a; }

}  // namespace

const char* to_string(ScenarioType type) { return kNames[static_cast<std::size_t>(type)]; }

bool parse_scenario(const std::string& name, ScenarioType* type) {
  for (ScenarioType t : kScenarioTypes) {
    if (name == to_string(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

bool is_scenario(const std::string& name) {
  ScenarioType t{};
  return parse_scenario(name, &t);
}

std::string scenario_names() {
  std::string s;
  for (ScenarioType t : kScenarioTypes) {
    s += s.empty() ? "" : ", ";
    s += to_string(t);
  }
  return s;
}

// ---- primitives ---------------------------------------------------------------------------

void Scene::add(const Box& box) {
  Primitive p;
  p.shape = Shape::box;
  p.x = box.center.x;
  p.y = box.center.y;
  p.z = box.center.z;
  p.hx = box.half.x;
  p.hy = box.half.y;
  p.hz = box.half.z;
  const double quarters = box.yaw_rad / (0.5 * kPi);
  if (std::fabs(quarters - std::nearbyint(quarters)) < 1e-9) {
    p.shape = Shape::aabb;  // exact, and no rotation per ray
    if ((static_cast<long>(std::nearbyint(quarters)) & 1L) != 0) {
      std::swap(p.hx, p.hy);
    }
  } else {
    p.cos_yaw = std::cos(box.yaw_rad);
    p.sin_yaw = std::sin(box.yaw_rad);
  }
  p.surface = box.surface;
  p.motion = box.motion;
  all_.push_back({static_cast<std::uint32_t>(primitives_.size()), 0.0, p.z - p.hz, p.z + p.hz});
  primitives_.push_back(p);
  index_end_s_ = index_begin_s_ - 1.0;
}

void Scene::add(const Cylinder& c) {
  Primitive p;
  p.shape = Shape::cylinder;
  p.x = c.x;
  p.y = c.y;
  p.z = 0.5 * (c.z_min + c.z_max);
  p.hx = c.radius;
  p.hy = c.radius;
  p.hz = 0.5 * (c.z_max - c.z_min);
  p.surface = c.surface;
  p.motion = c.motion;
  all_.push_back({static_cast<std::uint32_t>(primitives_.size()), 0.0, p.z - p.hz, p.z + p.hz});
  primitives_.push_back(p);
  index_end_s_ = index_begin_s_ - 1.0;
}

void Scene::position(const Primitive& p, double t, double* x, double* y) {
  const double tm = std::min(t, p.motion.stop_s);
  *x = p.x + p.motion.vx_m_s * tm;
  *y = p.y + p.motion.vy_m_s * tm;
}

namespace {

[[gnu::always_inline]] inline double reciprocal(double v) { return std::fabs(v) < 1e-12 ? 0.0 : 1.0 / v; }

// Narrows [*t0, *t1] to the slab |lo + t ld| <= h, inv = 1 / ld (0: parallel to it). The
// face entered last is the one hit: its incidence cosine is |ld|.
[[gnu::always_inline]] inline bool slab(double lo, double ld, double inv, double h, double* t0,
                                        double* t1, double* cos_in) {
  if (inv == 0.0) {
    return std::fabs(lo) <= h;
  }
  double ta = (-h - lo) * inv;
  double tb = (h - lo) * inv;
  if (ta > tb) {
    std::swap(ta, tb);
  }
  if (ta > *t0) {
    *t0 = ta;
    *cos_in = std::fabs(ld);
  }
  *t1 = std::min(*t1, tb);
  return *t0 <= *t1;
}

}  // namespace

// Slab tests in the primitive's own frame; the direction stays a unit vector under the
// rotation, so no normal is rotated back.
inline bool Scene::intersect(const Primitive& p, const Ray& ray, double t, Hit* hit) {
  const Vec3& o = ray.o;
  const Vec3& d = ray.d;
  double cx = 0.0;
  double cy = 0.0;
  position(p, t, &cx, &cy);
  const double rx = o.x - cx;
  const double ry = o.y - cy;
  double t0 = -kInf;
  double t1 = kInf;
  double cos_in = 0.0;
  if (p.shape == Shape::aabb) {
    if (!slab(rx, d.x, ray.inv.x, p.hx, &t0, &t1, &cos_in) ||
        !slab(ry, d.y, ray.inv.y, p.hy, &t0, &t1, &cos_in)) {
      return false;
    }
  } else if (p.shape == Shape::box) {
    const double c = p.cos_yaw;
    const double s = p.sin_yaw;
    const double lx = c * d.x + s * d.y;
    const double ly = -s * d.x + c * d.y;
    if (!slab(c * rx + s * ry, lx, reciprocal(lx), p.hx, &t0, &t1, &cos_in) ||
        !slab(-s * rx + c * ry, ly, reciprocal(ly), p.hy, &t0, &t1, &cos_in)) {
      return false;
    }
  } else {
    const double a = d.x * d.x + d.y * d.y;
    const double cc = rx * rx + ry * ry - p.hx * p.hx;
    if (a < 1e-24) {
      if (cc > 0.0) {
        return false;
      }
    } else {
      const double b = rx * d.x + ry * d.y;
      const double disc = b * b - a * cc;
      if (disc < 0.0) {
        return false;
      }
      const double sq = std::sqrt(disc);
      t0 = (-b - sq) / a;
      t1 = (-b + sq) / a;
      const double nx = (rx + t0 * d.x) / p.hx;  // entry through the curved side
      const double ny = (ry + t0 * d.y) / p.hx;
      cos_in = std::max(0.0, -(nx * d.x + ny * d.y));
    }
  }
  if (!slab(o.z - p.z, d.z, ray.inv.z, p.hz, &t0, &t1, &cos_in) || t1 <= 0.0) {
    return false;
  }
  hit->t_in = t0;
  hit->t_out = t1;
  hit->cos_incidence = cos_in;
  return true;
}

// ---- azimuth-sector index -----------------------------------------------------------------

// The footprint swept in [t0, t1] is the convex hull of the footprints at both ends (the
// motion is along one line). Seen from outside, its angular extent is that of its extreme
// points: the corners of the box, or the tangents of the circle, at both ends. Footprints
// are inflated by kViewTolerance_m so rays from origins near the viewpoint are covered.
void Scene::sectors(const Primitive& p, double view_x, double view_y, double t0, double t1,
                    long* first, long* last, double* near_m) {
  double ax = 0.0;
  double ay = 0.0;
  double bx = 0.0;
  double by = 0.0;
  position(p, t0, &ax, &ay);
  position(p, t1, &bx, &by);
  ax -= view_x;
  ay -= view_y;
  bx -= view_x;
  by -= view_y;
  const double m = kViewTolerance_m;
  const double radius = p.shape != Shape::cylinder ? std::sqrt(p.hx * p.hx + p.hy * p.hy) : p.hx;
  // Distance from the viewpoint to the centre's path.
  const double sx = bx - ax;
  const double sy = by - ay;
  const double len2 = sx * sx + sy * sy;
  const double u = len2 > 0.0 ? std::clamp(-(ax * sx + ay * sy) / len2, 0.0, 1.0) : 0.0;
  const double path = std::hypot(ax + u * sx, ay + u * sy);
  *near_m = std::max(0.0, path - radius - m);
  if (p.shape != Shape::cylinder && len2 == 0.0) {  // at rest: exact distance to the rectangle
    const double lx = std::fabs(p.cos_yaw * ax + p.sin_yaw * ay) - p.hx;
    const double ly = std::fabs(-p.sin_yaw * ax + p.cos_yaw * ay) - p.hy;
    *near_m = std::max(0.0, std::hypot(std::max(lx, 0.0), std::max(ly, 0.0)) - m);
  }
  if (path <= radius + m) {
    *first = 0;
    *last = static_cast<long>(kBuckets) - 1;
    return;
  }
  const double ref = fast_atan2(0.5 * (ay + by), 0.5 * (ax + bx));
  double lo = kInf;
  double hi = -kInf;
  for (int end = 0; end < 2; ++end) {
    const double cx = end == 0 ? ax : bx;
    const double cy = end == 0 ? ay : by;
    if (p.shape != Shape::cylinder) {
      const double ex = p.hx + m;
      const double ey = p.hy + m;
      for (int corner = 0; corner < 4; ++corner) {
        const double lx = (corner & 1) != 0 ? ex : -ex;
        const double ly = (corner & 2) != 0 ? ey : -ey;
        const double qx = cx + p.cos_yaw * lx - p.sin_yaw * ly;
        const double qy = cy + p.sin_yaw * lx + p.cos_yaw * ly;
        const double delta = wrap_pi(fast_atan2(qy, qx) - ref);
        lo = std::min(lo, delta);
        hi = std::max(hi, delta);
      }
    } else {
      const double half = std::asin((p.hx + m) / std::hypot(cx, cy));
      const double delta = wrap_pi(fast_atan2(cy, cx) - ref);
      lo = std::min(lo, delta - half);
      hi = std::max(hi, delta + half);
    }
  }
  *first = static_cast<long>(std::floor((ref + lo - kSectorMarginRad + kPi) * kSectorsPerRad));
  *last = static_cast<long>(std::floor((ref + hi + kSectorMarginRad + kPi) * kSectorsPerRad));
}

void Scene::prepare(double view_x, double view_y, double t_begin, double t_end) {
  constexpr long n = static_cast<long>(kBuckets);
  auto wrap = [](long b) { return static_cast<std::size_t>(((b % n) + n) % n); };
  std::vector<long> first(primitives_.size());
  std::vector<long> last(primitives_.size());
  std::vector<double> near(primitives_.size());
  bucket_start_.assign(kBuckets + 1, 0U);
  sector_memo_.resize(primitives_.size());
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    std::array<double, 6> key{view_x, view_y, 0.0, 0.0, 0.0, 0.0};
    position(primitives_[i], t_begin, &key[2], &key[3]);
    position(primitives_[i], t_end, &key[4], &key[5]);
    SectorMemo& memo = sector_memo_[i];
    // Bitwise: the same inputs give the same sectors, down to the sign of a zero.
    if (!memo.valid || std::memcmp(memo.key.data(), key.data(), sizeof key) != 0) {
      sectors(primitives_[i], view_x, view_y, t_begin, t_end, &memo.first, &memo.last,
              &memo.near_m);
      memo.key = key;
      memo.valid = true;
    }
    first[i] = memo.first;
    last[i] = memo.last;
    near[i] = memo.near_m;
    if (last[i] - first[i] >= n) {
      first[i] = 0;
      last[i] = n - 1;
    }
    for (long b = first[i]; b <= last[i]; ++b) {
      ++bucket_start_[wrap(b) + 1U];
    }
  }
  for (std::size_t b = 0; b < kBuckets; ++b) {
    bucket_start_[b + 1U] += bucket_start_[b];
  }
  bucket_items_.assign(bucket_start_[kBuckets], Candidate{});
  std::vector<std::uint32_t> fill(bucket_start_.begin(), bucket_start_.end() - 1);
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    for (long b = first[i]; b <= last[i]; ++b) {
      bucket_items_[fill[wrap(b)]++] = {all_[i].index, near[i], all_[i].z_min, all_[i].z_max, 0.0, 0.0};
    }
  }
  for (std::size_t b = 0; b < kBuckets; ++b) {  // nearest first; ties in primitive order
    std::sort(bucket_items_.begin() + bucket_start_[b],
              bucket_items_.begin() + bucket_start_[b + 1U],
              [](const Candidate& x, const Candidate& y) {
                return x.near_m < y.near_m || (x.near_m == y.near_m && x.index < y.index);
              });
    double rest_min = kInf;
    double rest_max = -kInf;
    for (std::uint32_t i = bucket_start_[b + 1U]; i-- > bucket_start_[b];) {
      Candidate& c = bucket_items_[i];
      rest_min = std::min(rest_min, c.z_min);
      rest_max = std::max(rest_max, c.z_max);
      c.rest_z_min = rest_min;
      c.rest_z_max = rest_max;
    }
  }
  index_begin_s_ = t_begin;
  index_end_s_ = t_end;
}

double Scene::mean_candidates() const {
  if (index_end_s_ < index_begin_s_) {
    return static_cast<double>(primitives_.size());
  }
  return static_cast<double>(bucket_items_.size()) / static_cast<double>(kBuckets);
}

// ---- ray casting --------------------------------------------------------------------------

void Scene::cast(const Vec3& o, const Vec3& d, double t, Rng& rng, RayEchoes& out) const {
  out.count = 0;
  double best = kMaxRange_m;
  const Surface* best_surface = nullptr;
  double best_cos = 0.0;
  bool best_is_ground = false;
  if (ground_.present && d.z < 0.0 && o.z > 0.0 && -o.z / d.z < best) {
    best = -o.z / d.z;
    best_is_ground = true;
    best_cos = -d.z;
  }

  // The reciprocals are taken at the first full test: most rays never reach one.
  Ray ray{o, d, {0.0, 0.0, 0.0}};
  bool have_inv = false;
  const Candidate* it = all_.data();
  const Candidate* end = it + all_.size();
  const double horizontal = std::sqrt(d.x * d.x + d.y * d.y);
  const double slope = d.z / horizontal;  // rise per metre of horizontal travel
  if (t >= index_begin_s_ && t <= index_end_s_ && horizontal > 1e-9) {
    auto b = static_cast<std::size_t>((fast_atan2(d.y, d.x) + kPi) * kSectorsPerRad);
    b = b >= kBuckets ? 0U : b;  // atan2 = +pi is the sector of -pi
    it = bucket_items_.data() + bucket_start_[b];
    end = bucket_items_.data() + bucket_start_[b + 1U];
  }

  // Vegetation volumes crossed before the opaque hit; the nearest few are kept, sorted,
  // so the result does not depend on the order primitives are tested in.
  struct Span {
    double t_in;
    double t_out;
    const Surface* surface;
  };
  std::array<Span, kMaxVegetationSpans> spans;  // uninitialised: only [0, n_spans) is read
  std::size_t n_spans = 0;
  for (; it != end; ++it) {
    if (it->near_m > best * horizontal) {
      break;  // this and every later candidate lie beyond the nearest hit so far
    }
    // Where the ray could first reach the primitive it is already above (below) it, and
    // rising (falling): no hit.
    const double z_near = o.z + it->near_m * slope;
    // z_near only grows (shrinks) along the list: every later candidate fails the test below.
    if ((slope >= 0.0 && z_near > it->rest_z_max) || (slope <= 0.0 && z_near < it->rest_z_min)) {
      break;
    }
    if ((slope >= 0.0 && z_near > it->z_max) || (slope <= 0.0 && z_near < it->z_min)) {
      continue;
    }
    const Primitive& p = primitives_[it->index];
    Hit hit;
    if (!have_inv) {
      ray.inv = {reciprocal(d.x), reciprocal(d.y), reciprocal(d.z)};
      have_inv = true;
    }
    if (!intersect(p, ray, t, &hit) || hit.t_in >= best) {
      continue;
    }
    if (p.surface.leaf_density_per_m > 0.0) {
      const Span span{std::max(hit.t_in, 0.0), hit.t_out, &p.surface};
      std::size_t j = n_spans < spans.size() ? n_spans++ : spans.size();
      if (j == spans.size()) {  // full: replace the farthest if this one is nearer
        if (span.t_in >= spans[j - 1].t_in) {
          continue;
        }
        --j;
      }
      for (; j > 0 && spans[j - 1].t_in > span.t_in; --j) {
        spans[j] = spans[j - 1];
      }
      spans[j] = span;
    } else if (hit.t_in > 1e-9) {  // an origin inside a solid sees nothing of it
      best = hit.t_in;
      best_surface = &p.surface;
      best_cos = hit.cos_incidence;
      best_is_ground = false;
    }
  }

  // Leaf encounters: exponential free paths inside each vegetation volume up to the opaque
  // hit, each returning a fraction of what is left of the beam.
  struct Leaf {
    double range;
    double fraction;
    double reflectivity;
  };
  std::array<Leaf, kMaxLeaves> leaves;
  std::size_t n_leaves = 0;
  for (std::size_t i = 0; i < n_spans; ++i) {
    const Span& s = spans[i];
    double r = s.t_in;
    const double stop = std::min(s.t_out, best);
    while (n_leaves < leaves.size()) {
      r += -std::log(1.0 - rng.uniform()) / s.surface->leaf_density_per_m;
      if (r >= stop) {
        break;
      }
      leaves[n_leaves++] = {r, 0.2 + 0.8 * rng.uniform(), s.surface->reflectivity};
    }
  }
  for (std::size_t i = 1; i < n_leaves; ++i) {  // insertion sort: at most 8, nearly sorted
    const Leaf leaf = leaves[i];
    std::size_t j = i;
    for (; j > 0 && leaves[j - 1].range > leaf.range; --j) {
      leaves[j] = leaves[j - 1];
    }
    leaves[j] = leaf;
  }
  double beam = 1.0;
  for (std::size_t i = 0; i < n_leaves; ++i) {
    if (out.count + 1U < kMaxRayEchoes) {  // keep a slot for the opaque surface
      SimEcho& e = out.echoes[out.count++];
      e = SimEcho{};
      e.range_m = leaves[i].range;
      e.intensity = leaves[i].reflectivity * kLeafOrientation * leaves[i].fraction * beam;
    }
    beam *= 1.0 - leaves[i].fraction;
    if (beam < kMinBeamFraction) {
      return;
    }
  }

  if (best_surface == nullptr && !best_is_ground) {
    return;
  }
  double reflectivity = 0.0;
  if (best_is_ground) {
    reflectivity = ground_reflectivity(o.x + best * d.x, o.y + best * d.y);
  } else {
    reflectivity = best_surface->reflectivity;
  }
  const double angle_factor = reflectivity > 100.0 ? 1.0 : best_cos;
  SimEcho& e = out.echoes[out.count++];
  e = SimEcho{};
  e.range_m = best;
  e.intensity = std::min(255.0, reflectivity * angle_factor * beam);
  e.ground = best_is_ground || best_surface->ground;
}

void Scene::set_ground(const Ground& ground) {
  ground_ = ground;
  mark_index_ = MarkIndex{};
  const std::vector<GroundMark>& marks = ground_.marks;
  if (marks.empty() || marks.size() > 64U) {
    return;
  }
  double lo = kInf;
  double hi = -kInf;
  for (const GroundMark& m : marks) {
    lo = std::min(lo, m.y_min);
    hi = std::max(hi, m.y_max);
  }
  MarkIndex& index = mark_index_;
  const double cell = 1.0 / index.cells_per_m;
  // One spare cell on each side: a y outside [y0, y1] is outside every mark.
  index.y0 = lo - cell;
  index.y1 = hi + cell;
  if (!(index.y1 - index.y0 < 1000.0)) {
    return;  // unbounded or very wide: the plain loop
  }
  const auto n = static_cast<long>((index.y1 - index.y0) * index.cells_per_m) + 1;
  index.cells.assign(static_cast<std::size_t>(n), 0U);
  for (std::size_t j = 0; j < marks.size(); ++j) {
    // A neighbour cell either side absorbs the rounding of the cell computation.
    const long first =
        std::max(0L, static_cast<long>((marks[j].y_min - index.y0) * index.cells_per_m) - 1);
    const long last =
        std::min(n - 1, static_cast<long>((marks[j].y_max - index.y0) * index.cells_per_m) + 1);
    for (long c = first; c <= last; ++c) {
      index.cells[static_cast<std::size_t>(c)] |= std::uint64_t{1} << j;
    }
  }
}

namespace {

// static_cast<int64_t>(std::floor(v)) without the libm call (the same value).
std::int64_t floor_to_int(double v) {
  if (!(std::fabs(v) < 0x1p52)) {
    return static_cast<std::int64_t>(std::floor(v));
  }
  const auto i = static_cast<std::int64_t>(v);  // toward zero
  return static_cast<double>(i) > v ? i - 1 : i;
}

}  // namespace

double Scene::ground_reflectivity(double x, double y) const {
  const std::vector<GroundMark>& marks = ground_.marks;
  auto paints = [&](const GroundMark& m) {
    if (x < m.x_min || x > m.x_max || y < m.y_min || y > m.y_max) {
      return false;
    }
    if (m.dash_m > 0.0) {
      const double u = x - m.phase_m;
      if (u - m.period_m * std::floor(u / m.period_m) >= m.dash_m) {
        return false;
      }
    }
    return true;
  };
  // The first mark in list order that paints (x, y): through the index when there is one.
  auto first_painting_mark = [&]() -> const GroundMark* {
    const MarkIndex& index = mark_index_;
    if (!index.cells.empty() && y >= index.y0 && y <= index.y1) {
      const auto c = std::min(index.cells.size() - 1,
                              static_cast<std::size_t>((y - index.y0) * index.cells_per_m));
      for (std::uint64_t bits = index.cells[c]; bits != 0U; bits &= bits - 1U) {
        const GroundMark& m = marks[static_cast<std::size_t>(__builtin_ctzll(bits))];
        if (paints(m)) return &m;
      }
      return nullptr;
    }
    if (!index.cells.empty() && (y < index.y0 || y > index.y1)) {
      return nullptr;  // outside every mark
    }
    for (const GroundMark& m : marks) {  // no index, or y is NaN
      if (paints(m)) return &m;
    }
    return nullptr;
  };
  double r = ground_.reflectivity;
  if (const GroundMark* mark = first_painting_mark()) {
    r = mark->reflectivity;
  } else {
    for (const GroundBand& b : ground_.bands) {
      if (y >= b.y_min && y < b.y_max) {
        r = b.reflectivity;
        break;
      }
    }
  }
  if (ground_.texture > 0.0) {
    const std::int64_t ix = floor_to_int(x * 2.0);
    const std::int64_t iy = floor_to_int(y * 2.0);
    const double u =
        static_cast<double>(hash_cell(ix, iy, ground_.texture_seed) >> 11U) * 0x1.0p-53;
    r *= 1.0 + ground_.texture * (2.0 * u - 1.0);
  }
  return r;
}

// ---- scenario generation ------------------------------------------------------------------
//
// Dimensions and reflectivities are typical values (docs/scenes.md), drawn per object so no
// two scenes look alike. The ego vehicle (not modelled) stands at the origin in lane `ego`.

namespace {

constexpr double kRoadHalfLength = 150.0;  ///< static objects within +-150 m along the road
constexpr double kTrafficHorizon = 30.0;   ///< moving traffic keeps coming for 30 s

double uni(Rng& r, double a, double b) { return a + (b - a) * r.uniform(); }
int uni_int(Rng& r, int a, int b) {  // inclusive
  return std::min(b, a + static_cast<int>(r.uniform() * static_cast<double>(b - a + 1)));
}
bool chance(Rng& r, double p) { return r.uniform() < p; }

Surface solid(double reflectivity, bool ground = false) {
  Surface s;
  s.reflectivity = reflectivity;
  s.ground = ground;
  return s;
}
Surface foliage(double reflectivity, double density_per_m) {
  Surface s;
  s.reflectivity = reflectivity;
  s.leaf_density_per_m = density_per_m;
  return s;
}
Motion moving(double speed, double heading, double stop_s = kInf) {
  Motion m;
  m.vx_m_s = speed * std::cos(heading);
  m.vy_m_s = speed * std::sin(heading);
  m.stop_s = stop_s;
  return m;
}

// A rigid object's pose: parts are given in its own frame (x along its heading) and all
// share its motion, so they move together.
struct Pose {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;
  Motion motion;
};

void part(Scene& s, const Pose& pose, double lx, double ly, double z_min, double z_max,
          double hx, double hy, const Surface& surface) {
  const double c = std::cos(pose.heading);
  const double sn = std::sin(pose.heading);
  Box b;
  b.center = {pose.x + c * lx - sn * ly, pose.y + sn * lx + c * ly, 0.5 * (z_min + z_max)};
  b.half = {hx, hy, 0.5 * (z_max - z_min)};
  b.yaw_rad = pose.heading;
  b.surface = surface;
  b.motion = pose.motion;
  s.add(b);
}

void cylinder(Scene& s, double x, double y, double z_min, double z_max, double radius,
              const Surface& surface, const Motion& motion = {}) {
  Cylinder c;
  c.x = x;
  c.y = y;
  c.z_min = z_min;
  c.z_max = z_max;
  c.radius = radius;
  c.surface = surface;
  c.motion = motion;
  s.add(c);
}

// A car or truck, drawn before it is placed so it can be put by its front or rear.
struct Vehicle {
  bool truck = false;
  double len = 4.5;
  double w = 1.8;
  double h = 1.5;
  double body = 30.0;
  double cab = 30.0;
  double lights = 180.0;
  double plate = 200.0;
};

Vehicle random_vehicle(Rng& r, bool truck) {
  Vehicle v;
  v.truck = truck;
  v.len = truck ? uni(r, 7.0, 12.0) : uni(r, 4.0, 5.0);
  v.w = truck ? 2.5 : uni(r, 1.7, 1.9);
  v.h = truck ? uni(r, 3.2, 3.8) : uni(r, 1.4, 1.6);
  v.body = truck ? uni(r, 20.0, 60.0) : uni(r, 10.0, 60.0);
  v.cab = truck ? uni(r, 10.0, 60.0) : v.body;
  v.lights = uni(r, 150.0, 220.0);
  v.plate = uni(r, 180.0, 255.0);
  return v;
}

// Centred on the pose. Rear lights and licence plates are retro-reflective and stand 1-2 cm
// proud of the body, so they are hit before it.
void add_vehicle(Scene& s, const Vehicle& v, const Pose& pose) {
  const double back = -0.5 * v.len;
  if (v.truck) {
    part(s, pose, -1.1, 0.0, 0.5, v.h, 0.5 * v.len - 1.1, 0.5 * v.w, solid(v.body));
    part(s, pose, 0.5 * v.len - 1.0, 0.0, 0.4, 2.9, 1.0, 0.5 * v.w - 0.05, solid(v.cab));
  } else {
    part(s, pose, 0.0, 0.0, 0.15, 0.95, 0.5 * v.len, 0.5 * v.w, solid(v.body));
    part(s, pose, -0.05 * v.len, 0.0, 0.95, v.h, 0.27 * v.len, 0.5 * v.w - 0.08, solid(v.cab));
    part(s, pose, -back + 0.012, 0.0, 0.42, 0.53, 0.012, 0.26, solid(v.plate));
  }
  for (double side : {-1.0, 1.0}) {
    part(s, pose, back - 0.01, side * (0.5 * v.w - 0.17), 0.75, 0.9, 0.015, 0.13,
         solid(v.lights));
  }
  part(s, pose, back - 0.012, 0.0, 0.42, 0.53, 0.012, 0.26, solid(v.plate));
}

void add_pedestrian(Scene& s, Rng& r, double x, double y, const Motion& motion) {
  cylinder(s, x, y, 0.0, uni(r, 1.6, 1.9), uni(r, 0.2, 0.3), solid(uni(r, 5.0, 20.0)), motion);
}

void add_cyclist(Scene& s, Rng& r, const Pose& pose) {
  part(s, pose, 0.0, 0.0, 0.05, 1.0, 0.85, 0.04, solid(uni(r, 20.0, 40.0)));
  part(s, pose, -0.86, 0.0, 0.65, 0.75, 0.01, 0.04, solid(uni(r, 180.0, 230.0)));
  const double c = std::cos(pose.heading);
  const double sn = std::sin(pose.heading);
  cylinder(s, pose.x - 0.15 * c, pose.y - 0.15 * sn, 0.9, 1.75, 0.22, solid(uni(r, 5.0, 20.0)),
           pose.motion);
}

// A pole, optionally with a sign whose retro-reflective face looks along `facing` (+-1 in x).
void add_pole(Scene& s, Rng& r, double x, double y, bool sign, double facing) {
  const double radius = uni(r, 0.05, 0.12);
  cylinder(s, x, y, 0.0, uni(r, 3.0, 8.0), radius, solid(uni(r, 20.0, 40.0)));
  if (sign) {
    const double half = uni(r, 0.3, 0.45);
    const double zc = uni(r, 2.2, 2.8);
    Pose p;
    p.x = x;
    p.y = y;
    part(s, p, facing * (radius + 0.03), 0.0, zc - half, zc + half, 0.005, half,
         solid(uni(r, 200.0, 255.0)));
    part(s, p, facing * (radius + 0.015), 0.0, zc - half, zc + half, 0.01, half,
         solid(uni(r, 25.0, 40.0)));
  }
}

// reach: room from the trunk to the road, so no crown hangs over a lane (and into the
// ego-lane region a scenario promises to keep free).
void add_tree(Scene& s, Rng& r, double x, double y, double reach) {
  const double trunk_top = uni(r, 2.0, 3.0);
  cylinder(s, x, y, 0.0, trunk_top, uni(r, 0.12, 0.3), solid(uni(r, 15.0, 30.0)));
  Pose p;
  p.x = x;
  p.y = y;
  p.heading = uni(r, 0.0, kPi);
  const double half = std::min(uni(r, 1.0, 2.0), reach / std::sqrt(2.0));
  part(s, p, 0.0, 0.0, trunk_top - 0.3, trunk_top + uni(r, 2.0, 4.0), half, half,
       foliage(uni(r, 35.0, 55.0), uni(r, 0.8, 2.5)));
}

// Linear roadside features in segments, so each piece covers only a few azimuth sectors.
void add_hedge(Scene& s, Rng& r, double x0, double x1, double y_near, double side) {
  const double depth = uni(r, 0.8, 1.5);
  const double h = uni(r, 0.8, 1.8);
  const Surface leaves = foliage(uni(r, 30.0, 50.0), uni(r, 3.0, 6.0));
  Pose p;
  p.y = y_near + side * 0.5 * depth;
  for (double x = x0; x < x1; x += 10.0) {
    p.x = 0.5 * (x + std::min(x + 10.0, x1));
    part(s, p, 0.0, 0.0, 0.0, h, 0.5 * (std::min(x + 10.0, x1) - x), 0.5 * depth, leaves);
  }
}

void add_guard_rail(Scene& s, Rng& r, double y, double side) {
  const Surface steel = solid(uni(r, 30.0, 50.0));
  Pose p;
  p.y = y;
  for (double x = -kRoadHalfLength; x < kRoadHalfLength; x += 8.0) {
    p.x = x + 4.0;
    part(s, p, 0.0, 0.0, 0.45, 0.75, 4.0, 0.03, steel);
  }
  p.y = y + side * 0.1;
  for (double x = -kRoadHalfLength + 2.0; x < kRoadHalfLength; x += 4.0) {
    p.x = x;
    part(s, p, 0.0, 0.0, 0.0, 0.7, 0.05, 0.05, steel);
  }
}

// Delineator posts every 50 m, their reflector facing the traffic that approaches them.
void add_delineators(Scene& s, Rng& r, double y, double facing) {
  const Surface white = solid(uni(r, 60.0, 80.0));
  const Surface reflector = solid(uni(r, 180.0, 230.0));
  const double phase = uni(r, 0.0, 50.0);
  Pose p;
  p.y = y;
  for (double x = -kRoadHalfLength + phase; x < kRoadHalfLength; x += 50.0) {
    p.x = x;
    part(s, p, 0.0, 0.0, 0.0, 1.0, 0.06, 0.06, white);
    part(s, p, facing * 0.065, 0.0, 0.75, 0.93, 0.005, 0.025, reflector);
  }
}

void add_kerb_and_sidewalk(Scene& s, Rng& r, double y_edge, double side, double width) {
  const Surface kerb = solid(uni(r, 30.0, 50.0));
  const Surface paving = solid(uni(r, 15.0, 30.0), true);
  Pose k;
  Pose w;
  k.y = y_edge + side * 0.075;
  w.y = y_edge + side * (0.15 + 0.5 * width);
  for (double x = -kRoadHalfLength; x < kRoadHalfLength; x += 10.0) {
    k.x = w.x = x + 5.0;
    part(s, k, 0.0, 0.0, 0.0, 0.13, 5.0, 0.075, kerb);
    part(s, w, 0.0, 0.0, 0.0, 0.12, 5.0, 0.5 * width, paving);
  }
}

void add_buildings(Scene& s, Rng& r, double y_front, double side) {
  double x = -kRoadHalfLength;
  while (x < kRoadHalfLength) {
    const double len = uni(r, 8.0, 30.0);
    if (!chance(r, 0.25)) {  // else a gap (a side street, a yard)
      Pose p;
      p.x = x + 0.5 * len;
      p.y = y_front + side * (uni(r, 0.0, 1.5) + 5.0);
      part(s, p, 0.0, 0.0, 0.0, uni(r, 6.0, 20.0), 0.5 * len, 5.0, solid(uni(r, 20.0, 50.0)));
    }
    x += len;
  }
}

// Lateral road layout: the ego lane is centred on y = 0, lanes of the ego direction lie to
// the right of the centre line (driving on the right), the opposite lanes to the left.
struct Road {
  double w = 3.5;
  int same = 1;
  int opp = 1;
  int ego = 0;          ///< 0 = rightmost lane of the ego direction
  double median = 0.0;  ///< width between the carriageways (highway)
  double right() const { return -(ego + 0.5) * w; }
  double centre() const { return right() + same * w; }
  double opp_start() const { return centre() + median; }
  double left() const { return opp_start() + opp * w; }
  double same_lane(int i) const { return right() + (i + 0.5) * w; }
  double opp_lane(int j) const { return opp_start() + (j + 0.5) * w; }
};

GroundMark line(double y, double half_width, double reflectivity, double dash = 0.0,
                double period = 1.0, double phase = 0.0) {
  GroundMark m;
  m.y_min = y - half_width;
  m.y_max = y + half_width;
  m.dash_m = dash;
  m.period_m = period;
  m.phase_m = phase;
  m.reflectivity = reflectivity;
  return m;
}

// Asphalt, solid edge lines, dashed lane lines and a dashed (or, on a highway, no) centre
// line. Returns the ground for the roadside builders to extend.
Ground paint_road(Rng& r, const Road& road, bool centre_line, double dash, double period) {
  Ground g;
  g.texture = 0.15;
  g.texture_seed = r.next_u64();
  const double paint = uni(r, 40.0, 70.0);
  const double phase = uni(r, 0.0, period);
  g.marks.push_back(line(road.right() + 0.15, 0.1, paint));
  g.marks.push_back(line(road.left() - 0.15, 0.1, paint));
  for (int i = 1; i < road.same; ++i) {
    g.marks.push_back(line(road.right() + i * road.w, 0.075, paint, dash, period, phase));
  }
  for (int j = 1; j < road.opp; ++j) {
    g.marks.push_back(line(road.opp_start() + j * road.w, 0.075, paint, dash, period, phase));
  }
  if (centre_line) {
    g.marks.push_back(line(road.centre(), 0.075, paint, dash, period, phase));
  } else {
    g.marks.push_back(line(road.centre() - 0.15, 0.1, paint));
    g.marks.push_back(line(road.opp_start() + 0.15, 0.1, paint));
  }
  const double asphalt = uni(r, 8.0, 15.0);
  g.bands.push_back({road.right(), road.centre(), asphalt});
  g.bands.push_back({road.opp_start(), road.left(), asphalt});
  return g;
}

// Rural roadside: gravel shoulders and grass, guard rails or delineators, trees, hedges
// and signs.
void rural_roadside(Scene& s, Ground& g, Rng& r, const Road& road) {
  g.reflectivity = uni(r, 30.0, 50.0);  // grass
  for (double side : {-1.0, 1.0}) {
    const double edge = side < 0.0 ? road.right() : road.left();
    const double shoulder = uni(r, 0.5, 1.5);
    g.bands.push_back({std::min(edge, edge + side * shoulder),
                       std::max(edge, edge + side * shoulder), uni(r, 15.0, 30.0)});
    if (chance(r, 0.4)) {
      add_guard_rail(s, r, edge + side * (shoulder + 0.2), side);
    } else {
      add_delineators(s, r, edge + side * (shoulder + 0.3), side < 0.0 ? -1.0 : 1.0);
    }
    if (chance(r, 0.6)) {
      for (double x = -kRoadHalfLength + uni(r, 0.0, 15.0); x < kRoadHalfLength;
           x += uni(r, 8.0, 20.0)) {
        const double offset = shoulder + uni(r, 3.0, 8.0);
        add_tree(s, r, x, edge + side * offset, offset);
      }
    }
    if (chance(r, 0.3)) {
      const double x0 = uni(r, -kRoadHalfLength, kRoadHalfLength - 40.0);
      add_hedge(s, r, x0, x0 + uni(r, 10.0, 40.0), edge + side * (shoulder + 1.5), side);
    }
    for (int k = uni_int(r, 1, 3); k > 0; --k) {
      add_pole(s, r, uni(r, -100.0, 100.0), edge + side * (shoulder + 0.8), true,
               side < 0.0 ? -1.0 : 1.0);
    }
  }
}

// City roadside: parking strips, kerbs, sidewalks, buildings, lamp posts, signs, trees,
// pedestrians, parked cars; a zebra crossing now and then.
void city_roadside(Scene& s, Ground& g, Rng& r, const Road& road) {
  g.reflectivity = uni(r, 8.0, 15.0);
  for (double side : {-1.0, 1.0}) {
    const double edge = side < 0.0 ? road.right() : road.left();
    const double parking = chance(r, 0.6) ? uni(r, 2.0, 2.3) : 0.0;
    const double kerb = edge + side * parking;
    const double walk = uni(r, 2.0, 4.0);
    add_kerb_and_sidewalk(s, r, kerb, side, walk);
    add_buildings(s, r, kerb + side * (0.15 + walk), side);
    for (double x = -kRoadHalfLength + uni(r, 0.0, 20.0); x < kRoadHalfLength;
         x += uni(r, 20.0, 35.0)) {
      add_pole(s, r, x, kerb + side * 0.5, chance(r, 0.3), side < 0.0 ? -1.0 : 1.0);
    }
    if (chance(r, 0.5)) {
      for (double x = -kRoadHalfLength + uni(r, 0.0, 10.0); x < kRoadHalfLength;
           x += uni(r, 10.0, 20.0)) {
        add_tree(s, r, x, kerb + side * (0.15 + 0.6 * walk), 0.15 + 0.6 * walk);
      }
    }
    for (int k = uni_int(r, 3, 7); k > 0; --k) {
      const double y = kerb + side * (0.15 + uni(r, 0.4, walk - 0.4));
      const double heading = chance(r, 0.5) ? 0.0 : kPi;
      add_pedestrian(s, r, uni(r, -60.0, 60.0), y,
                     chance(r, 0.3) ? Motion{} : moving(uni(r, 0.8, 1.6), heading));
    }
    if (parking > 0.0) {
      for (double x = -kRoadHalfLength; x < kRoadHalfLength; x += uni(r, 5.5, 7.0)) {
        if (chance(r, 0.6)) {
          Pose p;
          p.x = x;
          p.y = edge + side * 0.5 * parking;
          p.heading = side < 0.0 ? 0.0 : kPi;
          add_vehicle(s, random_vehicle(r, false), p);
        }
      }
    }
  }
  if (chance(r, 0.5)) {
    const double x = uni(r, 20.0, 60.0);
    for (double y = road.right() + 0.3; y + 0.5 < road.left(); y += 1.0) {
      GroundMark bar = line(y + 0.25, 0.25, uni(r, 50.0, 70.0));
      bar.x_min = x;
      bar.x_max = x + 4.0;
      g.marks.insert(g.marks.begin(), bar);
    }
  }
}

// Free-flowing traffic in one lane: heading 0 drives towards +x, pi towards -x. Cars are
// placed from the downstream end upstream, so they keep coming for kTrafficHorizon seconds.
void add_flow(Scene& s, Rng& r, double y, double heading, double speed, double gap_min,
              double gap_max) {
  const double dir = std::cos(heading) > 0.0 ? 1.0 : -1.0;
  const double reach = 2.0 * kRoadHalfLength + speed * kTrafficHorizon;
  for (double u = uni(r, 0.0, gap_max); u < reach; u += uni(r, gap_min, gap_max)) {
    const Vehicle v = random_vehicle(r, chance(r, 0.1));
    Pose p;
    p.x = dir * (kRoadHalfLength - u - 0.5 * v.len);
    p.y = y;
    p.heading = heading;
    p.motion = moving(speed * uni(r, 0.9, 1.1), heading);
    add_vehicle(s, v, p);
    u += v.len;
  }
}

// A queue in one lane, bumper to bumper, facing +x, wholly between x_from and x_to. It
// starts at x_from, or at x_to when it must end there (behind the ego vehicle). The first
// vehicle placed is a car.
void add_queue(Scene& s, Rng& r, double y, double x_from, double x_to, double truck_share,
               const Motion& motion, bool from_x_to = false) {
  for (double covered = 0.0;;) {
    const Vehicle v = random_vehicle(r, covered > 0.0 && chance(r, truck_share));
    if (covered + v.len > x_to - x_from) {
      return;
    }
    Pose p;
    p.x = from_x_to ? x_to - covered - 0.5 * v.len : x_from + covered + 0.5 * v.len;
    p.y = y;
    p.motion = motion;
    add_vehicle(s, v, p);
    covered += v.len + uni(r, 1.5, 5.0);
  }
}

Road random_road(Rng& r, int same_lo, int same_hi, int opp_lo, int opp_hi, double w_lo,
                 double w_hi) {
  Road road;
  road.same = uni_int(r, same_lo, same_hi);
  road.opp = uni_int(r, opp_lo, opp_hi);
  road.w = uni(r, w_lo, w_hi);
  road.ego = uni_int(r, 0, road.same - 1);
  return road;
}

ScenarioInfo info_for(const Road& road) {
  ScenarioInfo info;
  info.lanes_same = road.same;
  info.lanes_opposite = road.opp;
  info.lane_width_m = road.w;
  return info;
}

ScenarioInfo empty_road(Scene& s, Rng& r) {
  const Road road = random_road(r, 1, chance(r, 0.25) ? 2 : 1, 1, 1, 3.0, 3.75);
  Ground g = paint_road(r, road, true, uni(r, 3.0, 6.0), uni(r, 12.0, 18.0));
  rural_roadside(s, g, r, road);
  s.set_ground(g);
  return info_for(road);
}

ScenarioInfo traffic_jam(Scene& s, Rng& r) {
  Road road = random_road(r, 2, 3, 2, 3, 3.5, 3.75);
  road.median = uni(r, 2.0, 4.0);
  Ground g = paint_road(r, road, false, 6.0, 18.0);
  g.reflectivity = uni(r, 30.0, 50.0);
  g.bands.push_back({road.right() - 2.5, road.right(), uni(r, 8.0, 15.0)});  // hard shoulder
  g.bands.push_back({road.left(), road.left() + 1.0, uni(r, 8.0, 15.0)});
  add_guard_rail(s, r, road.right() - 2.7, -1.0);
  add_guard_rail(s, r, road.left() + 1.2, 1.0);
  add_guard_rail(s, r, road.centre() + 0.5, 1.0);
  add_guard_rail(s, r, road.opp_start() - 0.5, -1.0);
  for (int i = 0; i < road.same; ++i) {
    const double y = road.same_lane(i) + uni(r, -0.3, 0.3);
    const double truck_share = i == 0 ? 0.5 : 0.15;
    const double speed = uni(r, 0.0, 1.0);
    if (i == road.ego) {
      // The car ahead creeps until its rear reaches 19.5 m; nobody moves up behind us.
      const double rear = uni(r, 8.0, 19.0);
      const double stop = speed > 0.0 ? std::min(uni(r, 1.0, 6.0), (19.5 - rear) / speed) : 0.0;
      add_queue(s, r, y, rear, kRoadHalfLength, truck_share, moving(speed, 0.0, stop));
      add_queue(s, r, y, -kRoadHalfLength, -uni(r, 6.0, 12.0), truck_share, Motion{}, true);
    } else {
      add_queue(s, r, y, -kRoadHalfLength + uni(r, 0.0, 6.0), kRoadHalfLength, truck_share,
                moving(speed, 0.0, uni(r, 1.0, 6.0)));
    }
  }
  for (int j = 0; j < road.opp; ++j) {
    add_flow(s, r, road.opp_lane(j), kPi, uni(r, 20.0, 33.0), 25.0, 80.0);
  }
  s.set_ground(g);
  ScenarioInfo info = info_for(road);
  info.ego_lane_object = true;
  info.ego_lane_until_s = kInf;
  return info;
}

ScenarioInfo inner_city(Scene& s, Rng& r) {
  const Road road = random_road(r, 1, 2, 1, 2, 3.0, 3.5);
  Ground g = paint_road(r, road, true, 3.0, 9.0);
  city_roadside(s, g, r, road);
  ScenarioInfo info = info_for(road);
  if (chance(r, 0.7)) {  // waiting at a traffic light
    const double rear = uni(r, 8.0, 19.0);
    add_queue(s, r, uni(r, -0.3, 0.3), rear, rear + 5.0 + uni(r, 0.0, 40.0), 0.1, Motion{});
    info.ego_lane_object = true;
    info.ego_lane_until_s = kInf;
  }
  for (int i = 0; i < road.same; ++i) {
    if (i != road.ego && chance(r, 0.6)) {
      add_queue(s, r, road.same_lane(i), uni(r, -40.0, 10.0), uni(r, 20.0, 60.0), 0.1,
                Motion{});
    }
  }
  for (int j = 0; j < road.opp; ++j) {
    add_flow(s, r, road.opp_lane(j), kPi, uni(r, 8.0, 14.0), 20.0, 60.0);
  }
  // Cyclists only ride away from the ego vehicle or in the opposite lanes: never into it.
  for (int k = uni_int(r, 0, 3); k > 0; --k) {
    Pose p;
    const bool ahead = chance(r, 0.5);
    p.heading = ahead ? 0.0 : kPi;
    p.x = ahead ? uni(r, 25.0, 100.0) : uni(r, -60.0, 100.0);
    p.y = ahead ? road.right() + 0.8 : road.left() - 0.8;
    p.motion = moving(uni(r, 3.0, 6.0), p.heading);
    add_cyclist(s, r, p);
  }
  s.set_ground(g);
  return info;
}

// Roadside for the single-event scenarios: rural or city at random, nothing in the ego lane.
Road event_base(Scene& s, Ground& g, Rng& r, bool city) {
  const Road road = random_road(r, 1, 2, 1, 2, 3.0, 3.6);
  g = paint_road(r, road, true, city ? 3.0 : 4.5, city ? 9.0 : 15.0);
  if (city) {
    city_roadside(s, g, r, road);
  } else {
    rural_roadside(s, g, r, road);
  }
  return road;
}

ScenarioInfo approaching_car(Scene& s, Rng& r) {
  Ground g;
  const Road road = event_base(s, g, r, chance(r, 0.5));
  // Oncoming in the ego lane, it stops with its front 6-8 m ahead.
  const double front = uni(r, 14.0, 19.0);
  const double speed = uni(r, 1.0, 3.0);
  const double stop_at = uni(r, 6.0, 8.0);
  const Vehicle v = random_vehicle(r, false);
  Pose p;
  p.x = front + 0.5 * v.len;
  p.y = uni(r, -0.3, 0.3);
  p.heading = kPi;
  p.motion = moving(speed, kPi, (front - stop_at) / speed);
  add_vehicle(s, v, p);
  s.set_ground(g);
  ScenarioInfo info = info_for(road);
  info.ego_lane_object = true;
  info.ego_lane_until_s = kInf;
  return info;
}

ScenarioInfo leaving_car(Scene& s, Rng& r) {
  Ground g;
  const Road road = event_base(s, g, r, chance(r, 0.5));
  const double rear = uni(r, 6.0, 10.0);
  const double speed = uni(r, 1.5, 4.0);
  const Vehicle v = random_vehicle(r, false);
  Pose p;
  p.x = rear + 0.5 * v.len;
  p.y = uni(r, -0.3, 0.3);
  p.motion = moving(speed, 0.0);
  add_vehicle(s, v, p);
  s.set_ground(g);
  ScenarioInfo info = info_for(road);
  info.ego_lane_object = true;
  info.ego_lane_until_s = (20.0 - rear) / speed;
  return info;
}

ScenarioInfo crossing_pedestrian(Scene& s, Rng& r) {
  Ground g;
  const Road road = event_base(s, g, r, chance(r, 0.7));
  const double x = uni(r, 8.0, 15.0);
  const double y0 = uni(r, -1.2, -0.3);
  const double speed = uni(r, 1.0, 1.6);
  const double y_stop = road.left() + 1.0;  // safe on the far side
  add_pedestrian(s, r, x, y0, moving(speed, 0.5 * kPi, (y_stop - y0) / speed));
  for (double y = road.right() + 0.3; y + 0.5 < road.left(); y += 1.0) {
    GroundMark bar = line(y + 0.25, 0.25, uni(r, 50.0, 70.0));
    bar.x_min = x - 2.0;
    bar.x_max = x + 2.0;
    g.marks.insert(g.marks.begin(), bar);
  }
  s.set_ground(g);
  ScenarioInfo info = info_for(road);
  info.ego_lane_object = true;
  info.ego_lane_until_s = (1.5 - y0) / speed;
  return info;
}


// A hall or lab: floor, walls, pillars, shelves, tables and people around a sensor on a stand
// 0.4-1.6 m high. The real clear recordings look like this (median range 1-5 m, bright
// returns close by); they are the false alarms a visibility monitor must not raise.
// A static axis-aligned box from its x, y and z extents (rooms and their furniture).
void add_slab(Scene& s, double x0, double x1, double y0, double y1, double z0, double z1,
              double reflectivity) {
  part(s, Pose{}, 0.5 * (x0 + x1), 0.5 * (y0 + y1), z0, z1, 0.5 * (x1 - x0), 0.5 * (y1 - y0),
       solid(reflectivity));
}

// A room's floor: plain, dim to mid grey, lightly textured.
Ground room_floor(Rng& r) {
  Ground g;
  g.reflectivity = uni(r, 8.0, 40.0);
  g.texture = uni(r, 0.0, 0.3);
  g.texture_seed = r.next_u64();
  return g;
}

// The four walls of a room, 0.3 m thick, outside the given inner extents.
void room_walls(Scene& s, double front, double back, double left, double right, double height,
                double reflectivity) {
  add_slab(s, front, front + 0.3, right, left, 0.0, height, reflectivity);
  add_slab(s, back - 0.3, back, right, left, 0.0, height, reflectivity);
  add_slab(s, back, front, left, left + 0.3, 0.0, height, reflectivity);
  add_slab(s, back, front, right - 0.3, right, 0.0, height, reflectivity);
}

ScenarioInfo indoor_hall(Scene& s, Rng& r) {
  Ground g = room_floor(r);
  const double front = uni(r, 6.0, 16.0);
  const double back = -uni(r, 3.0, 15.0);
  const double left = uni(r, 2.0, 10.0);
  const double right = -uni(r, 2.0, 10.0);
  const double height = uni(r, 2.6, 6.0);
  const double wall = uni(r, 15.0, 80.0);
  room_walls(s, front, back, left, right, height, wall);
  if (chance(r, 0.5)) {
    add_slab(s, back, front, right, left, height, height + 0.2, uni(r, 20.0, 80.0));  // ceiling
  }
  // Furniture and equipment, some of it within a metre or two of the sensor.
  for (int k = uni_int(r, 4, 14); k > 0; --k) {
    const double x = uni(r, back + 0.5, front - 0.5);
    const double y = uni(r, right + 0.5, left - 0.5);
    const double hx = uni(r, 0.15, 1.0);
    const double hy = uni(r, 0.15, 1.0);
    if (std::fabs(x) < hx + 0.3 && std::fabs(y) < hy + 0.3) continue;  // keep the stand free
    const double top = uni(r, 0.3, 2.2);
    const double z0 = chance(r, 0.4) ? top - uni(r, 0.03, 0.1) : 0.0;  // a table top
    const double refl = chance(r, 0.1) ? uni(r, 150.0, 255.0) : uni(r, 5.0, 90.0);
    add_slab(s, x - hx, x + hx, y - hy, y + hy, z0, top, refl);
  }
  for (int k = uni_int(r, 0, 4); k > 0; --k) {
    cylinder(s, uni(r, back + 0.5, front - 0.5), chance(r, 0.5) ? left - 0.4 : right + 0.4,
             0.0, height, uni(r, 0.15, 0.4), solid(uni(r, 20.0, 70.0)));
  }
  for (int k = uni_int(r, 0, 3); k > 0; --k) {
    const double x = uni(r, 1.0, front - 0.5);
    add_pedestrian(s, r, x, uni(r, right + 0.5, left - 0.5),
                   moving(uni(r, 0.0, 1.2), uni(r, 0.0, 2.0 * kPi), uni(r, 0.5, 3.0)));
  }
  s.set_ground(g);
  ScenarioInfo info;
  info.lanes_same = 1;
  info.lane_width_m = std::min(3.0, left - right);
  info.mount_height_m = uni(r, 0.4, 1.6);  // no promise: furniture may hide the front wall
  return info;
}

// A sensor on a lab bench or a test stand facing equipment 1 to 4 m ahead, in a small room:
// most of the ROI returns lie within a few metres in clear air, as on the real bench
// recordings, and some of what is close is dark enough to drop firings.
ScenarioInfo bench(Scene& s, Rng& r) {
  Ground g = room_floor(r);
  const double mount = uni(r, 0.7, 1.5);
  const double front = uni(r, 3.0, 12.0);
  const double back = -uni(r, 2.0, 8.0);
  const double left = uni(r, 1.5, 6.0);
  const double right = -uni(r, 1.5, 6.0);
  const double height = uni(r, 2.4, 4.0);
  const double wall = uni(r, 10.0, 80.0);
  room_walls(s, front, back, left, right, height, wall);
  add_slab(s, back, front, right, left, height, height + 0.2, uni(r, 20.0, 80.0));  // ceiling
  // The bench top, below the sensor and reaching ahead of it.
  const double top = mount - uni(r, 0.1, 0.4);
  // One draw per statement: the order of arguments' evaluation is unspecified.
  const double bench_back = -uni(r, 0.3, 1.0);
  const double bench_front = uni(r, 0.3, 1.5);
  const double bench_right = -uni(r, 0.3, 1.0);
  const double bench_left = uni(r, 0.3, 1.0);
  add_slab(s, bench_back, bench_front, bench_right, bench_left, top - 0.04, top,
           uni(r, 10.0, 70.0));
  // Equipment ahead, across the sensor's height; dark (2..12) one time in three.
  for (int k = uni_int(r, 1, 3); k > 0; --k) {
    const double x = uni(r, 1.2, 4.0);
    const double hx = uni(r, 0.1, 0.5);
    const double y = uni(r, -1.2, 1.2);
    const double hy = uni(r, 0.2, 1.0);
    const double refl = chance(r, 0.33) ? uni(r, 2.0, 12.0) : uni(r, 10.0, 90.0);
    const double bottom = chance(r, 0.5) ? 0.0 : top;  // on the floor or on the bench
    add_slab(s, x - hx, x + hx, y - hy, y + hy, bottom, mount + uni(r, -0.2, 1.2), refl);
  }
  for (int k = uni_int(r, 0, 4); k > 0; --k) {  // shelves and boxes around the room
    const double x = uni(r, back + 0.5, front - 0.5);
    const double y = chance(r, 0.5) ? left - uni(r, 0.2, 0.8) : right + uni(r, 0.2, 0.8);
    const double shelf_top = uni(r, 0.5, 2.2);
    add_slab(s, x - 0.3, x + 0.3, y - 0.2, y + 0.2, 0.0, shelf_top, uni(r, 5.0, 90.0));
  }
  if (chance(r, 0.3)) {
    add_pedestrian(s, r, uni(r, 1.0, front - 0.5), uni(r, right + 0.5, left - 0.5),
                   moving(uni(r, 0.0, 1.0), uni(r, 0.0, 2.0 * kPi), uni(r, 0.5, 3.0)));
  }
  s.set_ground(g);
  ScenarioInfo info;
  info.lanes_same = 1;
  info.lane_width_m = std::min(3.0, left - right);
  info.mount_height_m = mount;
  return info;
}

// A road scene seen from the roof of the ego vehicle: the roof, a rack and a light bar in
// front of the sensor return within 1-2 m on every revolution, as mounts do on real cars.
ScenarioInfo roof_mount(Scene& s, Rng& r) {
  Ground g;
  const Road road = event_base(s, g, r, chance(r, 0.5));
  const double sensor = uni(r, 1.75, 2.2);
  const double roof = sensor - uni(r, 0.12, 0.4);
  const double paint = uni(r, 10.0, 80.0);
  Pose ego;
  part(s, ego, -0.8, 0.0, 0.2, roof, uni(r, 1.2, 1.6), uni(r, 0.8, 0.95), solid(paint));
  // The hood, lower and further forward.
  part(s, ego, 1.6, 0.0, 0.2, roof - uni(r, 0.5, 0.7), 1.0, 0.85, solid(paint));
  if (chance(r, 0.6)) {  // roof rack bars across the roof
    for (double x = -0.4; x < 0.5; x += uni(r, 0.3, 0.6)) {
      part(s, ego, x, 0.0, roof, roof + uni(r, 0.04, 0.08), 0.02, 0.6, solid(uni(r, 5.0, 40.0)));
    }
  }
  // The VLP-16 looks no lower than 15 degrees down, so what it sees of its own vehicle
  // stands near the sensor's height: the bracket ahead of it, a light bar, a second sensor.
  // A post hides a few degrees of azimuth; a bar below the sensor only the lowest beams.
  part(s, ego, uni(r, 0.5, 1.2), uni(r, -0.5, 0.5), roof, sensor + uni(r, -0.1, 0.1),
       uni(r, 0.03, 0.08), uni(r, 0.03, 0.12), solid(uni(r, 10.0, 90.0)));
  if (chance(r, 0.5)) {
    part(s, ego, uni(r, 0.6, 1.2), 0.0, roof, sensor - uni(r, 0.1, 0.2), 0.04,
         uni(r, 0.4, 0.8), solid(uni(r, 30.0, 220.0)));
  }
  s.set_ground(g);
  ScenarioInfo info = info_for(road);
  info.mount_height_m = sensor;
  return info;
}

}  // namespace

Scene Scene::generate(ScenarioType type, std::uint64_t seed) {
  // Stream ids far above any firing index, one per type: the same seed gives unrelated
  // scenes for different types.
  Rng r(seed, 0x5CE4E00000000000ULL + static_cast<std::uint64_t>(type));
  Scene s;
  ScenarioInfo info;
  switch (type) {
    case ScenarioType::empty_road: info = empty_road(s, r); break;
    case ScenarioType::traffic_jam: info = traffic_jam(s, r); break;
    case ScenarioType::inner_city: info = inner_city(s, r); break;
    case ScenarioType::approaching_car: info = approaching_car(s, r); break;
    case ScenarioType::leaving_car: info = leaving_car(s, r); break;
    case ScenarioType::crossing_pedestrian: info = crossing_pedestrian(s, r); break;
    case ScenarioType::indoor_hall: info = indoor_hall(s, r); break;
    case ScenarioType::roof_mount: info = roof_mount(s, r); break;
    case ScenarioType::bench: info = bench(s, r); break;
  }
  info.type = type;
  info.seed = seed;
  s.info_ = info;
  return s;
}

}  // namespace lidarwx::sim
