// Guard in front of toml++ (Debian 12: 3.3.0) for TOML text from outside. That version
// reaches __builtin_unreachable() -- undefined behaviour -- in its Unicode whitespace test
// for some non-ASCII characters where whitespace may stand (found by fuzz_daemon_config:
// "[\xc7\xbb:"; upstream toml++ issues 190 and 295). TOML allows non-ASCII only inside
// strings and comments, so text with a non-ASCII byte anywhere else is refused here first.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace lidarwx::toml_guard {

/// The 1-based line of the first non-ASCII byte outside a string or comment, or right
/// after a line-ending backslash of a multi-line basic string; 0 when there is none.
std::size_t unsafe_non_ascii_line(std::string_view text);

/// Reads a whole file. False with *error = "PATH: cannot open" when it cannot be read.
bool read_text_file(const std::string& path, std::string* text, std::string* error);

}  // namespace lidarwx::toml_guard
