// lidarwx::CanSink that writes candump log lines, the format canplayer, log2asc and
// python-can's CanutilsLogReader read:
//   (0000000000.000000) vcan0 5A0#0011223344556677
// 3 hex digits for an 11-bit identifier, 8 for a 29-bit one, uppercase; one write(2) per
// frame, no stdio buffer: a failed write (disk full, a reader that went away: EPIPE when the
// caller ignores SIGPIPE) loses that line only, and the next one is whole.
#pragma once

#include <time.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "lidarwx/can_frame.hpp"
#include "lidarwx/cyclic_io.hpp"

namespace lidarwx::host {

/// Microseconds since the epoch of whatever clock the caller chooses.
using ClockUs = std::function<std::int64_t()>;
/// A ClockUs reading a POSIX clock (CLOCK_REALTIME for wall-clock logs, CLOCK_MONOTONIC).
ClockUs posix_clock_us(clockid_t clock);

/// One log line for `frame` at `time_us` on `interface`, without the newline. False if the
/// frame is not valid (dlc > 8, identifier out of range).
bool format_candump_line(std::int64_t time_us, const std::string& interface,
                         const CanFrame& frame, std::string* line);

class CandumpLogSink final : public CanSink {
 public:
  /// Opens (truncates) `path` ("-": standard output) for appending. interface: the name
  /// written in each line (no white space: the readers split on it). nullptr with *error on
  /// failure.
  static std::unique_ptr<CandumpLogSink> open(const std::string& path,
                                              const std::string& interface, ClockUs clock,
                                              std::string* error);
  ~CandumpLogSink();
  CandumpLogSink(const CandumpLogSink&) = delete;
  CandumpLogSink& operator=(const CandumpLogSink&) = delete;

  /// Writes one line: queued, or failed on an invalid frame or a write error.
  CanSendResult send(const CanFrame& frame) override;

  /// Opens the path again, appending (creating it if it was moved away: log rotation); the
  /// old descriptor is closed only once the new one is open. Standard output: nothing to do.
  bool reopen(std::string* error);

  std::uint64_t written() const { return written_; }
  std::uint64_t failed() const { return failed_; }
  std::uint64_t reopened() const { return reopened_; }
  /// True from a failed write until the next successful one (an invalid frame does not count:
  /// it is not the output's fault).
  bool failing() const { return failing_; }
  int last_errno() const { return last_errno_; }  ///< of the last failed write, 0 if none
  const std::string& path() const { return path_; }

 private:
  CandumpLogSink() = default;
  bool write_all(const char* data, std::size_t size);
  int fd_ = -1;
  bool owned_ = false;
  std::string path_;
  std::string interface_;
  ClockUs clock_;
  std::string line_;
  bool partial_line_ = false;  // a write failed mid-line: the next line starts a new one
  bool failing_ = false;
  int last_errno_ = 0;
  std::uint64_t written_ = 0;
  std::uint64_t failed_ = 0;
  std::uint64_t reopened_ = 0;
};

}  // namespace lidarwx::host
