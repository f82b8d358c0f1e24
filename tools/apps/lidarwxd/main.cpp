// lidarwxd: the weather function as a Linux daemon. VLP-16 UDP packets in, the weather
// status and diagnostics frames out on SocketCAN and/or a candump log, driven by the
// cyclic executive (docs/daemon.md).
#include <CLI/CLI.hpp>

#include <signal.h>
#include <sys/socket.h>

#include <cinttypes>
#include <cstring>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "config.hpp"
#include "lidarwx/cyclic_task.hpp"
#include "lidarwx/linux/candump_log_sink.hpp"
#include "lidarwx/linux/clock.hpp"
#include "lidarwx/linux/cyclic_executive.hpp"
#include "lidarwx/linux/model_file.hpp"
#include "lidarwx/linux/socketcan_sink.hpp"
#include "lidarwx/linux/udp_packet_source.hpp"
#include "lidarwx/models/vlp16_dual.hpp"
#include "lidarwx/models/vlp16_strongest.hpp"

namespace {

using namespace lidarwx;
using lidarwx::daemon::DaemonConfig;

/// Steps one wake-up may add when a step used its whole datagram budget (draining mode):
/// 16 x the budget covers a burst at ten times the dual-return rate with room to spare.
constexpr int kMaxExtraStepsPerWakeup = 16;

const char* shown(const host::CandumpLogSink& log) {
  return log.path() == "-" ? "(stdout)" : log.path().c_str();
}

/// SocketCAN first; then every log. A log records each frame the bus did not refuse as busy
/// (a busy frame is retried by the task and logged once, when queued), also while the bus
/// is failing: one output that fails never stops the others.
class FanoutSink final : public CanSink {
 public:
  FanoutSink(host::SocketCanSink* can, std::vector<host::CandumpLogSink*> logs)
      : can_(can), logs_(std::move(logs)) {}
  CanSendResult send(const CanFrame& frame) override {
    const CanSendResult bus = can_ != nullptr ? can_->send(frame) : CanSendResult::failed;
    if (bus == CanSendResult::busy) {
      return bus;
    }
    bool logged = false;
    for (host::CandumpLogSink* log : logs_) {
      logged = log->send(frame) == CanSendResult::queued || logged;
    }
    if (can_ != nullptr) {
      return bus;  // the task's send counters are the bus's
    }
    return logged ? CanSendResult::queued : CanSendResult::failed;
  }

 private:
  host::SocketCanSink* can_;
  std::vector<host::CandumpLogSink*> logs_;
};

/// One stderr line when an output starts failing and one when it works again (not one per
/// frame); the fault bits for diagnostics page 5 (OutputFaults).
class OutputWatch {
 public:
  OutputWatch(host::SocketCanSink* can, std::vector<host::CandumpLogSink*> logs)
      : can_(can), logs_(std::move(logs)), log_failing_(logs_.size(), false) {}

  std::uint8_t update() {
    std::uint8_t mask = 0;
    if (can_ != nullptr) {
      const bool failing = can_->failing();
      if (failing != can_failing_) {
        const int e = can_->counters().last_errno;
        if (failing) {
          std::fprintf(stderr,
                       "lidarwxd: can %s: output failing (%s); the other outputs go on; "
                       "diagnostics OutputFaults bit 0 set while it lasts\n",
                       can_->interface().c_str(),
                       can_->bus_off_now() ? "bus off" : std::strerror(e));
        } else {
          std::fprintf(stderr, "lidarwxd: can %s: output working again\n",
                       can_->interface().c_str());
        }
        can_failing_ = failing;
      }
      mask = static_cast<std::uint8_t>(mask | (failing ? kOutputFaultCan : 0U));
    }
    for (std::size_t i = 0; i < logs_.size(); ++i) {
      const host::CandumpLogSink& log = *logs_[i];
      if (log.failing() != log_failing_[i]) {
        if (log.failing()) {
          std::fprintf(stderr,
                       "lidarwxd: candump log %s: write failed (%s); the other outputs go on; "
                       "diagnostics OutputFaults bit 1 set while it lasts\n",
                       shown(log), std::strerror(log.last_errno()));
        } else {
          std::fprintf(stderr, "lidarwxd: candump log %s: writing again\n", shown(log));
        }
        log_failing_[i] = log.failing();
      }
      mask = static_cast<std::uint8_t>(mask | (log.failing() ? kOutputFaultLog : 0U));
    }
    return mask;
  }

 private:
  host::SocketCanSink* can_;
  std::vector<host::CandumpLogSink*> logs_;
  bool can_failing_ = false;
  std::vector<bool> log_failing_;
};

int config_error(const std::string& where, const std::string& what) {
  std::fprintf(stderr, "lidarwxd: %s: %s\n", where.c_str(), what.c_str());
  return 2;
}

void print_counters(const host::UdpPacketSource& udp, const CyclicTask& task,
                    const host::SocketCanSink* can,
                    const std::vector<std::unique_ptr<host::CandumpLogSink>>& logs,
                    const host::CyclicExecutive& exec) {
  const host::UdpSourceCounters& u = udp.counters();
  std::fprintf(stderr,
               "lidarwxd: udp: received=%" PRIu64 " dropped_oversize=%" PRIu64
               " dropped_short=%" PRIu64 " filtered_source=%" PRIu64 " recv_errors=%" PRIu64
               " batches=%" PRIu64 "\n",
               u.received, u.dropped_oversize, u.dropped_short, u.filtered_source,
               u.recv_errors, u.batches);
  const DecodeCounters& d = task.decode_counters();
  std::string decode = "lidarwxd: decode:";  // one write, so the line is never interleaved
#define LIDARWXD_PRINT_COUNTER(name) decode += " " #name "=" + std::to_string(d.name);
#define LIDARWXD_PRINT_CHECK(name, text) LIDARWXD_PRINT_COUNTER(name)
  LIDARWX_DECODE_COUNTERS(LIDARWXD_PRINT_COUNTER, LIDARWXD_PRINT_CHECK)
#undef LIDARWXD_PRINT_CHECK
#undef LIDARWXD_PRINT_COUNTER
  std::fprintf(stderr, "%s\n", decode.c_str());
  const TaskCounters& t = task.counters();
  std::fprintf(stderr,
               "lidarwxd: task: steps=%u datagrams=%u frames=%u frames_classified=%u "
               "status_frames_sent=%u quantities_frames_sent=%u diagnostics_frames_sent=%u "
               "send_busy=%u send_failed=%u "
               "frames_superseded=%u missed_slots=%u datagram_budget_exhausted=%u "
               "deadline_misses=%u model_mismatch_frames=%u\n",
               t.steps, t.datagrams, t.frames, t.frames_classified, t.status_frames_sent,
               t.quantities_frames_sent, t.diagnostics_frames_sent, t.send_busy, t.send_failed, t.frames_superseded,
               t.missed_slots, t.datagram_budget_exhausted, t.deadline_misses,
               t.model_mismatch_frames);
  if (can != nullptr) {
    const host::SocketCanCounters& c = can->counters();
    std::fprintf(stderr,
                 "lidarwxd: can %s: queued=%" PRIu64 " busy=%" PRIu64 " failed=%" PRIu64
                 " error_frames=%" PRIu64 " bus_off=%" PRIu64 " error_passive=%" PRIu64
                 " restarted=%" PRIu64 " last_errno=%d\n",
                 can->interface().c_str(), c.queued, c.busy, c.failed, c.error_frames,
                 c.bus_off, c.error_passive, c.restarted, c.last_errno);
  }
  for (const auto& log : logs) {
    std::fprintf(stderr,
                 "lidarwxd: candump_log %s: written=%" PRIu64 " failed=%" PRIu64
                 " reopened=%" PRIu64 " last_errno=%d\n",
                 shown(*log), log->written(),
                 log->failed(), log->reopened(), log->last_errno());
  }
  const host::ExecutiveStats& e = exec.stats();
  std::fprintf(stderr,
               "lidarwxd: executive: timer_wakeups=%" PRIu64 " io_wakeups=%" PRIu64
               " callbacks=%" PRIu64 " deadline_misses=%" PRIu64 " late_wakeups=%" PRIu64
               " max_timer_latency_us=%" PRId64 " max_callback_us=%" PRId64
               " stop_signal=%d notified_signals=%" PRIu64 "\n",
               e.timer_wakeups, e.io_wakeups, e.callbacks, e.deadline_misses, e.late_wakeups,
               e.max_timer_latency_us, e.max_callback_us, e.stop_signal, e.notified_signals);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lidarwxd: VLP-16 UDP packets in, E2E-protected weather status on CAN out "
               "(docs/daemon.md)"};
  std::string config_file, udp, sensor_address, can_if, model_file, return_mode;
  std::vector<std::string> candump;
  std::int64_t cycle_ms = 0, status_id = 0, data_id = 0, timeout_ms = 0, step_ms = 0, fifo = 0;
  double max_runtime_s = 0;
  bool mlock = false, quiet = false, cyclic_only = false, wake_on_packet = false;
  app.add_option("--config", config_file, "TOML configuration file (docs/lidarwxd.example.toml)");
  auto* o_udp = app.add_option("--udp", udp, "ADDR:PORT to receive lidar packets on (default 0.0.0.0:2368; port 0: any free port)");
  auto* o_sensor = app.add_option("--sensor-address", sensor_address, "accept packets only from this sender address");
  auto* o_can = app.add_option("--can", can_if, "SocketCAN interface to send on (can0, vcan0)");
  auto* o_log = app.add_option("--candump-log", candump, "write the frames as a candump log (- for stdout); up to 4 times, each gets every frame")
                    ->allow_extra_args(false);
  auto* o_model = app.add_option("--model", model_file, "weather model file (.lwxm); default: the shipped model for --return-mode");
  auto* o_mode = app.add_option("--return-mode", return_mode, "dual|strongest: return mode the model is for (default dual)");
  auto* o_cycle = app.add_option("--cycle-ms", cycle_ms, "status and diagnostics cycle (default 100)");
  auto* o_cyclic = app.add_flag("--cyclic-only", cyclic_only, "status on the cycle timer only, not at each frame end (can.frame_sync = false)");
  auto* o_sid = app.add_option("--status-id", status_id, "status message identifier (default 0x5A0)");
  auto* o_did = app.add_option("--data-id", data_id, "status message E2E Data ID (default 0x05A0)");
  auto* o_timeout = app.add_option("--timeout-ms", timeout_ms, "sensor time-out (default 500)");
  auto* o_step = app.add_option("--step-ms", step_ms, "executive period (default 10)");
  auto* o_fifo = app.add_option("--fifo", fifo, "SCHED_FIFO priority 1..99 (default: normal scheduling)");
  auto* o_mlock = app.add_flag("--mlock", mlock, "lock memory (mlockall)");
  auto* o_wake = app.add_flag("--wake-on-packet", wake_on_packet,
                              "also step as soon as a datagram arrives (default: drain once per step)");
  auto* o_runtime = app.add_option("--max-runtime-s", max_runtime_s, "stop after this many seconds (tests)");
  auto* o_quiet = app.add_flag("--quiet", quiet, "no state-change lines (counters still at exit)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  DaemonConfig cfg;
  std::string error;
  if (!config_file.empty() && !daemon::load_config_file(config_file, &cfg, &error)) {
    std::fprintf(stderr, "lidarwxd: %s\n", error.c_str());
    return 2;
  }
  if (o_udp->count() > 0 &&
      !daemon::parse_address_port(udp, &cfg.udp_address, &cfg.udp_port)) {
    return config_error("--udp", "must be ADDR:PORT with an IP literal, e.g. 0.0.0.0:2368");
  }
  if (o_sensor->count() > 0) cfg.sensor_address = sensor_address;
  if (o_can->count() > 0) cfg.can_interface = can_if;
  if (o_log->count() > 0) cfg.candump_logs = candump;
  if (o_model->count() > 0) cfg.model_file = model_file;
  if (o_mode->count() > 0) cfg.return_mode = return_mode;
  if (o_cycle->count() > 0) cfg.cycle_ms = cycle_ms;
  if (o_cyclic->count() > 0) cfg.frame_sync = !cyclic_only;
  if (o_sid->count() > 0) cfg.status_id = status_id;
  if (o_did->count() > 0) cfg.status_data_id = data_id;
  if (o_timeout->count() > 0) cfg.timeout_ms = timeout_ms;
  if (o_step->count() > 0) cfg.step_ms = step_ms;
  if (o_fifo->count() > 0) cfg.fifo_priority = fifo;
  if (o_mlock->count() > 0) cfg.mlock = mlock;
  if (o_wake->count() > 0) cfg.wake_on_packet = wake_on_packet;
  if (o_runtime->count() > 0) cfg.max_runtime_s = max_runtime_s;
  if (o_quiet->count() > 0) cfg.quiet = quiet;
  if (!daemon::validate_config(cfg, &error)) {
    return config_error("command line", error);
  }
  if (cfg.can_interface.empty() && cfg.candump_logs.empty()) {
    return config_error(config_file.empty() ? "command line" : config_file,
                        "can.interface: give --can IFACE and/or --candump-log FILE");
  }

  // The model: the shipped one for the return mode, or a file checked against its identity.
  const bool dual = cfg.return_mode == "dual";
  const CompiledModel* shipped = dual ? &models::kVlp16Dual : &models::kVlp16Strongest;
  const ModelIdentity& identity = shipped->identity;
  static ModelImage loaded{};
  const ModelImage* model = nullptr;  // a model file, else the shipped one
  if (!cfg.model_file.empty()) {
    // A model that cannot be read or does not fit is a run-time error (exit 1), as an
    // interface that cannot be opened; the option itself was well formed.
    loaded.identity = identity;  // the file is read against it
    if (!host::load_model_file(cfg.model_file, loaded.identity, &loaded.tables, &error)) {
      std::fprintf(stderr, "lidarwxd: model.file: %s (for return mode %s)\n", error.c_str(),
                   cfg.return_mode.c_str());
      return 1;
    }
    model = &loaded;
  }
  CyclicTaskConfig task_cfg = daemon::task_config(cfg);
  task_cfg.pipeline.roi = identity.roi;
  task_cfg.pipeline.dual_counting = identity.dual_counting;
  task_cfg.host_time_offset_us =
      host::clock_now_us(CLOCK_REALTIME) - host::clock_now_us(CLOCK_MONOTONIC);
  static CyclicTask task;
  const Status configured =
      model != nullptr ? task.configure(task_cfg, model) : task.configure(task_cfg, shipped);
  if (configured != Status::ok) {
    return config_error("command line", "task configuration rejected");
  }

  // I/O.
  host::UdpSourceConfig udp_cfg;
  udp_cfg.bind_address = cfg.udp_address;
  udp_cfg.port = cfg.udp_port;
  udp_cfg.source_address = cfg.sensor_address;
  udp_cfg.receive_buffer_bytes = static_cast<int>(cfg.receive_buffer_bytes);
  if (!cfg.wake_on_packet && cfg.receive_buffer_bytes == 0) {
    // Drained once per step, the socket must hold what arrives between two steps, also in
    // a burst: two steps at ten times the dual-return rate (15 datagrams per ms), ~2.3 KB
    // of kernel memory each (loopback), at least 512 KiB. The kernel caps the request at
    // net.core.rmem_max; a smaller buffer is reported below.
    const std::int64_t wanted = 2 * (cfg.step_ms * 15 + 1) * 2304;
    udp_cfg.receive_buffer_bytes = static_cast<int>(wanted > 524288 ? wanted : 524288);
  }
  std::unique_ptr<host::UdpPacketSource> source = host::UdpPacketSource::open(udp_cfg, &error);
  if (!source) {
    std::fprintf(stderr, "lidarwxd: %s\n", error.c_str());
    return 1;
  }
  if (udp_cfg.receive_buffer_bytes > 0) {
    // Linux doubles the request for its bookkeeping and caps it at net.core.rmem_max.
    int granted = 0;
    socklen_t length = sizeof granted;
    if (::getsockopt(source->fd(), SOL_SOCKET, SO_RCVBUF, &granted, &length) == 0 &&
        granted / 2 < udp_cfg.receive_buffer_bytes) {
      std::fprintf(stderr,
                   "lidarwxd: warning: UDP receive buffer %d bytes, %d asked for (raise "
                   "net.core.rmem_max, or use --wake-on-packet): a burst may be dropped\n",
                   granted / 2, udp_cfg.receive_buffer_bytes);
    }
  }
  std::unique_ptr<host::SocketCanSink> can;
  if (!cfg.can_interface.empty()) {
    host::SocketCanConfig can_cfg;
    can_cfg.interface = cfg.can_interface;
    can = host::SocketCanSink::open(can_cfg, &error);
    if (!can) {
      std::fprintf(stderr, "lidarwxd: %s\n", error.c_str());
      return 1;
    }
  }
  std::vector<std::unique_ptr<host::CandumpLogSink>> logs;
  std::vector<host::CandumpLogSink*> log_ptrs;
  for (const std::string& path : cfg.candump_logs) {
    logs.push_back(host::CandumpLogSink::open(
        path, cfg.can_interface.empty() ? "can0" : cfg.can_interface,
        host::posix_clock_us(CLOCK_REALTIME), &error));
    if (!logs.back()) {
      std::fprintf(stderr, "lidarwxd: %s\n", error.c_str());
      return 1;
    }
    log_ptrs.push_back(logs.back().get());
  }
  FanoutSink sink(can.get(), log_ptrs);
  OutputWatch outputs(can.get(), log_ptrs);

  // Signals (docs/daemon.md): SIGINT and SIGTERM stop after the current step with the
  // counters; SIGHUP reopens the logs (log rotation); SIGPIPE is ignored, so a log whose
  // reader went away fails its writes with EPIPE and the other outputs go on.
  ::signal(SIGPIPE, SIG_IGN);
  host::ExecutiveConfig exec_cfg;
  exec_cfg.notify_signals = {SIGHUP};
  exec_cfg.period_us = cfg.step_ms * 1000;
  exec_cfg.fifo_priority = static_cast<int>(cfg.fifo_priority);
  exec_cfg.lock_memory = cfg.mlock;
  std::unique_ptr<host::CyclicExecutive> exec = host::CyclicExecutive::create(exec_cfg, &error);
  // Without wake_on_packet the socket is not watched: each step drains what the kernel
  // queued (with its receive stamps) in one recvmmsg, instead of one wake-up per datagram.
  if (!exec || (cfg.wake_on_packet && !exec->watch(source->fd(), &error))) {
    std::fprintf(stderr, "lidarwxd: executive: %s\n", error.c_str());
    return 1;
  }
  exec->set_signal_handler([&logs](int) {
    for (const auto& log : logs) {
      std::string why;
      if (!log->reopen(&why)) {
        std::fprintf(stderr, "lidarwxd: SIGHUP: cannot reopen the candump log: %s (still "
                             "writing to the old file)\n", why.c_str());
      } else if (log->path() != "-") {
        std::fprintf(stderr, "lidarwxd: SIGHUP: reopened %s\n", log->path().c_str());
      }
    }
  });
  for (const std::string& w : exec->warnings()) {
    std::fprintf(stderr, "lidarwxd: warning: %s\n", w.c_str());
  }
  std::fprintf(stderr, "lidarwxd: listening on %s:%u, model %s %s, status 0x%" PRIX64
               " every %" PRId64 " ms, time-out %" PRId64 " ms\n",
               cfg.udp_address.c_str(), source->port(),
               cfg.model_file.empty() ? "shipped" : cfg.model_file.c_str(),
               cfg.return_mode.c_str(), static_cast<std::uint64_t>(cfg.status_id),
               cfg.cycle_ms, cfg.timeout_ms);

  const MonotonicUs start = host::monotonic_now_us();
  const MonotonicUs end = cfg.max_runtime_s > 0
                              ? start + static_cast<MonotonicUs>(cfg.max_runtime_s * 1e6)
                              : 0;
  std::uint64_t misses_reported = 0;
  bool first = true;
  WeatherStatus last{};
  host::CyclicExecutive* executive = exec.get();
  const bool ok = exec->run(
      [&](MonotonicUs now) {
        const std::uint64_t misses = executive->stats().deadline_misses;
        if (misses > misses_reported) {
          task.note_deadline_miss(static_cast<std::uint32_t>(misses - misses_reported));
          misses_reported = misses;
        }
        source->begin_wakeup();  // at most one empty recvmmsg per wake-up
        StepReport report = task.step(now, *source, sink);
        // Draining once per step: a burst (a replay at 10x, a backlog after a pause) that
        // fills the step's datagram budget gets more steps at once, not one per period.
        for (int extra = 0; !cfg.wake_on_packet && report.datagram_budget_exhausted &&
                            extra < kMaxExtraStepsPerWakeup;
             ++extra) {
          source->begin_wakeup();
          report = task.step(host::monotonic_now_us(), *source, sink);
        }
        if (can) {
          can->poll_errors();
        }
        task.set_output_faults(outputs.update());
        const WeatherStatus& s = task.status();
        if (!cfg.quiet && (first || s.state != last.state || s.valid != last.valid ||
                           s.weather != last.weather)) {
          const StatusSignals sig = status_signals(s);
          std::fprintf(stderr, "lidarwxd: %.3f s state=%s weather=%s confidence=%s%.1f%s\n",
                       static_cast<double>(now - start) / 1e6, to_string(s.state),
                       s.valid ? to_string(s.weather) : "n/a", "",
                       s.valid ? sig.confidence_half_percent / 2.0 : 0.0, s.valid ? "%" : " (n/a)");
        }
        first = false;
        last = s;
        if (end != 0 && now >= end) {
          executive->request_stop();
        }
      },
      &error);
  if (!ok) {
    std::fprintf(stderr, "lidarwxd: executive: %s\n", error.c_str());
  }
  std::fprintf(stderr, "lidarwxd: stopping (%s) after %.3f s\n",
               exec->stats().stop_signal != 0 ? strsignal(exec->stats().stop_signal)
                                              : "max runtime",
               static_cast<double>(host::monotonic_now_us() - start) / 1e6);
  print_counters(*source, task, can.get(), logs, *exec);
  return ok ? 0 : 1;
}
