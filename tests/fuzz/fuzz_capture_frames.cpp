// libFuzzer target: arbitrary bytes as one captured link-layer frame of every link type.
#include <cstddef>
#include <cstdint>

#include <pcap/pcap.h>

#include "lidarwx/linux/capture_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const int linktype : {DLT_EN10MB, DLT_LINUX_SLL, DLT_LINUX_SLL2, DLT_RAW, DLT_IPV4,
                             DLT_IPV6, DLT_NULL}) {
    lidarwx::host::UdpView udp;
    if (lidarwx::host::extract_udp(data, size, linktype, &udp)) {
      // The payload must lie inside the frame.
      if (udp.payload < data || udp.payload + udp.size > data + size) {
        __builtin_trap();
      }
    }
  }
  return 0;
}
