// lidarwxd configuration: a TOML file (docs/lidarwxd.example.toml, docs/daemon.md) whose
// values the command line overrides. Every value is range-checked here; a bad one gives a
// one-line error naming the file (or "command line") and the key.
#pragma once

#include <cstdint>
#include <string>
#include <vector>
#include <string_view>

#include "lidarwx/cyclic_task.hpp"

namespace lidarwx::daemon {

inline constexpr std::size_t kMaxCandumpLogs = 4;

struct DaemonConfig {
  // [input]
  std::string udp_address = "0.0.0.0";
  std::uint16_t udp_port = 2368;
  std::string sensor_address;           ///< empty: any sender
  std::string return_mode = "dual";     ///< dual | strongest: picks the shipped model
  std::int64_t receive_buffer_bytes = 1 << 20;
  // [model]
  std::string model_file;               ///< empty: the shipped model for return_mode
  // [can]
  std::string can_interface;            ///< empty: no SocketCAN output
  /// candump logs, each getting every frame ("-": standard output); empty: none.
  std::vector<std::string> candump_logs;
  std::int64_t status_id = 0x5A0;
  std::int64_t diagnostics_id = 0x5A1;
  std::int64_t status_data_id = 0x05A0;
  std::int64_t diagnostics_data_id = 0x05A1;
  std::int64_t quantities_id = 0x5A2;       ///< the intervals of the status (docs/can.md)
  std::int64_t quantities_data_id = 0x05A2;
  std::int64_t cycle_ms = 100;          ///< status and diagnostics cycle
  /// Status in the step that ends a frame (at most every half cycle); the timer stands in
  /// after 1.5 cycles without a frame. false: a pure cyclic schedule.
  bool frame_sync = true;
  /// Reorder window in packets (PipelineConfig::reorder_depth), 0..kMaxReorderDepth.
  std::int64_t reorder_depth = 2;
  // [tracker]
  std::int64_t timeout_ms = 500;        ///< sensor time-out
  /// Whole revolutions with at most this packet loss and uncovered azimuth are evidence
  /// (StatusTrackerConfig::evidence_max_loss_permille), 0..999.
  std::int64_t evidence_max_loss_permille = 20;
  // [executive]
  std::int64_t step_ms = 10;            ///< executive period (CyclicTask::step)
  std::int64_t fifo_priority = 0;       ///< 0: normal scheduling
  bool mlock = false;
  /// false: the socket is drained once per step (one recvmmsg for the ~15 datagrams of a
  /// 10 ms step); true: the step also runs as soon as a datagram arrives, one wake-up per
  /// datagram (up to one step less latency, about twice the CPU; docs/daemon.md).
  bool wake_on_packet = false;
  // [daemon]
  double max_runtime_s = 0;             ///< 0: until SIGINT / SIGTERM
  bool quiet = false;
};

/// Reads `path` into *config (keys absent from the file keep their values). False with
/// *error = "PATH: KEY: reason" (or "PATH: parse error") on failure.
bool load_config_file(const std::string& path, DaemonConfig* config, std::string* error);

/// The same for TOML text already in memory; `origin` names it in errors (the fuzz target).
bool load_config_text(std::string_view text, const std::string& origin, DaemonConfig* config,
                      std::string* error);

/// Splits "ADDR:PORT" / "[V6]:PORT". False when malformed or the port is out of 1..65535
/// (0 allowed: the kernel picks one).
bool parse_address_port(const std::string& text, std::string* address, std::uint16_t* port);

/// Range checks of the merged configuration; *error = "KEY: reason" (the caller adds where
/// the value came from).
bool validate_config(const DaemonConfig& config, std::string* error);

/// The task configuration the daemon runs (valid when validate_config() is true).
CyclicTaskConfig task_config(const DaemonConfig& config);

}  // namespace lidarwx::daemon
