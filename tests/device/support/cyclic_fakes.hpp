// In-memory PacketSource and CanSink for the cyclic task tests, and a one-feature weather
// model whose decision is known from the scene: ROI returns nearer than 10 m -> fog,
// farther -> clear.
#pragma once

#include <cstdint>
#include <vector>

#include "lidarwx/cyclic_io.hpp"
#include "lidarwx/weather_model.hpp"
#include "support/packet_builder.hpp"

namespace lidarwx::test {

/// Receive time of packet i of a 600 rpm single-return stream: 12 blocks of 110.592 us.
MonotonicUs packet_receive_time(MonotonicUs start, std::uint64_t index);

/// A VLP-16 that keeps rotating; packets become pollable at their receive time. Scene,
/// packet loss and outages can change at any time; lost packets still advance the stream.
class SimulatedSensor final : public PacketSource {
 public:
  explicit SimulatedSensor(MonotonicUs start, const StreamSpec& spec = StreamSpec{});
  void set_now(MonotonicUs now) { now_ = now; }
  std::uint16_t distance_raw = 7500;  ///< 15 m: clear for one_feature_model()
  std::uint32_t drop_every = 0;       ///< drop packet n when n % drop_every == 0 (0: none)
  MonotonicUs outage_from = INT64_MAX;  ///< packets in [outage_from, outage_until) are lost
  MonotonicUs outage_until = INT64_MAX;
  std::uint64_t sent() const { return sent_; }
  MonotonicUs last_receive_time() const { return last_receive_; }

  bool poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
            MonotonicUs& receive_time_us) override;

 private:
  StreamSpec spec_;
  PacketStream stream_;
  MonotonicUs start_;
  MonotonicUs now_ = 0;
  std::uint64_t index_ = 0;
  std::uint64_t sent_ = 0;
  MonotonicUs last_receive_ = 0;
};

/// Serves prepared packets, each at its receive time (no allocation while polling).
class VectorSource final : public PacketSource {
 public:
  VectorSource(const std::vector<Packet>* packets, const std::vector<MonotonicUs>* times)
      : packets_(packets), times_(times) {}
  void set_now(MonotonicUs now) { now_ = now; }
  std::size_t consumed() const { return next_; }
  bool poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
            MonotonicUs& receive_time_us) override;

 private:
  const std::vector<Packet>* packets_;
  const std::vector<MonotonicUs>* times_;
  std::size_t next_ = 0;
  MonotonicUs now_ = 0;
};

struct SentFrame {
  MonotonicUs time = 0;
  CanFrame frame{};
};

/// Records queued frames; answers with a scripted result while the script lasts.
class RecordingSink final : public CanSink {
 public:
  void set_now(MonotonicUs now) { now_ = now; }
  std::vector<CanSendResult> script;  ///< consumed from the front, then always queued
  std::vector<SentFrame> queued;      ///< frames accepted
  std::vector<SentFrame> attempts;    ///< every send() call
  CanSendResult send(const CanFrame& frame) override;

 private:
  MonotonicUs now_ = 0;
  std::size_t script_pos_ = 0;
};

/// Counts frames without storing them (no allocation).
class CountingSink final : public CanSink {
 public:
  std::uint32_t frames = 0;
  CanSendResult send(const CanFrame&) override {
    ++frames;
    return CanSendResult::queued;
  }
};

/// Clear when mean_r_echo1 > 10 m, fog below; fog MOR from a constant head (60 m).
/// "Trained" for ModelIdentity{}: VLP-16, strongest, default ROI and counting.
ModelImage one_feature_model();

}  // namespace lidarwx::test
