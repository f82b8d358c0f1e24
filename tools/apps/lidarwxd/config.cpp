// lidarwxd configuration file and range checks.
#include "config.hpp"

#include <arpa/inet.h>

#include <toml++/toml.h>

#include "toml_guard.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "lidarwx/linux/read_file.hpp"

namespace lidarwx::daemon {

namespace {

// A configuration is a few hundred bytes; a larger file is not one (and is not read whole).
constexpr std::size_t kMaxConfigBytes = 1 << 20;

bool is_ip_literal(const std::string& text) {
  in6_addr a6{};
  in_addr a4{};
  return ::inet_pton(AF_INET, text.c_str(), &a4) == 1 ||
         ::inet_pton(AF_INET6, text.c_str(), &a6) == 1;
}

// Reads one optional key of type T. False (with *error) when present with another type.
template <typename T>
bool read_key(const toml::table& t, std::string_view section, std::string_view key, T* out,
              std::string* error) {
  const toml::node* s = t.get(section);
  if (s == nullptr) {
    return true;
  }
  const toml::table* st = s->as_table();
  if (st == nullptr) {
    *error = std::string(section) + ": must be a table";
    return false;
  }
  const toml::node* n = st->get(key);
  if (n == nullptr) {
    return true;
  }
  const std::string name = std::string(section) + "." + std::string(key);
  if constexpr (std::is_same_v<T, std::string>) {
    if (auto v = n->value_exact<std::string>()) {
      *out = *v;
      return true;
    }
    *error = name + ": must be a string";
  } else if constexpr (std::is_same_v<T, bool>) {
    if (auto v = n->value_exact<bool>()) {
      *out = *v;
      return true;
    }
    *error = name + ": must be true or false";
  } else if constexpr (std::is_same_v<T, double>) {
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      *out = *v;
      return true;
    }
    *error = name + ": must be a number";
  } else {
    if (auto v = n->value_exact<std::int64_t>()) {
      *out = *v;
      return true;
    }
    *error = name + ": must be an integer";
  }
  return false;
}

// can.candump_log: one path or an array of paths.
bool read_logs(const toml::table& t, std::vector<std::string>* out, std::string* error) {
  const toml::table* can = t.get_as<toml::table>("can");
  const toml::node* n = can != nullptr ? can->get("candump_log") : nullptr;
  if (n == nullptr) {
    return true;
  }
  if (auto v = n->value_exact<std::string>()) {
    *out = v->empty() ? std::vector<std::string>{} : std::vector<std::string>{*v};
    return true;
  }
  const toml::array* list = n->as_array();
  std::vector<std::string> paths;
  for (std::size_t i = 0; list != nullptr && i < list->size(); ++i) {
    auto v = list->get(i)->value_exact<std::string>();
    if (!v) {
      list = nullptr;
      break;
    }
    paths.push_back(*v);
  }
  if (list == nullptr) {
    *error = "can.candump_log: must be a string or an array of strings";
    return false;
  }
  *out = paths;
  return true;
}

}  // namespace

bool parse_address_port(const std::string& text, std::string* address, std::uint16_t* port) {
  std::string host;
  std::string digits;
  if (!text.empty() && text[0] == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      return false;
    }
    host = text.substr(1, close - 1);
    digits = text.substr(close + 2);
  } else {
    const std::size_t colon = text.rfind(':');
    if (colon == std::string::npos || text.find(':') != colon) {
      return false;
    }
    host = text.substr(0, colon);
    digits = text.substr(colon + 1);
  }
  if (host.empty() || digits.empty() || digits.size() > 5 ||
      digits.find_first_not_of("0123456789") != std::string::npos || !is_ip_literal(host)) {
    return false;
  }
  const unsigned long p = std::stoul(digits);
  if (p > 65535) {
    return false;
  }
  *address = host;
  *port = static_cast<std::uint16_t>(p);
  return true;
}

namespace {

std::string parse_error_text(const std::string& path, const toml::parse_error& e) {
  return path + ": " + std::string(e.description()) + " (line " +
         std::to_string(e.source().begin.line) + ")";
}

bool apply_config_table(const toml::table& t, const std::string& path, DaemonConfig* config,
                        std::string* error);

}  // namespace

bool load_config_file(const std::string& path, DaemonConfig* config, std::string* error) {
  std::string text;
  if (!host::read_small_file(path, kMaxConfigBytes + 1, "configuration file", &text, error)) {
    return false;
  }
  if (text.size() > kMaxConfigBytes) {
    *error = path + ": larger than 1 MiB, not a configuration file";
    return false;
  }
  return load_config_text(text, path, config, error);
}

bool load_config_text(std::string_view text, const std::string& origin, DaemonConfig* config,
                      std::string* error) {
  if (const std::string why = toml_guard::unsafe_character_message(text); !why.empty()) {
    *error = origin + ": " + why;
    return false;
  }
  toml::table t;
  try {
    t = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    *error = parse_error_text(origin, e);
    return false;
  }
  return apply_config_table(t, origin, config, error);
}

namespace {

bool apply_config_table(const toml::table& t, const std::string& path, DaemonConfig* config,
                        std::string* error) {
  auto fail = [&](const std::string& why) {
    *error = path + ": " + why;
    return false;
  };
  // Unknown sections and keys are errors: a typo must not silently keep a default.
  static const std::pair<const char*, std::vector<const char*>> known[] = {
      {"input", {"udp", "sensor_address", "return_mode", "receive_buffer_bytes", "reorder_depth"}},
      {"model", {"file"}},
      {"can", {"interface", "candump_log", "status_id", "diagnostics_id", "status_data_id",
               "diagnostics_data_id", "quantities_id", "quantities_data_id", "cycle_ms",
               "frame_sync"}},
      {"tracker", {"timeout_ms", "evidence_max_loss_permille"}},
      {"executive", {"step_ms", "fifo_priority", "mlock", "wake_on_packet"}},
      {"daemon", {"max_runtime_s", "quiet"}},
  };
  for (const auto& [key, node] : t) {
    const std::string_view name = key.str();  // clang: lambdas cannot capture bindings
    const auto* section = std::find_if(std::begin(known), std::end(known),
                                       [name](const auto& k) { return name == k.first; });
    if (section == std::end(known)) {
      return fail(std::string(key.str()) + ": unknown section");
    }
    if (const toml::table* st = node.as_table()) {
      for (const auto& [sub, value] : *st) {
        (void)value;
        bool found = false;
        for (const char* k : section->second) {
          found = found || sub.str() == k;
        }
        if (!found) {
          return fail(std::string(key.str()) + "." + std::string(sub.str()) + ": unknown key");
        }
      }
    }
  }
  DaemonConfig c = *config;
  std::string why;
  std::string udp;
  const bool ok =
      read_key(t, "input", "udp", &udp, &why) &&
      read_key(t, "input", "sensor_address", &c.sensor_address, &why) &&
      read_key(t, "input", "return_mode", &c.return_mode, &why) &&
      read_key(t, "input", "receive_buffer_bytes", &c.receive_buffer_bytes, &why) &&
      read_key(t, "model", "file", &c.model_file, &why) &&
      read_key(t, "can", "interface", &c.can_interface, &why) &&
      read_logs(t, &c.candump_logs, &why) &&
      read_key(t, "can", "status_id", &c.status_id, &why) &&
      read_key(t, "can", "diagnostics_id", &c.diagnostics_id, &why) &&
      read_key(t, "can", "status_data_id", &c.status_data_id, &why) &&
      read_key(t, "can", "diagnostics_data_id", &c.diagnostics_data_id, &why) &&
      read_key(t, "can", "quantities_id", &c.quantities_id, &why) &&
      read_key(t, "can", "quantities_data_id", &c.quantities_data_id, &why) &&
      read_key(t, "can", "cycle_ms", &c.cycle_ms, &why) &&
      read_key(t, "can", "frame_sync", &c.frame_sync, &why) &&
      read_key(t, "input", "reorder_depth", &c.reorder_depth, &why) &&
      read_key(t, "tracker", "timeout_ms", &c.timeout_ms, &why) &&
      read_key(t, "tracker", "evidence_max_loss_permille", &c.evidence_max_loss_permille, &why) &&
      read_key(t, "executive", "step_ms", &c.step_ms, &why) &&
      read_key(t, "executive", "fifo_priority", &c.fifo_priority, &why) &&
      read_key(t, "executive", "mlock", &c.mlock, &why) &&
      read_key(t, "executive", "wake_on_packet", &c.wake_on_packet, &why) &&
      read_key(t, "daemon", "max_runtime_s", &c.max_runtime_s, &why) &&
      read_key(t, "daemon", "quiet", &c.quiet, &why);
  if (!ok) {
    return fail(why);
  }
  if (!udp.empty() && !parse_address_port(udp, &c.udp_address, &c.udp_port)) {
    return fail("input.udp: must be ADDR:PORT with an IP literal, e.g. 0.0.0.0:2368");
  }
  if (!validate_config(c, &why)) {
    return fail(why);
  }
  *config = c;
  return true;
}

}  // namespace

bool validate_config(const DaemonConfig& c, std::string* error) {
  auto fail = [&](const char* why) {
    *error = why;
    return false;
  };
  if (!c.sensor_address.empty() && !is_ip_literal(c.sensor_address)) {
    return fail("input.sensor_address: must be an IPv4 or IPv6 literal");
  }
  if (c.return_mode != "dual" && c.return_mode != "strongest") {
    return fail("input.return_mode: must be dual or strongest");
  }
  if (c.receive_buffer_bytes < 0 || c.receive_buffer_bytes > (1LL << 30)) {
    return fail("input.receive_buffer_bytes: must be 0..1073741824");
  }
  if (c.status_id < 0 || c.status_id > 0x7FF) {
    return fail("can.status_id: must be 0..0x7FF");
  }
  if (c.diagnostics_id < 0 || c.diagnostics_id > 0x7FF) {
    return fail("can.diagnostics_id: must be 0..0x7FF");
  }
  if (c.diagnostics_id == c.status_id) {
    return fail("can.diagnostics_id: must differ from can.status_id");
  }
  if (c.status_data_id < 0 || c.status_data_id > 0xFFFF) {
    return fail("can.status_data_id: must be 0..0xFFFF");
  }
  if (c.diagnostics_data_id < 0 || c.diagnostics_data_id > 0xFFFF) {
    return fail("can.diagnostics_data_id: must be 0..0xFFFF");
  }
  if (c.diagnostics_data_id == c.status_data_id) {
    return fail("can.diagnostics_data_id: must differ from can.status_data_id");
  }
  if (c.quantities_id < 0 || c.quantities_id > 0x7FF) {
    return fail("can.quantities_id: must be 0..0x7FF");
  }
  if (c.quantities_id == c.status_id || c.quantities_id == c.diagnostics_id) {
    return fail("can.quantities_id: must differ from can.status_id and can.diagnostics_id");
  }
  if (c.quantities_data_id < 0 || c.quantities_data_id > 0xFFFF) {
    return fail("can.quantities_data_id: must be 0..0xFFFF");
  }
  if (c.quantities_data_id == c.status_data_id || c.quantities_data_id == c.diagnostics_data_id) {
    return fail("can.quantities_data_id: must differ from the other two data ids");
  }
  if (c.cycle_ms < 10 || c.cycle_ms > 10000) {
    return fail("can.cycle_ms: must be 10..10000");
  }
  if (c.timeout_ms < 10 || c.timeout_ms > 60000) {
    return fail("tracker.timeout_ms: must be 10..60000");
  }
  if (c.reorder_depth < 0 || c.reorder_depth > kMaxReorderDepth) {
    return fail("input.reorder_depth: must be 0..2");
  }
  if (c.evidence_max_loss_permille < 0 || c.evidence_max_loss_permille > 999) {
    return fail("tracker.evidence_max_loss_permille: must be 0..999");
  }
  if (c.step_ms < 1 || c.step_ms > 100 || c.step_ms > c.cycle_ms) {
    return fail("executive.step_ms: must be 1..100 and at most can.cycle_ms");
  }
  if (c.fifo_priority < 0 || c.fifo_priority > 99) {
    return fail("executive.fifo_priority: must be 0..99");
  }
  for (std::size_t i = 0; i < c.candump_logs.size(); ++i) {
    if (c.candump_logs[i].empty()) {
      return fail("can.candump_log: a path must not be empty");
    }
    if (std::find(c.candump_logs.begin(), c.candump_logs.begin() + static_cast<long>(i),
                  c.candump_logs[i]) != c.candump_logs.begin() + static_cast<long>(i)) {
      return fail("can.candump_log: the same log is given twice");
    }
  }
  if (c.candump_logs.size() > kMaxCandumpLogs) {
    return fail("can.candump_log: at most 4 logs");
  }
  if (!(c.max_runtime_s >= 0) || c.max_runtime_s > 1e7) {
    return fail("daemon.max_runtime_s: must be 0..10000000");
  }
  return true;
}

CyclicTaskConfig task_config(const DaemonConfig& c) {
  CyclicTaskConfig t;
  t.can.status_id = static_cast<std::uint32_t>(c.status_id);
  t.can.diagnostics_id = static_cast<std::uint32_t>(c.diagnostics_id);
  t.can.status_data_id = static_cast<std::uint16_t>(c.status_data_id);
  t.can.diagnostics_data_id = static_cast<std::uint16_t>(c.diagnostics_data_id);
  t.can.quantities_id = static_cast<std::uint32_t>(c.quantities_id);
  t.can.quantities_data_id = static_cast<std::uint16_t>(c.quantities_data_id);
  t.can.status_cycle_us = c.cycle_ms * 1000;
  t.can.diagnostics_cycle_us = c.cycle_ms * 1000;
  t.send_status_at_frame_end = c.frame_sync;
  t.tracker.sensor_timeout_us = c.timeout_ms * 1000;
  t.tracker.evidence_max_loss_permille = static_cast<std::uint16_t>(c.evidence_max_loss_permille);
  t.pipeline.reorder_depth = static_cast<std::uint8_t>(c.reorder_depth);
  // 1508 packets/s in dual mode: a step of step_ms sees ~1.5 * step_ms of them; leave 4x.
  const std::int64_t budget = 8 * c.step_ms + 32;
  t.max_datagrams_per_step =
      static_cast<std::uint16_t>(budget > kMaxDatagramsPerStepLimit ? kMaxDatagramsPerStepLimit
                                                                   : budget);
  return t;
}

}  // namespace lidarwx::daemon
