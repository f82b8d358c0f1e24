#include "lidarwx/linux/candump_log_sink.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>

#include "lidarwx/linux/clock.hpp"

namespace lidarwx::host {

ClockUs posix_clock_us(clockid_t clock) {
  return [clock]() { return clock_now_us(clock); };
}

bool format_candump_line(std::int64_t time_us, const std::string& interface,
                         const CanFrame& frame, std::string* line) {
  const std::uint32_t mask = frame.extended ? kCanExtendedIdMask : kCanStandardIdMask;
  if (frame.dlc > 8 || (frame.id & ~mask) != 0U) {
    return false;
  }
  if (time_us < 0) {
    time_us = 0;  // the format has no sign
  }
  char text[96];
  int n = std::snprintf(text, sizeof text, "(%010" PRIu64 ".%06" PRIu64 ") ",
                        static_cast<std::uint64_t>(time_us / 1000000),
                        static_cast<std::uint64_t>(time_us % 1000000));
  line->assign(text, static_cast<std::size_t>(n));
  line->append(interface);
  n = frame.extended ? std::snprintf(text, sizeof text, " %08" PRIX32 "#", frame.id)
                     : std::snprintf(text, sizeof text, " %03" PRIX32 "#", frame.id);
  line->append(text, static_cast<std::size_t>(n));
  static const char kHex[] = "0123456789ABCDEF";
  for (std::uint8_t i = 0; i < frame.dlc; ++i) {
    line->push_back(kHex[frame.data[i] >> 4U]);
    line->push_back(kHex[frame.data[i] & 0x0FU]);
  }
  return true;
}

namespace {

int open_log(const std::string& path, int truncate_flag) {
  return ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | truncate_flag, 0644);
}

}  // namespace

std::unique_ptr<CandumpLogSink> CandumpLogSink::open(const std::string& path,
                                                     const std::string& interface, ClockUs clock,
                                                     std::string* error) {
  if (interface.empty() || interface.find_first_of(" \t\r\n()#") != std::string::npos) {
    *error = "candump log: interface name '" + interface +
             "' must be non-empty without white space, parentheses or '#'";
    return nullptr;
  }
  if (!clock) {
    *error = "candump log: no clock";
    return nullptr;
  }
  std::unique_ptr<CandumpLogSink> self(new CandumpLogSink());
  if (path == "-") {
    self->fd_ = STDOUT_FILENO;
  } else {
    // O_APPEND: after a copy-and-truncate rotation the next line goes to the new start.
    self->fd_ = open_log(path, O_TRUNC);
    if (self->fd_ < 0) {
      *error = path + ": " + std::strerror(errno);
      return nullptr;
    }
    self->owned_ = true;
  }
  self->path_ = path;
  self->interface_ = interface;
  self->clock_ = std::move(clock);
  self->line_.reserve(64 + interface.size());
  return self;
}

CandumpLogSink::~CandumpLogSink() {
  if (owned_ && fd_ >= 0) {
    ::close(fd_);
  }
}

bool CandumpLogSink::reopen(std::string* error) {
  if (!owned_) {
    return true;
  }
  const int fd = open_log(path_, 0);
  if (fd < 0) {
    *error = path_ + ": " + std::strerror(errno);
    return false;
  }
  ::close(fd_);
  fd_ = fd;
  partial_line_ = false;
  ++reopened_;
  return true;
}

bool CandumpLogSink::write_all(const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      last_errno_ = n < 0 ? errno : EIO;
      return false;
    }
    partial_line_ = true;  // until the newline is out
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

CanSendResult CandumpLogSink::send(const CanFrame& frame) {
  if (!format_candump_line(clock_(), interface_, frame, &line_)) {
    ++failed_;
    return CanSendResult::failed;
  }
  line_.push_back('\n');
  if (partial_line_) {
    line_.insert(line_.begin(), '\n');  // ends the line a failed write cut short
  }
  if (!write_all(line_.data(), line_.size())) {
    ++failed_;
    failing_ = true;
    return CanSendResult::failed;
  }
  partial_line_ = false;
  failing_ = false;
  ++written_;
  return CanSendResult::queued;
}

}  // namespace lidarwx::host
