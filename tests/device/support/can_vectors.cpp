// Prints CAN frames packed by the device library for a table of inputs, one JSON object per
// line, for tests/can/test_dbc.py to decode with docs/lidarwx.dbc:
//   {"kind":"config", ...defaults of CanOutputConfig...}
//   {"kind":"status","input":{...WeatherStatus...},"id":N,"extended":B,"data":"HEX"}
//   {"kind":"quantities","input":{...WeatherStatus intervals...},"id":N,"data":"HEX"}
//   {"kind":"diag","page":P,"input":{...DiagnosticCounters...},"id":N,"data":"HEX"}
#include <cstdio>
#include <vector>

#include "lidarwx/can_messages.hpp"

namespace {

using namespace lidarwx;

void print_hex(const CanFrame& f) {
  for (std::uint8_t i = 0; i < f.dlc; ++i) std::printf("%02X", f.data[i]);
}

std::vector<WeatherStatus> status_table() {
  std::vector<WeatherStatus> table;
  WeatherStatus s;
  table.push_back(s);  // INIT, nothing valid
  s.state = SystemState::valid;
  s.valid = true;
  s.weather = WeatherClass::clear;
  s.confidence_q16 = 65535;
  table.push_back(s);
  s.weather = WeatherClass::fog;
  s.confidence_q16 = 49152;
  s.mor_available = true;
  s.mor_m = 85;
  table.push_back(s);
  s.mor_interval_available = true;  // with its interval
  s.mor_low_m = 51;
  s.mor_high_m = 140;
  table.push_back(s);
  s.mor_low_m = 3000;
  s.mor_high_m = 70000;  // saturates on the bus
  table.push_back(s);
  s.mor_interval_available = false;
  s.mor_m = 1048576;  // saturates on the bus
  s.state = SystemState::degraded_input;
  table.push_back(s);
  s = WeatherStatus{};
  s.state = SystemState::valid;
  s.valid = true;
  s.weather = WeatherClass::rain;
  s.confidence_q16 = 40000;
  s.rain_rate_available = true;
  s.rain_rate_q8 = 12 * 256 + 77;  // 12.3 mm/h
  table.push_back(s);
  s.rain_rate_q8 = 65535;
  table.push_back(s);
  s.rain_interval_available = true;
  s.rain_rate_q8 = 12 * 256 + 77;
  s.rain_low_q8 = 5 * 256 + 26;      // 5.1 mm/h
  s.rain_high_q8 = 30 * 256 + 200;   // 30.78 -> 30.8 mm/h
  table.push_back(s);
  s.rain_high_q8 = 65535;
  table.push_back(s);
  s.valid = false;  // the interval is not available without a valid status
  s.state = SystemState::sensor_timeout;
  table.push_back(s);
  s.valid = true;
  s.state = SystemState::valid;
  s.rain_interval_available = false;
  s.rain_rate_available = false;  // model without a rain head
  table.push_back(s);
  for (SystemState st : {SystemState::sensor_timeout, SystemState::model_mismatch,
                         SystemState::fault}) {
    WeatherStatus bad = table[2];
    bad.state = st;
    bad.valid = false;
    table.push_back(bad);
  }
  WeatherStatus unknowable;  // NotAssessable: state valid, weather not valid
  unknowable.state = SystemState::valid;
  unknowable.not_assessable = true;
  unknowable.weather = WeatherClass::not_assessable;
  table.push_back(unknowable);
  unknowable.state = SystemState::degraded_input;
  table.push_back(unknowable);
  for (int i = 0; i < 20; ++i) {  // a sweep, also to run the alive counter past its wrap
    WeatherStatus w;
    w.state = i % 2 ? SystemState::valid : SystemState::degraded_input;
    w.valid = true;
    w.weather = static_cast<WeatherClass>(i % 3);
    w.confidence_q16 = static_cast<std::uint16_t>(i * 3449 + 1);
    w.mor_available = w.weather == WeatherClass::fog;
    w.mor_m = w.mor_available ? i * 517 : 0;
    w.rain_rate_available = w.weather == WeatherClass::rain;
    w.rain_rate_q8 = w.rain_rate_available ? static_cast<std::uint16_t>(i * 1931) : 0;
    w.mor_interval_available = w.mor_available && i % 4 != 0;
    w.mor_low_m = w.mor_m / 2;
    w.mor_high_m = w.mor_m * 2 + 1;
    w.rain_interval_available = w.rain_rate_available && i % 4 != 1;
    w.rain_low_q8 = static_cast<std::uint16_t>(w.rain_rate_q8 / 3);
    w.rain_high_q8 = static_cast<std::uint16_t>(w.rain_rate_q8 + (w.rain_rate_q8 < 40000 ? 7777 : 0));
    table.push_back(w);
  }
  return table;
}

}  // namespace

int main() {
  const CanOutputConfig config;
  std::printf(
      "{\"kind\":\"config\",\"status_id\":%u,\"diag_id\":%u,\"extended\":%s,"
      "\"status_data_id\":%u,\"diag_data_id\":%u,\"data_id_mode\":%u,"
      "\"quantities_id\":%u,\"quantities_data_id\":%u,"
      "\"status_cycle_us\":%lld,\"diag_cycle_us\":%lld}\n",
      config.status_id, config.diagnostics_id, config.extended_ids ? "true" : "false",
      config.status_data_id, config.diagnostics_data_id,
      static_cast<unsigned>(config.data_id_mode), config.quantities_id,
      static_cast<unsigned>(config.quantities_data_id),
      static_cast<long long>(config.status_cycle_us),
      static_cast<long long>(config.diagnostics_cycle_us));
  CanMessageEncoder enc;
  for (const WeatherStatus& s : status_table()) {
    CanFrame f;
    if (enc.encode_status(config, s, f) != Status::ok) return 1;
    std::printf(
        "{\"kind\":\"status\",\"input\":{\"state\":%u,\"valid\":%s,\"not_assessable\":%s,"
        "\"weather\":%u,"
        "\"confidence_q16\":%u,\"mor_available\":%s,\"mor_m\":%d,"
        "\"rain_rate_available\":%s,\"rain_rate_q8\":%u},\"id\":%u,\"extended\":%s,"
        "\"data\":\"",
        static_cast<unsigned>(s.state), s.valid ? "true" : "false",
        s.not_assessable ? "true" : "false", static_cast<unsigned>(s.weather), s.confidence_q16, s.mor_available ? "true" : "false",
        s.mor_m, s.rain_rate_available ? "true" : "false", s.rain_rate_q8, f.id,
        f.extended ? "true" : "false");
    print_hex(f);
    std::printf("\"}\n");
  }
  for (const WeatherStatus& s : status_table()) {
    CanFrame f;
    if (enc.encode_quantities(config, s, f) != Status::ok) return 1;
    std::printf(
        "{\"kind\":\"quantities\",\"input\":{\"valid\":%s,\"mor_available\":%s,"
        "\"mor_interval_available\":%s,\"mor_low_m\":%d,\"mor_high_m\":%d,"
        "\"rain_rate_available\":%s,\"rain_interval_available\":%s,\"rain_low_q8\":%u,"
        "\"rain_high_q8\":%u},\"id\":%u,\"extended\":%s,\"data\":\"",
        s.valid ? "true" : "false", s.mor_available ? "true" : "false",
        s.mor_interval_available ? "true" : "false", s.mor_low_m, s.mor_high_m,
        s.rain_rate_available ? "true" : "false", s.rain_interval_available ? "true" : "false",
        s.rain_low_q8, s.rain_high_q8, f.id, f.extended ? "true" : "false");
    print_hex(f);
    std::printf("\"}\n");
  }
  for (std::uint32_t k = 0; k < 3; ++k) {
    DiagnosticCounters c;
    c.datagrams = 70000U * (k + 1U) + 17U;
    c.missing_packets = 123U + k;
    c.malformed_datagrams = 300U + k;
    c.frames = 9000U + k;
    c.incomplete_frames = 12U * k;
    c.loss_permille = static_cast<std::uint16_t>(37U + 100U * k);
    c.frames_classified = 8990U + k;
    c.roi_points = k == 2 ? 80000U : 4321U + k;
    c.saturated_features = static_cast<std::uint8_t>(k);
    c.deadline_misses = 2U + k;
    c.can_send_busy = 5U * k;
    c.can_send_failed = k;
    c.datagram_budget_exhausted = 65536U + k;
    c.frames_superseded = k;
    c.model_check = static_cast<std::uint8_t>(k == 2 ? 255 : 8 * k);
    c.timeline_resyncs = 65539U + 7U * k;
    c.reordered_packets = 40U + k;
    c.output_faults = static_cast<std::uint8_t>(k % 4U);
    c.not_assessable_frames = 65540U + 3U * k;
    // 12.5 rounds to 13; 5000 saturates at 4095; 0.
    c.last_novelty_distance_q16 = k == 0 ? 819200 : (k == 1 ? 5000 << 16 : 0);
    c.last_novelty_reason = static_cast<std::uint8_t>(k % 3U);
    c.last_novelty_feature = static_cast<std::uint8_t>(7U * k + 1U);
    for (std::uint8_t p = 0; p < kDiagPageCount; ++p) {
      CanFrame f;
      if (enc.encode_diagnostics(config, c, f) != Status::ok) return 1;
      std::printf(
          "{\"kind\":\"diag\",\"page\":%u,\"input\":{\"datagrams\":%u,\"missing_packets\":%u,"
          "\"malformed_datagrams\":%u,\"frames\":%u,\"incomplete_frames\":%u,"
          "\"loss_permille\":%u,\"frames_classified\":%u,\"roi_points\":%u,"
          "\"saturated_features\":%u,\"deadline_misses\":%u,\"can_send_busy\":%u,"
          "\"can_send_failed\":%u,\"datagram_budget_exhausted\":%u,\"frames_superseded\":%u,"
          "\"model_check\":%u,\"timeline_resyncs\":%u,\"reordered_packets\":%u,"
          "\"output_faults\":%u,\"not_assessable_frames\":%u,"
          "\"last_novelty_distance_q16\":%d,\"last_novelty_reason\":%u,"
          "\"last_novelty_feature\":%u},\"id\":%u,\"data\":\"",
          p, c.datagrams, c.missing_packets, c.malformed_datagrams, c.frames,
          c.incomplete_frames, c.loss_permille, c.frames_classified, c.roi_points,
          c.saturated_features, c.deadline_misses, c.can_send_busy, c.can_send_failed,
          c.datagram_budget_exhausted, c.frames_superseded, c.model_check, c.timeline_resyncs,
          c.reordered_packets, c.output_faults, c.not_assessable_frames,
          c.last_novelty_distance_q16, c.last_novelty_reason, c.last_novelty_feature, f.id);
      print_hex(f);
      std::printf("\"}\n");
    }
  }
  return 0;
}
