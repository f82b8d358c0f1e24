// Driver for instruction counts per packet under callgrind (tools/scripts/callgrind-per-packet.sh).
//
//   lidarwx_callgrind_packets CASE N [PREPARED]
//        CASE = real | dense_full | dense_roi | floor | floor_dense_full | floor_dense_roi
//   lidarwx_callgrind_packets --client-requests
//
// PREPARED (>= N, default N) packets (the case's 400-packet set, then restamped copies) are
// built and the pipeline configured before the measured region; the region is only the
// loop over the first N packets: process_datagram() without a point buffer, or for `floor` the byte sum of
// each packet (over the real set; floor_dense_full / floor_dense_roi pick another set).
//
// With valgrind/callgrind.h the region is bracketed by CALLGRIND_START_INSTRUMENTATION /
// CALLGRIND_STOP_INSTRUMENTATION (run with --instr-atstart=no); without it the macros are
// no-ops (also with -DLIDARWX_BENCH_NO_CLIENT_REQUESTS) and `--client-requests` prints 0,
// so the script counts the whole process. Either way the script differences two runs that
// prepare the same PREPARED packets, (Ir(N2) - Ir(N1)) / (N2 - N1), which removes start-up
// and set-up costs (identical in both runs) and the instrumentation toggles.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_cases.hpp"
#include "lidarwx/sensor_pipeline.hpp"

#if defined(__has_include) && !defined(LIDARWX_BENCH_NO_CLIENT_REQUESTS)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define LIDARWX_HAVE_CALLGRIND 1
#endif
#endif
#ifndef LIDARWX_HAVE_CALLGRIND
#define LIDARWX_HAVE_CALLGRIND 0
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: lidarwx_callgrind_packets CASE N [PREPARED]\n"
               "       CASE = real | dense_full | dense_roi | floor | floor_dense_full | "
               "floor_dense_roi\n"
               "       lidarwx_callgrind_packets --client-requests\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--client-requests") == 0) {
    std::printf("%d\n", LIDARWX_HAVE_CALLGRIND);
    return 0;
  }
  if (argc != 3 && argc != 4) {
    return usage();
  }
  std::string name = argv[1];
  bool floor = false;
  if (name == "floor") {
    floor = true;
    name = "real";
  } else if (name.rfind("floor_", 0) == 0) {
    floor = true;
    name = name.substr(6);
  }
  lidarwx::bench::Case c{};
  char* end = nullptr;
  const unsigned long count = std::strtoul(argv[2], &end, 10);
  if (!lidarwx::bench::parse_case(name, &c) || end == argv[2] || *end != '\0' || count == 0 ||
      count > 200000) {
    return usage();
  }
  unsigned long prepared = count;
  if (argc == 4) {
    prepared = std::strtoul(argv[3], &end, 10);
    if (end == argv[3] || *end != '\0' || prepared < count || prepared > 200000) {
      return usage();
    }
  }

  std::string error;
  const lidarwx::bench::PacketSet set =
      lidarwx::bench::make_set(c, lidarwx::bench::default_recording_path(), &error);
  if (set.packets.size() < 2) {
    std::fprintf(stderr, "lidarwx_callgrind_packets: %s\n", error.c_str());
    return 1;
  }
  const std::vector<lidarwx::bench::Packet> all = lidarwx::bench::make_sequence(set, prepared);
  const lidarwx::bench::Packet* const first = all.data();
  const lidarwx::bench::Packet* const last = first + count;
  lidarwx::SensorPipeline pipeline;
  if (pipeline.configure(lidarwx::bench::bench_config()) != lidarwx::Status::ok) {
    std::fprintf(stderr, "lidarwx_callgrind_packets: configure failed\n");
    return 1;
  }

  std::uint64_t checksum = 0;
  if (floor) {
    CALLGRIND_START_INSTRUMENTATION;
    for (const lidarwx::bench::Packet* p = first; p != last; ++p) {
      checksum += lidarwx::bench::read_every_byte(p->data(), p->size());
    }
    CALLGRIND_STOP_INSTRUMENTATION;
  } else {
    CALLGRIND_START_INSTRUMENTATION;
    for (const lidarwx::bench::Packet* p = first; p != last; ++p) {
      checksum += pipeline.process_datagram(p->data(), p->size(), lidarwx::kNoHostTime).decoded;
    }
    CALLGRIND_STOP_INSTRUMENTATION;
  }

  const lidarwx::DecodeCounters& k = pipeline.counters();
  if (!floor && (k.data_packets != count || k.timestamp_regressions != 0 ||
                 k.missing_packets != 0)) {
    std::fprintf(stderr,
                 "lidarwx_callgrind_packets: %u of %lu packets decoded, %u regressions, "
                 "%u missing: the count is not valid\n",
                 k.data_packets, count, k.timestamp_regressions, k.missing_packets);
    return 1;
  }
  const lidarwx::bench::SetStats stats = lidarwx::bench::describe(set);
  std::printf("case=%s packets=%lu checksum=%llu frames=%u returns_per_packet=%.1f "
              "roi_returns_per_packet=%.1f\n",
              argv[1], count, static_cast<unsigned long long>(checksum), k.frames,
              stats.returns_per_packet, stats.roi_returns_per_packet);
  return 0;
}
