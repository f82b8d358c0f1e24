#include "lidarwx/linux/candump_log_sink.hpp"

#include <cerrno>
#include <cinttypes>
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
    self->file_ = stdout;
  } else {
    self->file_ = std::fopen(path.c_str(), "w");
    if (self->file_ == nullptr) {
      *error = path + ": " + std::strerror(errno);
      return nullptr;
    }
    self->owned_ = true;
  }
  self->interface_ = interface;
  self->clock_ = std::move(clock);
  self->line_.reserve(64 + interface.size());
  return self;
}

CandumpLogSink::~CandumpLogSink() {
  if (owned_ && file_ != nullptr) {
    std::fclose(file_);
  }
}

CanSendResult CandumpLogSink::send(const CanFrame& frame) {
  if (!format_candump_line(clock_(), interface_, frame, &line_)) {
    ++failed_;
    return CanSendResult::failed;
  }
  line_.push_back('\n');
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size() ||
      std::fflush(file_) != 0) {
    ++failed_;
    return CanSendResult::failed;
  }
  ++written_;
  return CanSendResult::queued;
}

}  // namespace lidarwx::host
