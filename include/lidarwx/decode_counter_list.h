/* The pipeline's data-fault and progress counters, listed once. C99 and C++: the C API
 * (lidarwx_c.h) includes it too. Everything that names the counters is generated from
 * this list: the C++ struct lidarwx::DecodeCounters, the C struct lidarwx_counters_t and
 * its copy, the layout-check outcomes lidarwx::vlp16::PacketCheck with their names and
 * their counting, the "malformed" sum, and lidarwxd's print-out. Adding a counter is one
 * line here.
 *
 * LIDARWX_DECODE_COUNTERS(COUNTER, CHECK), in field order:
 *   COUNTER(name)        a counter;
 *   CHECK(name, text)    a counter that is also a PacketCheck outcome refusing a datagram
 *                        (text: its name for logs); their sum is "malformed".
 * Every counter is a uint32, monotonic and saturating. */
#ifndef LIDARWX_DECODE_COUNTER_LIST_H
#define LIDARWX_DECODE_COUNTER_LIST_H

#define LIDARWX_DECODE_COUNTERS(COUNTER, CHECK)                                              \
  COUNTER(datagrams) /* every call of process_datagram() */                                  \
  /* Accepted onto the timeline: decoded at once, or held in the reorder window and          \
     decoded in order by a later call, release_held() or flush(). */                         \
  COUNTER(data_packets)                                                                      \
  COUNTER(position_packets) /* 512-byte telemetry datagrams, ignored */                      \
  CHECK(wrong_size, "wrong datagram size")                                                   \
  CHECK(bad_block_flag, "bad block flag")                                                    \
  CHECK(bad_azimuth, "azimuth >= 36000")                                                     \
  /* return-mode byte unknown and no mode configured */                                      \
  CHECK(unknown_return_mode, "unknown return mode")                                          \
  /* the byte names a valid mode other than the configured one */                            \
  CHECK(return_mode_mismatch, "return mode differs from configuration")                      \
  /* a block-to-block step that is negative or above the limit */                            \
  CHECK(non_monotonic_azimuth, "non-monotonic azimuth")                                      \
  /* dual mode: the two blocks of a pair disagree on azimuth */                              \
  CHECK(dual_pair_mismatch, "dual-return pair azimuths differ")                              \
  /* top-of-hour microseconds >= 3.6e9 */                                                    \
  CHECK(bad_timestamp, "timestamp >= 1 hour")                                                \
  /* Skipped off the timeline: a duplicate, a packet older than the last decoded one or      \
     beyond kMaxForwardGapUs, including the first kResyncPackets - 1 of a fresh timeline. */ \
  COUNTER(timestamp_regressions)                                                             \
  COUNTER(awaiting_detection) /* skipped while the sensor model is undecided */              \
  COUNTER(unsupported_sensor) /* skipped: detected or stamped as non-VLP-16 */               \
  COUNTER(missing_packets)    /* inferred from timestamp gaps on a timeline */               \
  COUNTER(frames)                                                                            \
  COUNTER(incomplete_frames)                                                                 \
  COUNTER(overlong_frames)                                                                   \
  COUNTER(points_refused)    /* the caller's point buffer was full */                        \
  COUNTER(timeline_resyncs)  /* sustained timestamp jumps: a fresh timeline begun */         \
  COUNTER(reordered_packets) /* late packets accepted inside the reorder window */           \
  /* Data packets whose product byte (offset 1205) names no sensor (e.g. 0x00, 0xFF):        \
     still decoded as the configured sensor, or as the one their packet timing shows. */     \
  COUNTER(unknown_product)                                                                   \
  /* 512 bytes, but not laid out as a position packet: malformed, skipped */                 \
  CHECK(bad_position_packet, "512 bytes but no position packet layout")

#endif /* LIDARWX_DECODE_COUNTER_LIST_H */
