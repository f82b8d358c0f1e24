#include "lidarwx/linux/cyclic_executive.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "lidarwx/linux/clock.hpp"

namespace lidarwx::host {
namespace {

std::string errno_text(const std::string& what) { return what + ": " + std::strerror(errno); }

bool add_fd(int epoll_fd, int fd, std::string* error) {
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = fd;
  if (::epoll_ctl(epoll_fd, EPOLL_CTL_ADD, fd, &ev) != 0) {
    *error = errno_text("epoll_ctl(ADD, fd " + std::to_string(fd) + ")");
    return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<CyclicExecutive> CyclicExecutive::create(const ExecutiveConfig& config,
                                                         std::string* error) {
  if (config.period_us <= 0) {
    *error = "executive: the period must be positive";
    return nullptr;
  }
  std::unique_ptr<CyclicExecutive> self(new CyclicExecutive());
  self->config_ = config;
  self->epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
  self->timer_fd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  self->stop_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (self->epoll_fd_ < 0 || self->timer_fd_ < 0 || self->stop_fd_ < 0) {
    *error = errno_text("executive: epoll, timerfd or eventfd");
    return nullptr;
  }
  if (!add_fd(self->epoll_fd_, self->timer_fd_, error) ||
      !add_fd(self->epoll_fd_, self->stop_fd_, error)) {
    return nullptr;
  }
  sigset_t& mask = self->signals_;
  sigemptyset(&mask);
  if (config.stop_on_signals) {
    sigaddset(&mask, SIGINT);
    sigaddset(&mask, SIGTERM);
  }
  for (const int sig : config.notify_signals) {
    if (sig == SIGINT || sig == SIGTERM || sigaddset(&mask, sig) != 0) {
      *error = "executive: signal " + std::to_string(sig) + " cannot be a notify signal";
      return nullptr;
    }
  }
  if (config.stop_on_signals || !config.notify_signals.empty()) {
    if (::pthread_sigmask(SIG_BLOCK, &mask, &self->old_mask_) != 0) {
      *error = "executive: pthread_sigmask failed";
      return nullptr;
    }
    self->mask_changed_ = true;
    self->signal_fd_ = ::signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
    if (self->signal_fd_ < 0) {
      *error = errno_text("executive: signalfd");
      return nullptr;
    }
    if (!add_fd(self->epoll_fd_, self->signal_fd_, error)) {
      return nullptr;
    }
  }
  if (config.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      self->warnings_.push_back(errno_text("mlockall"));
    } else {
      self->memory_locked_ = true;
    }
  }
  if (config.fifo_priority > 0) {
    sched_param old{};
    ::pthread_getschedparam(::pthread_self(), &self->old_policy_, &old);
    self->old_priority_ = old.sched_priority;
    sched_param param{};
    param.sched_priority = config.fifo_priority;
    const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param);
    if (rc != 0) {
      self->warnings_.push_back("SCHED_FIFO " + std::to_string(config.fifo_priority) + ": " +
                                std::strerror(rc));
    } else {
      self->policy_changed_ = true;
    }
  }
  return self;
}

CyclicExecutive::~CyclicExecutive() {
  if (policy_changed_) {
    sched_param old{};
    old.sched_priority = old_priority_;
    ::pthread_setschedparam(::pthread_self(), old_policy_, &old);
  }
  if (memory_locked_) {
    ::munlockall();
  }
  for (int fd : {epoll_fd_, timer_fd_, signal_fd_, stop_fd_}) {
    if (fd >= 0) {
      ::close(fd);
    }
  }
  if (mask_changed_) {
    // Signals that arrived while blocked stay pending; dropping the ones the signalfd took
    // (SIGINT/SIGTERM that ended run(), a late SIGHUP) keeps them from killing the process now.
    sigset_t pending;
    sigpending(&pending);
    for (int sig = 1; sig < NSIG; ++sig) {
      if (sigismember(&signals_, sig) == 1 && sigismember(&pending, sig) == 1) {
        sigset_t one;
        sigemptyset(&one);
        sigaddset(&one, sig);
        timespec zero{};
        sigtimedwait(&one, nullptr, &zero);
      }
    }
    ::pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
  }
}

bool CyclicExecutive::watch(int fd, std::string* error) { return add_fd(epoll_fd_, fd, error); }

void CyclicExecutive::request_stop() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(stop_fd_, &one, sizeof one);
}

bool CyclicExecutive::run(const Callback& callback, std::string* error) {
  const std::int64_t period = config_.period_us;
  std::int64_t next_deadline = monotonic_now_us() + period;
  itimerspec spec{};
  spec.it_value = from_us(next_deadline);
  spec.it_interval = from_us(period);
  if (::timerfd_settime(timer_fd_, TFD_TIMER_ABSTIME, &spec, nullptr) != 0) {
    *error = errno_text("executive: timerfd_settime");
    return false;
  }
  bool stopping = false;
  constexpr int kMaxEvents = 8;
  epoll_event events[kMaxEvents];
  while (!stopping) {
    const int n = ::epoll_wait(epoll_fd_, events, kMaxEvents, -1);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      *error = errno_text("executive: epoll_wait");
      return false;
    }
    const MonotonicUs now = monotonic_now_us();
    bool io = false;
    for (int i = 0; i < n; ++i) {
      const int fd = events[i].data.fd;
      if (fd == timer_fd_) {
        std::uint64_t expirations = 0;
        if (::read(timer_fd_, &expirations, sizeof expirations) != sizeof expirations ||
            expirations == 0) {
          continue;  // already read (EAGAIN): no new period
        }
        ++stats_.timer_wakeups;
        if (expirations > 1) {
          ++stats_.late_wakeups;
          stats_.deadline_misses += expirations - 1;
        }
        const std::int64_t last_expired =
            next_deadline + static_cast<std::int64_t>(expirations - 1) * period;
        if (now - last_expired > stats_.max_timer_latency_us) {
          stats_.max_timer_latency_us = now - last_expired;
        }
        next_deadline = last_expired + period;
      } else if (fd == signal_fd_) {
        signalfd_siginfo info{};
        while (::read(signal_fd_, &info, sizeof info) == sizeof info) {
          const int sig = static_cast<int>(info.ssi_signo);
          if (sig == SIGINT || sig == SIGTERM) {
            stats_.stop_signal = sig;
            stopping = true;
          } else {
            ++stats_.notified_signals;
            if (signal_handler_) {
              signal_handler_(sig);
            }
          }
        }
      } else if (fd == stop_fd_) {
        std::uint64_t count = 0;
        [[maybe_unused]] const ssize_t r = ::read(stop_fd_, &count, sizeof count);
        stopping = true;
      } else {
        io = true;
      }
    }
    if (stopping) {
      break;
    }
    if (io) {
      ++stats_.io_wakeups;
    }
    ++stats_.callbacks;
    callback(now);
    const std::int64_t took = monotonic_now_us() - now;
    if (took > stats_.max_callback_us) {
      stats_.max_callback_us = took;
    }
  }
  itimerspec off{};
  ::timerfd_settime(timer_fd_, 0, &off, nullptr);
  return true;
}

}  // namespace lidarwx::host
