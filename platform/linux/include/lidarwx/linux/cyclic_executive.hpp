// A cyclic executive for Linux: one thread waits with epoll on a timerfd with absolute
// deadlines on CLOCK_MONOTONIC (TFD_TIMER_ABSTIME, no drift), on the file descriptors it is
// asked to watch (the UDP socket) and on a signalfd for SIGINT and SIGTERM (and any signal
// the caller wants handled in the loop, e.g. SIGHUP), and calls one
// callback on every wake-up: at each period and as soon as a packet arrives.
// Generic: it knows nothing of the task it drives.
#pragma once

#include <signal.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lidarwx/cyclic_io.hpp"

namespace lidarwx::host {

struct ExecutiveConfig {
  std::int64_t period_us = 10000;  ///< timer period (> 0)
  int fifo_priority = 0;           ///< > 0: SCHED_FIFO at this priority (1..99)
  bool lock_memory = false;        ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  bool stop_on_signals = true;     ///< SIGINT and SIGTERM end run() (signalfd)
  /// More signals taken by the signalfd that do not stop run(): each one calls the signal
  /// handler (set_signal_handler) between two callbacks, e.g. SIGHUP to reopen a log.
  std::vector<int> notify_signals;
};

struct ExecutiveStats {
  std::uint64_t timer_wakeups = 0;    ///< wake-ups with the timer expired
  std::uint64_t io_wakeups = 0;       ///< wake-ups with a watched descriptor readable
  std::uint64_t callbacks = 0;
  std::uint64_t deadline_misses = 0;  ///< periods that passed unserved (expirations - 1)
  std::uint64_t late_wakeups = 0;     ///< timer wake-ups that found more than one expiration
  std::int64_t max_timer_latency_us = 0;  ///< wake time minus the deadline, worst case
  std::int64_t max_callback_us = 0;       ///< longest callback
  int stop_signal = 0;                    ///< the signal that ended run(), 0 if none
  std::uint64_t notified_signals = 0;     ///< notify_signals received
};

class CyclicExecutive {
 public:
  using Callback = std::function<void(MonotonicUs now)>;
  using SignalHandler = std::function<void(int signal_number)>;

  /// Sets up the timer, the signal descriptor (blocks SIGINT and SIGTERM in the calling
  /// thread: create it before other threads) and the real-time options. A failed
  /// real-time option (SCHED_FIFO, mlockall) is a warning, not an error. The destructor
  /// restores the signal mask, the scheduling policy and unlocks memory.
  static std::unique_ptr<CyclicExecutive> create(const ExecutiveConfig& config,
                                                 std::string* error);
  ~CyclicExecutive();
  CyclicExecutive(const CyclicExecutive&) = delete;
  CyclicExecutive& operator=(const CyclicExecutive&) = delete;

  /// Wakes the callback whenever fd is readable (level-triggered: the callback must drain it,
  /// e.g. poll the PacketSource until it returns false).
  bool watch(int fd, std::string* error);

  /// Runs until request_stop(), SIGINT or SIGTERM. The first deadline is one period after
  /// the call. Returns false (with *error) only if waiting itself fails.
  bool run(const Callback& callback, std::string* error);

  /// Called in run()'s thread (not in a signal context) for each of config.notify_signals.
  void set_signal_handler(SignalHandler handler) { signal_handler_ = std::move(handler); }

  /// Ends run() after the current callback. Async-signal-safe and thread-safe.
  void request_stop();

  const ExecutiveStats& stats() const { return stats_; }
  /// Real-time set-up that did not work (e.g. "SCHED_FIFO 80: Operation not permitted").
  const std::vector<std::string>& warnings() const { return warnings_; }
  const ExecutiveConfig& config() const { return config_; }

 private:
  CyclicExecutive() = default;
  ExecutiveConfig config_;
  int epoll_fd_ = -1;
  int timer_fd_ = -1;
  int signal_fd_ = -1;
  int stop_fd_ = -1;
  bool mask_changed_ = false;
  sigset_t old_mask_{};
  bool policy_changed_ = false;  // restored in the destructor
  int old_policy_ = 0;
  int old_priority_ = 0;
  bool memory_locked_ = false;
  ExecutiveStats stats_{};
  std::vector<std::string> warnings_;
  sigset_t signals_{};  // blocked and read by the signalfd
  SignalHandler signal_handler_;
};

}  // namespace lidarwx::host
