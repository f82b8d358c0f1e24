// Procedural road scenes and a ray caster over them (docs/scenes.md). A scene is a ground
// plane with painted zones plus boxes and vertical cylinders; every primitive moves at a
// constant velocity, so the scene can be evaluated at any time t. World frame: REP-103 on
// the ground below the sensor (x forward along the road, y left, z up, ground at z = 0).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "lidarwx/sim/firing.hpp"
#include "lidarwx/sim/rng.hpp"

namespace lidarwx::sim {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// The road scenarios of the paper's road data.
enum class ScenarioType : std::uint8_t {
  empty_road = 0,
  traffic_jam,
  inner_city,
  approaching_car,
  leaving_car,
  crossing_pedestrian,
  /// Clear-weather clutter the classifier must not call fog or rain (docs/scenes.md):
  /// a sensor on a bench or stand in a hall, with furniture and people close by.
  indoor_hall,
  /// A road seen from a roof mount whose roof, rack and light bar return within 1-2 m.
  roof_mount,
  /// A sensor on a lab bench facing equipment 1 to 4 m ahead in a small room, like the real
  /// bench recordings: most ROI returns within a few metres (not in weather_v1's training).
  bench,
};

inline constexpr std::array<ScenarioType, 9> kScenarioTypes = {
    ScenarioType::empty_road,      ScenarioType::traffic_jam, ScenarioType::inner_city,
    ScenarioType::approaching_car, ScenarioType::leaving_car, ScenarioType::crossing_pedestrian,
    ScenarioType::indoor_hall,     ScenarioType::roof_mount,  ScenarioType::bench};

const char* to_string(ScenarioType type);
/// False (and *type untouched) for an unknown name.
bool parse_scenario(const std::string& name, ScenarioType* type);
bool is_scenario(const std::string& name);
/// "empty_road, traffic_jam, ...", for error messages.
std::string scenario_names();

/// How a surface returns the laser.
struct Surface {
  /// Calibrated reflectivity on the VLP-16 byte scale: 0..100 diffuse (reported as
  /// reflectivity * cos(incidence)), 101..255 retro-reflective (no angle dependence).
  double reflectivity = 20.0;
  bool ground = false;  ///< road or ground surface (sets SimEcho::ground)
  /// Vegetation: mean leaf encounters per metre of path inside the volume; each encounter
  /// returns part of the beam and passes the rest. 0 = an opaque solid.
  double leaf_density_per_m = 0.0;
};

/// Constant velocity in the ground plane from t = 0 until stop_s, at rest afterwards
/// (so an approaching car can stop instead of driving through the sensor).
struct Motion {
  double vx_m_s = 0.0;
  double vy_m_s = 0.0;
  double stop_s = std::numeric_limits<double>::infinity();
};

/// A box turned by yaw about z (counter-clockwise from +x); centre given at t = 0.
struct Box {
  Vec3 center;
  Vec3 half;  ///< half extents along the box's own axes
  double yaw_rad = 0.0;
  Surface surface;
  Motion motion;
};

/// A vertical cylinder (pedestrian, pole, tree trunk); axis given at t = 0.
struct Cylinder {
  double x = 0.0;
  double y = 0.0;
  double z_min = 0.0;
  double z_max = 1.0;
  double radius = 0.25;
  Surface surface;
  Motion motion;
};

/// A painted rectangle on the ground (lane line, zebra bar). Dashed along x when
/// dash_m > 0: painted where (x - phase_m) modulo period_m < dash_m.
struct GroundMark {
  double x_min = -std::numeric_limits<double>::infinity();
  double x_max = std::numeric_limits<double>::infinity();
  double y_min = 0.0;
  double y_max = 0.0;
  double dash_m = 0.0;
  double period_m = 1.0;
  double phase_m = 0.0;
  double reflectivity = 55.0;
};

/// A strip of ground surface along the road (asphalt, shoulder, grass).
struct GroundBand {
  double y_min = 0.0;
  double y_max = 0.0;
  double reflectivity = 12.0;
};

/// The plane z = 0. Marks are painted over bands; the first matching band or mark wins.
struct Ground {
  bool present = true;
  double reflectivity = 12.0;  ///< outside every band
  /// Relative reflectivity variation per 0.5 m cell (0 = uniform): real asphalt is not
  /// uniform, and the intensity variance is one of the paper's features.
  double texture = 0.0;
  std::uint64_t texture_seed = 0;
  std::vector<GroundBand> bands;
  std::vector<GroundMark> marks;
};

/// What a generated scenario promises about the paper's near ego-lane region
/// (5 <= x <= 20 m, |y| < 1.5 m around the sensor).
struct ScenarioInfo {
  ScenarioType type = ScenarioType::empty_road;
  std::uint64_t seed = 0;
  int lanes_same = 1;      ///< lanes in the ego direction (the ego lane is centred on y = 0)
  int lanes_opposite = 0;
  double lane_width_m = 3.5;
  /// An opaque object has surface inside the region for scene times [from, until].
  bool ego_lane_object = false;
  double ego_lane_from_s = 0.0;
  double ego_lane_until_s = 0.0;
  /// Sensor height above the ground the scenario was built for (SceneSource uses it).
  double mount_height_m = 1.8;
};

/// A ray's echoes, nearest first. Kept below kMaxEchoesPerFiring so the weather model can
/// still add fog and rain echoes to the firing.
inline constexpr std::size_t kMaxRayEchoes = 4;
struct RayEchoes {
  std::array<SimEcho, kMaxRayEchoes> echoes{};
  std::uint8_t count = 0;
};

class Scene {
 public:
  /// Nothing beyond this range is reported (the sensor reports at most 131 m).
  static constexpr double kMaxRange_m = 200.0;
  /// Ray origins may lie this far (horizontally) from the viewpoint given to prepare():
  /// the laser origins of a tilted sensor are a few millimetres off its axis.
  static constexpr double kViewTolerance_m = 0.05;
  static constexpr std::size_t kBuckets = 360;  ///< 1-degree azimuth sectors

  /// A reproducible scenario: the same (type, seed) gives the same scene bit for bit.
  static Scene generate(ScenarioType type, std::uint64_t seed);

  void set_ground(const Ground& ground);
  /// Adding a primitive drops the azimuth index: call prepare() again.
  void add(const Box& box);
  void add(const Cylinder& cylinder);

  /// Builds the azimuth-sector index for rays from (view_x, view_y) at times in
  /// [t_begin, t_end]: each primitive goes into every 1-degree sector its footprint
  /// sweeps in that window, each sector sorted nearest first. Time: O(entries log entries)
  /// (about 0.1 ms for 1300 primitives). Rays at other times are still correct, only
  /// slower (every primitive is tested).
  void prepare(double view_x, double view_y, double t_begin, double t_end);

  /// Echoes along the ray from origin in unit direction dir at scene time t, nearest
  /// first: vegetation may add partial echoes before the first opaque surface (ground
  /// plane, box or cylinder), which ends the ray. rng is drawn from only when the ray
  /// crosses vegetation. The result does not depend on whether an index is used.
  /// Time: O(primitives in the ray's sector nearer than the hit). Memory: none.
  void cast(const Vec3& origin, const Vec3& dir, double t, Rng& rng, RayEchoes& out) const;

  /// Reflectivity of the ground at (x, y), before the incidence-angle factor.
  double ground_reflectivity(double x, double y) const;

  const ScenarioInfo& info() const { return info_; }
  std::size_t primitive_count() const { return primitives_.size(); }
  /// Index entries per sector on average (a measure of the cull's effect).
  double mean_candidates() const;

 private:
  /// aabb: a box turned by a multiple of 90 degrees (most are), tested without rotation.
  enum class Shape : std::uint8_t { aabb, box, cylinder };
  struct Primitive {
    Shape shape = Shape::box;
    double x = 0.0, y = 0.0, z = 0.0;     ///< centre at t = 0
    double hx = 0.0, hy = 0.0, hz = 0.0;  ///< half extents (cylinder: hx = radius)
    double cos_yaw = 1.0, sin_yaw = 0.0;
    Surface surface;
    Motion motion;
  };
  /// A primitive in a sector list, with a lower bound of its horizontal distance from any
  /// ray origin: lists are sorted by it, so a ray stops looking once nothing can be nearer.
  /// Its height range rejects rays that pass above or below it without a full test.
  struct Candidate {
    std::uint32_t index = 0;
    double near_m = 0.0;
    double z_min = 0.0;
    double z_max = 0.0;
    /// Lowest z_min and highest z_max of this and every later candidate in its list: a ray
    /// already above (below) all of them, and rising (falling), stops looking. Unbounded
    /// in the list without an index.
    double rest_z_min = -std::numeric_limits<double>::infinity();
    double rest_z_max = std::numeric_limits<double>::infinity();
  };
  struct Hit {
    double t_in = 0.0;
    double t_out = 0.0;
    double cos_incidence = 0.0;
  };

  /// A ray and its reciprocal direction (0 where the ray is parallel to an axis).
  struct Ray {
    Vec3 o;
    Vec3 d;
    Vec3 inv;
  };

  static void position(const Primitive& p, double t, double* x, double* y);
  [[gnu::always_inline]] static bool intersect(const Primitive& p, const Ray& ray, double t, Hit* hit);
  /// First and last sector (last - first + 1 >= kBuckets: all) the primitive sweeps, and
  /// its Candidate::near_m.
  static void sectors(const Primitive& p, double view_x, double view_y, double t0, double t1,
                      long* first, long* last, double* near_m);

  /// A primitive's last sectors() result and the inputs it depends on (viewpoint and the
  /// positions at both ends of the window): a primitive at rest keeps them from one
  /// prepare() to the next, so only moving ones are recomputed.
  struct SectorMemo {
    std::array<double, 6> key{};
    long first = 0;
    long last = -1;
    double near_m = 0.0;
    bool valid = false;
  };

  /// Which marks can cover each strip of y: bit j of a cell is set when mark j's y range
  /// reaches into the cell or a neighbour, so a query tests only those marks, in order.
  /// Empty: marks are tested one by one (more than 64, or unbounded in y).
  struct MarkIndex {
    double y0 = 0.0;
    double y1 = 0.0;
    double cells_per_m = 4.0;
    std::vector<std::uint64_t> cells;
  };

  Ground ground_;
  MarkIndex mark_index_;
  std::vector<Primitive> primitives_;
  std::vector<SectorMemo> sector_memo_;
  std::vector<Candidate> all_;               ///< every primitive: the list without an index
  std::vector<std::uint32_t> bucket_start_;  ///< kBuckets + 1 offsets into bucket_items_
  std::vector<Candidate> bucket_items_;
  double index_begin_s_ = 0.0;
  double index_end_s_ = -1.0;  ///< end before begin: no index
  ScenarioInfo info_;
};

}  // namespace lidarwx::sim
