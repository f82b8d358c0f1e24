// Fixed-capacity point storage. Algorithms take the capacity-erased PointBufferBase;
// PointBuffer<N> owns the storage. A push on a full buffer is refused and counted,
// never silently dropped.
//
// Time: every operation O(1). Memory: N * sizeof(Point) inside the object, no heap.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lidarwx/fixed_point.hpp"
#include "lidarwx/point.hpp"
#include "lidarwx/status.hpp"

namespace lidarwx {

class PointBufferBase {
 public:
  PointBufferBase(const PointBufferBase&) = delete;             // device-code-ok: deleted function
  PointBufferBase& operator=(const PointBufferBase&) = delete;  // device-code-ok: deleted function

  /// Appends a point. Returns Status::buffer_full (and counts it) when no room is left.
  Status push(const Point& point) {
    if (size_ == capacity_) {
      count_up(refused_);
      return Status::buffer_full;
    }
    storage_[size_++] = point;
    return Status::ok;
  }

  void clear() { size_ = 0; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == capacity_; }
  /// Number of pushes refused since construction (saturating).
  std::uint32_t refused() const { return refused_; }

  const Point& operator[](std::size_t index) const { return storage_[index]; }
  Point& operator[](std::size_t index) { return storage_[index]; }
  const Point* begin() const { return storage_; }
  const Point* end() const { return storage_ + size_; }

 protected:
  PointBufferBase(Point* storage, std::size_t capacity) : storage_(storage), capacity_(capacity) {}
  ~PointBufferBase() = default;

 private:
  Point* storage_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  std::uint32_t refused_ = 0;
};

namespace detail {
template <std::size_t Capacity>
struct PointStorage {
  std::array<Point, Capacity> points{};
};
}  // namespace detail

// The storage is a base listed before PointBufferBase, so it is fully built before
// the capacity-erased base records its address.
template <std::size_t Capacity>
class PointBuffer final : private detail::PointStorage<Capacity>, public PointBufferBase {
  static_assert(Capacity > 0, "a point buffer needs room for at least one point");

 public:
  PointBuffer() : PointBufferBase(this->points.data(), Capacity) {}
};

}  // namespace lidarwx
