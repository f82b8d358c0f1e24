// Error convention of the whole library, stated once:
//  * Calls that can fail return a [[nodiscard]] lidarwx::Status. Nothing throws.
//  * Every other outcome type is [[nodiscard]] too, so no result is dropped unread:
//    DatagramOutcome (SensorPipeline::process_datagram), vlp16::PacketCheck (the layout
//    check), ModelCheck (a model against its identity), CanSendResult (a CAN sink).
//  * Outputs are references; a pointer parameter is an input buffer or an optional
//    counter that may be null (said where it is). Null pointers belong to the C API.
//  * An internal invariant that no input can break is a LIDARWX_ASSERT (assert.hpp).
//  * Faults in the *data* (malformed packets, full buffers, packet gaps) are never
//    failures of a call: they are counted in monotonic saturating counters that
//    the owning object exposes (see DecodeCounters), and the offending input is skipped.
#pragma once

#include <cstdint>

namespace lidarwx {

enum class [[nodiscard]] Status : std::uint8_t{
    ok = 0,
    invalid_argument,  ///< a configuration value is out of its documented range
    buffer_full,       ///< a fixed-capacity container refused an element (also counted)
    unsupported,       ///< valid input the library does not handle (e.g. HDL-32E data)
};

/// Human-readable name of a status, for logs. Never returns null.
const char* to_string(Status status);

}  // namespace lidarwx
