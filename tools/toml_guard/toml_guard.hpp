// Guard in front of toml++ (Debian 12: 3.3.0) for TOML text from outside. That version
// reaches __builtin_unreachable() -- undefined behaviour -- in its Unicode whitespace test
// for some non-ASCII characters where whitespace may stand (found by fuzz_daemon_config:
// "[\xc7\xbb:"; upstream toml++ issues 190 and 295). TOML allows non-ASCII only inside
// strings and comments, and control characters (but tab and newlines) nowhere, so text with
// a non-ASCII byte anywhere else, or a control character anywhere, is refused here first
// (the fuzzer reached the same spot through a NUL byte).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace lidarwx::toml_guard {

/// The 1-based line of the first non-ASCII byte outside a string or comment (or right
/// after a backslash in a basic string, or after a line-ending backslash of a multi-line
/// one), or of the first control character; 0 when there is none.
std::size_t unsafe_character_line(std::string_view text);

/// Empty when unsafe_character_line() is 0, else "non-ASCII character outside a string or
/// comment, or a control character (line N)".
std::string unsafe_character_message(std::string_view text);

/// Reads a whole file. False with *error = "PATH: cannot open" when it cannot be read.
bool read_text_file(const std::string& path, std::string* text, std::string* error);

}  // namespace lidarwx::toml_guard
