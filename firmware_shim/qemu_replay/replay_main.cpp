// Golden replay through the C task API, as firmware drives it: the task in .bss, the shipped
// model compiled in, every datagram fed with its recorded receive time, a step every 10 ms
// of simulated time. Prints, as text and bit-exact on every target (integers, doubles as
// their bit patterns, no printf), every frame with its features and decision, every CAN
// frame the send callback gets (step time, id, bytes), each status change and the final
// counters. Where the port can measure (the Cortex-M7 image under QEMU -icount), a second,
// silent pass counts instructions per packet and the painted stack's use: lines starting
// "measure:", which the golden comparison leaves out.
//
// The stream (lidarwx_replay_stream, linked from an .incbin, make_stream.py's format): a
// 48-byte header ("LWXS", u16 version 1, u8 model 0 strongest / 1 dual, u8 0, u32 records,
// char name[32], u32 0), then per record u32 receive time (us, from the first), u16 size, u16 0,
// the payload, zero padding to a multiple of 4. Little-endian.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "lidarwx/lidarwx_task.h"
#include "replay_port.hpp"

extern "C" {
extern const std::uint8_t lidarwx_replay_stream[];      // NOLINT: from stream.S
extern const std::uint8_t lidarwx_replay_stream_end[];  // NOLINT: from stream.S
}

namespace lidarwx::replay {
namespace {

constexpr std::int64_t kStepUs = 10000;          // the executive's cycle
constexpr std::int64_t kTailUs = 300000;         // steps after the last packet
constexpr std::uint32_t kMaxTimeUs = 600000000;  // 10 min of stream at most
constexpr std::size_t kHeaderSize = 48;
constexpr std::size_t kRecordHeaderSize = 8;
constexpr std::size_t kMaxRecords = 100000;

// ---- text out: a buffer and integer formatting, nothing from libc's printf -------------

class Out {
 public:
  Out& str(const char* s) {
    const std::size_t n = std::strlen(s);  // the driver's own NUL-terminated texts
    for (std::size_t i = 0; i < n; ++i) {
      chr(s[i]);
    }
    return *this;
  }
  Out& chr(char c) {
    if (used_ == sizeof buffer_) {
      flush();
    }
    buffer_[used_++] = c;
    return *this;
  }
  Out& u(std::uint64_t v) {
    char digits[20];
    std::size_t n = 0;
    do {
      digits[n++] = static_cast<char>('0' + static_cast<int>(v % 10U));
      v /= 10U;
    } while (v != 0U && n < sizeof digits);
    while (n > 0U) {
      chr(digits[--n]);
    }
    return *this;
  }
  Out& i(std::int64_t v) {
    if (v < 0) {
      chr('-');
      return u(~static_cast<std::uint64_t>(v) + 1U);  // also right for INT64_MIN
    }
    return u(static_cast<std::uint64_t>(v));
  }
  Out& hex(std::uint64_t v, unsigned digits) {
    static const char kHex[] = "0123456789abcdef";
    for (unsigned k = digits; k > 0U; --k) {
      chr(kHex[(v >> ((k - 1U) * 4U)) & 0xFU]);
    }
    return *this;
  }
  Out& sp() { return chr(' '); }
  Out& nl() { return chr('\n'); }
  void flush() {
    port_write(buffer_, used_);
    used_ = 0;
  }

 private:
  char buffer_[1024] = {};
  std::size_t used_ = 0;
};

Out g_out;

// ---- the stream ---------------------------------------------------------------------------

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8U) |
         (static_cast<std::uint32_t>(p[2]) << 16U) | (static_cast<std::uint32_t>(p[3]) << 24U);
}
std::uint16_t le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8U));
}

struct Stream {
  const std::uint8_t* records = nullptr;
  std::uint32_t count = 0;
  std::uint8_t model = 0;
  char name[33] = {};
  std::uint32_t last_time_us = 0;
};

// Checks the header and every record against the end before anything is fed.
bool open_stream(Stream& s) {
  const std::uint8_t* p = lidarwx_replay_stream;
  const std::size_t total = static_cast<std::size_t>(lidarwx_replay_stream_end - p);
  if (total < kHeaderSize || std::memcmp(p, "LWXS", 4) != 0 || le16(p + 4) != 1U || p[6] > 1U) {
    return false;
  }
  s.model = p[6];
  s.count = le32(p + 8);
  std::memcpy(s.name, p + 12, 32);
  s.name[32] = '\0';
  s.records = p + kHeaderSize;
  if (s.count == 0U || s.count > kMaxRecords) {
    return false;
  }
  std::size_t offset = kHeaderSize;
  std::uint32_t previous = 0;
  for (std::uint32_t r = 0; r < s.count; ++r) {
    if (total - offset < kRecordHeaderSize) {
      return false;
    }
    const std::uint32_t t = le32(p + offset);
    const std::size_t size = le16(p + offset + 4);
    const std::size_t padded = (size + 3U) & ~std::size_t{3};
    if (t < previous || t > kMaxTimeUs || total - offset - kRecordHeaderSize < padded) {
      return false;
    }
    previous = t;
    offset += kRecordHeaderSize + padded;
  }
  s.last_time_us = previous;
  return true;
}

// ---- what the callbacks see, queued; printed after the task call returns -----------------

constexpr std::size_t kFrameQueue = 4;
constexpr std::size_t kCanQueue = 8;

struct Queues {
  lidarwx_frame_result_t frames[kFrameQueue] = {};
  std::size_t frame_count = 0;
  std::uint32_t frames_lost = 0;
  lidarwx_can_frame_t can[kCanQueue] = {};
  std::size_t can_count = 0;
  std::uint32_t can_lost = 0;
};

Queues g_queues;
lidarwx_task_t g_task;  // in .bss: the library's whole working memory

void on_frame(void* context, const lidarwx_frame_result_t* frame) {
  auto* q = static_cast<Queues*>(context);
  if (q->frame_count < kFrameQueue) {
    q->frames[q->frame_count++] = *frame;
  } else {
    ++q->frames_lost;
  }
}

int on_can(void* context, const lidarwx_can_frame_t* frame) {
  auto* q = static_cast<Queues*>(context);
  if (q->can_count < kCanQueue) {
    q->can[q->can_count++] = *frame;
  } else {
    ++q->can_lost;
  }
  return LIDARWX_CAN_QUEUED;
}

// The measure pass's send callback: what a CAN driver's transmit costs at least.
volatile std::uint32_t g_can_sink = 0;
int on_can_silent(void* /*context*/, const lidarwx_can_frame_t* frame) {
  g_can_sink = g_can_sink + frame->id + frame->data[0];
  return LIDARWX_CAN_QUEUED;
}

const char* weather_name(unsigned w) {
  switch (w) {
    case LIDARWX_WEATHER_CLEAR: return "clear";
    case LIDARWX_WEATHER_RAIN: return "rain";
    case LIDARWX_WEATHER_FOG: return "fog";
    case LIDARWX_WEATHER_NOT_ASSESSABLE: return "not_assessable";
    default: return "?";
  }
}

const char* state_name(unsigned s) {
  switch (s) {
    case LIDARWX_STATE_INIT: return "init";
    case LIDARWX_STATE_VALID: return "valid";
    case LIDARWX_STATE_DEGRADED_INPUT: return "degraded_input";
    case LIDARWX_STATE_SENSOR_TIMEOUT: return "sensor_timeout";
    case LIDARWX_STATE_MODEL_MISMATCH: return "model_mismatch";
    case LIDARWX_STATE_FAULT: return "fault";
    default: return "?";
  }
}

void print_frame(const lidarwx_frame_result_t& f) {
  Out& o = g_out;
  o.str("frame ").u(f.index).str(" start_us ").i(f.start_time_us).str(" end_us ").i(f.end_time_us);
  o.str(" packets ").u(f.packets).str(" missing ").u(f.missing_packets);
  o.str(" coverage_cdeg ").u(f.coverage_cdeg).str(" complete ").u(f.complete);
  o.str(" classified ").u(f.classified).nl();
  o.str("  valid_mask 0x").hex(f.feature_valid_mask, 16).nl();
  for (std::size_t k = 0; k < LIDARWX_FEATURE_COUNT; ++k) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &f.feature[k], sizeof bits);
    o.str("  f").u(k).str(" 0x").hex(bits, 16).str(" q ").i(f.feature_q[k]).nl();
  }
  if (f.classified == 0U) {
    o.str("  decision none").nl();
    return;
  }
  o.str("  decision ").str(weather_name(f.weather)).str(" assessable ").u(f.assessable);
  o.str(" confidence_q16 ").u(f.confidence_q16).str(" p_q16");
  for (std::size_t k = 0; k < LIDARWX_CLASS_COUNT; ++k) {
    o.sp().u(f.probability_q16[k]);
  }
  o.str(" score_q32");
  for (std::size_t k = 0; k < LIDARWX_CLASS_COUNT; ++k) {
    o.sp().i(f.score_q32[k]);
  }
  o.nl();
  o.str("  quantities mor_m ").i(f.mor_m).sp().i(f.mor_low_m).sp().i(f.mor_high_m);
  o.str(" rain_q8 ").u(f.rain_rate_q8).sp().u(f.rain_low_q8).sp().u(f.rain_high_q8);
  o.str(" saturated ").u(f.saturated_features).str(" novelty_reason ").u(f.novelty_reason);
  o.str(" feature ").u(f.novelty_feature).str(" d_q16 ").i(f.novelty_distance_q16).nl();
}

void drain(std::int64_t now_us) {
  for (std::size_t k = 0; k < g_queues.frame_count; ++k) {
    print_frame(g_queues.frames[k]);
  }
  g_queues.frame_count = 0;
  for (std::size_t k = 0; k < g_queues.can_count; ++k) {
    const lidarwx_can_frame_t& c = g_queues.can[k];
    g_out.str("can ").i(now_us).str(" id 0x").hex(c.id, 3).str(" ext ").u(c.extended);
    g_out.str(" dlc ").u(c.dlc).str(" data");
    for (std::size_t b = 0; b < c.dlc && b < 8U; ++b) {
      g_out.sp().hex(c.data[b], 2);
    }
    g_out.nl();
  }
  g_queues.can_count = 0;
}

void print_status(std::int64_t now_us, const lidarwx_weather_status_t& s) {
  g_out.str("status ").i(now_us).sp().str(state_name(s.state)).str(" valid ").u(s.valid);
  g_out.str(" weather ").str(weather_name(s.weather)).str(" confidence_q16 ").u(s.confidence_q16);
  g_out.str(" mor_m ").i(s.mor_available != 0U ? s.mor_m : -1);
  g_out.str(" rain_q8 ").i(s.rain_rate_available != 0U ? s.rain_rate_q8 : -1);
  g_out.str(" loss_permille ").u(s.loss_permille).nl();
}

const lidarwx_model_t* model_of(const Stream& s) {
  return s.model == 1U ? lidarwx_model_vlp16_dual() : lidarwx_model_vlp16_strongest();
}

lidarwx_task_config_t task_config() {
  lidarwx_task_config_t c;
  lidarwx_task_config_default(&c);
  c.send_status_at_frame_end = 1U;  // as lidarwxd sends it: one status per revolution
  return c;
}

struct Timing {
  std::uint64_t feed_ticks = 0;
  std::uint64_t step_ticks = 0;
  std::uint32_t max_feed_ticks = 0;
  std::uint32_t max_step_ticks = 0;
  std::uint32_t steps = 0;
};

// One pass over the stream. Printing: observer on, everything printed between the calls.
// Measuring (printing false): no observer, a silent sink, the timer read around each call.
bool replay(const Stream& s, bool printing, Timing& timing) {
  const lidarwx_task_config_t config = task_config();
  if (lidarwx_task_init(&g_task, &config, model_of(s)) != LIDARWX_OK) {
    return false;
  }
  if (printing && lidarwx_task_set_frame_observer(&g_task, on_frame, &g_queues) != LIDARWX_OK) {
    return false;
  }
  lidarwx_weather_status_t last{};
  bool have_last = false;
  const std::uint8_t* record = s.records;
  std::uint32_t next = 0;
  const std::int64_t end_us = static_cast<std::int64_t>(s.last_time_us) + kTailUs;
  for (std::int64_t now = 0; now <= end_us; now += kStepUs) {  // bounded by the stream
    while (next < s.count && static_cast<std::int64_t>(le32(record)) <= now) {
      const std::int64_t t = le32(record);
      const std::size_t size = le16(record + 4);
      const std::uint32_t t0 = port_ticks();
      (void)lidarwx_task_feed(&g_task, record + kRecordHeaderSize, size, t);
      const std::uint32_t dt = port_ticks() - t0;
      timing.feed_ticks += dt;
      timing.max_feed_ticks = dt > timing.max_feed_ticks ? dt : timing.max_feed_ticks;
      if (printing) {
        drain(t);
      }
      record += kRecordHeaderSize + ((size + 3U) & ~std::size_t{3});
      ++next;
    }
    const std::uint32_t t0 = port_ticks();
    (void)lidarwx_task_step(&g_task, now, nullptr, nullptr, printing ? on_can : on_can_silent,
                            &g_queues, nullptr);
    const std::uint32_t dt = port_ticks() - t0;
    timing.step_ticks += dt;
    timing.max_step_ticks = dt > timing.max_step_ticks ? dt : timing.max_step_ticks;
    ++timing.steps;
    if (printing) {
      drain(now);
      lidarwx_weather_status_t status{};
      (void)lidarwx_task_status(&g_task, &status);
      if (!have_last || status.state != last.state || status.valid != last.valid ||
          status.weather != last.weather) {
        print_status(now, status);
      }
      last = status;
      have_last = true;
    }
  }
  return true;
}

void print_summary(const Stream& s) {
  lidarwx_weather_status_t status{};
  (void)lidarwx_task_status(&g_task, &status);
  g_out.str("final ");
  print_status(static_cast<std::int64_t>(s.last_time_us) + kTailUs, status);
  lidarwx_task_counters_t c{};
  lidarwx_counters_t d{};
  (void)lidarwx_task_read_counters(&g_task, &d, &c);
  g_out.str("counters steps ").u(c.steps).str(" datagrams ").u(c.datagrams);
  g_out.str(" frames ").u(c.frames).str(" classified ").u(c.frames_classified);
  g_out.str(" status_sent ").u(c.status_frames_sent);
  g_out.str(" quantities_sent ").u(c.quantities_frames_sent);
  g_out.str(" diagnostics_sent ").u(c.diagnostics_frames_sent);
  g_out.str(" missed_slots ").u(c.missed_slots).str(" mismatch ").u(c.model_mismatch_frames);
  g_out.nl();
  g_out.str("decode");
#define LIDARWX_PRINT_COUNTER(name) g_out.str(" " #name " ").u(d.name);
#define LIDARWX_PRINT_CHECK(name, text) g_out.str(" " #name " ").u(d.name);
  LIDARWX_DECODE_COUNTERS(LIDARWX_PRINT_COUNTER, LIDARWX_PRINT_CHECK)
#undef LIDARWX_PRINT_CHECK
#undef LIDARWX_PRINT_COUNTER
  g_out.nl();
  g_out.str("queues frames_lost ").u(g_queues.frames_lost).str(" can_lost ").u(g_queues.can_lost);
  g_out.nl();
}

void print_measure(const Stream& s, const Timing& t, std::size_t stack_task_only) {
  const std::uint64_t ns = port_ns_per_tick();
  // Calibration: a loop of known length, timed like the task calls.
  constexpr std::uint32_t kSpin = 1000000;
  const std::uint32_t c0 = port_ticks();
  port_spin(kSpin);
  const std::uint32_t spin_ticks = port_ticks() - c0;
  const std::uint64_t insns = (t.feed_ticks + t.step_ticks) * ns;
  Out& o = g_out;
  o.str("measure: timer 25 MHz, ").u(ns).str(" ns per tick = instructions under -icount shift=0");
  o.nl();
  o.str("measure: calibration ").u(2ULL * kSpin + 2U).str(" instructions took ").u(spin_ticks);
  o.str(" ticks = ").u(spin_ticks * ns).str(" ns").nl();
  o.str("measure: stream ").str(s.name).str(" packets ").u(s.count).str(" steps ").u(t.steps);
  o.nl();
  o.str("measure: instructions feed ").u(t.feed_ticks * ns).str(" step ").u(t.step_ticks * ns);
  o.str(" total ").u(insns).str(" per_packet ").u(insns / s.count).nl();
  o.str("measure: max instructions one feed ").u(t.max_feed_ticks * ns);
  o.str(" one step ").u(t.max_step_ticks * ns).str(" (+-").u(ns).str(")").nl();
  o.str("measure: stack used ").u(stack_task_only).str(" B without the frame observer, ");
  o.u(port_stack_used()).str(" B with it and the printing, of ").u(port_stack_size());
  o.str(" B painted; lidarwx_task_t ").u(sizeof(lidarwx_task_t)).str(" B, in use ");
  o.u(lidarwx_task_required_size()).str(" B").nl();
}

int run() {
  Stream s;
  if (!open_stream(s)) {
    g_out.str("lidarwx replay: the linked stream is malformed").nl();
    g_out.flush();
    return 1;
  }
  Timing measured;
  std::size_t stack_task_only = 0;
  if (port_can_measure()) {  // first, on a freshly painted stack: the firmware's own path
    if (!replay(s, false, measured)) {
      return 1;
    }
    stack_task_only = port_stack_used();
  }
  g_out.str("lidarwx replay ").str(s.name).str(" model ");
  g_out.str(s.model == 1U ? "vlp16_dual" : "vlp16_strongest").str(" records ").u(s.count);
  g_out.str(" step_us ").i(kStepUs).nl();
  Timing unused;
  if (!replay(s, true, unused)) {
    g_out.str("lidarwx replay: lidarwx_task_init failed").nl();
    g_out.flush();
    return 1;
  }
  print_summary(s);
  if (port_can_measure()) {
    print_measure(s, measured, stack_task_only);
  }
  g_out.str("end").nl();
  g_out.flush();
  return 0;
}

}  // namespace
}  // namespace lidarwx::replay

int main() { return lidarwx::replay::run(); }
