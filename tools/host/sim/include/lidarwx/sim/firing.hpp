// The simulator's unit of work: one laser firing and the echoes it receives. Recorded
// packets are decoded into firings, scenes are ray-cast into firings, weather changes the
// echoes of a firing, and the packet writer encodes firings back into VLP-16 packets.
#pragma once

#include <array>
#include <cstdint>

namespace lidarwx::sim {

enum class EchoSource : std::uint8_t {
  target = 0,  ///< a hard surface (recorded or ray-cast)
  fog,         ///< backscatter from fog droplets
  rain,        ///< a rain drop near the sensor
};

struct SimEcho {
  double range_m = 0.0;
  /// What the sensor reports as intensity: calibrated reflectivity on the VLP-16 byte scale
  /// (0..100 diffuse, 101..255 retro-reflective), *after* any path attenuation. The received
  /// power of the echo is proportional to intensity / range^2.
  double intensity = 0.0;
  EchoSource source = EchoSource::target;
  /// Ground or road surface (wet-surface rule in rain); known for ray-cast scenes only.
  bool ground = false;
};

/// An echo from a scene target (not fog or rain).
inline SimEcho target_echo(double range_m, double intensity, bool ground = false) {
  return SimEcho{range_m, intensity, EchoSource::target, ground};
}

inline constexpr std::size_t kMaxEchoesPerFiring = 8;

struct Firing {
  std::uint8_t laser = 0;        ///< channel in packet order, 0..15
  double elevation_deg = 0.0;
  double azimuth_deg = 0.0;      ///< Velodyne azimuth of this firing (clockwise from +x)
  std::array<SimEcho, kMaxEchoesPerFiring> echoes{};
  std::uint8_t count = 0;        ///< echoes in use, any order

  /// Adds an echo; returns false (and drops it) when the firing is full.
  bool add(const SimEcho& e) {
    if (count >= kMaxEchoesPerFiring) {
      return false;
    }
    echoes[count++] = e;
    return true;
  }
};

/// One azimuth group: the 32 firings of one block (two sequences of 16 lasers), with the
/// group's azimuth and time. Both recorded and generated streams are sequences of groups.
struct FiringGroup {
  std::uint16_t azimuth_cdeg = 0;
  std::uint16_t step_cdeg = 0;   ///< azimuth step to the next group, for interpolation
  double time_s = 0.0;           ///< time of the group's first firing (host clock, s)
  std::uint32_t timestamp_us = 0;  ///< sensor top-of-hour stamp of the first firing
  std::array<Firing, 32> firings{};
};

}  // namespace lidarwx::sim
