// Guard in front of toml++ for TOML text from outside. Debian 12's toml++ 3.3.0 reaches
// __builtin_unreachable() -- undefined behaviour -- in its Unicode whitespace test
// (is_non_ascii_horizontal_whitespace) for the code points U+00A1..U+0499,
// U+2C5E..U+3057 (but U+3000) and U+FB26..U+FEFE -- the guard refuses the slightly wider
// U+2C5E..U+30FF and U+F7A6..U+FEFE, as it did before the first range was found to start
// lower (fuzz_daemon_config, U+2CBB) -- and it runs that test wherever
// whitespace may stand: after keys, inside values, after a backslash in a string (found by
// fuzz_daemon_config; upstream toml++ issues 190 and 295). Which of those places a
// character is in depends on toml++'s own parse, so the guard refuses such a character
// anywhere, strings and comments included, and control characters (never valid TOML).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace lidarwx::toml_guard {

/// The 1-based line of the first character toml++ 3.3.0 cannot take safely (a code point
/// in the ranges above, malformed UTF-8, or a control character but tab, CR and LF); 0
/// when there is none.
std::size_t unsafe_character_line(std::string_view text);

/// Empty when unsafe_character_line() is 0, else "character toml++ 3.3.0 cannot read
/// safely (line N): ...".
std::string unsafe_character_message(std::string_view text);

/// Reads a whole file. False with *error = "PATH: cannot open" when it cannot be read.
bool read_text_file(const std::string& path, std::string* text, std::string* error);

}  // namespace lidarwx::toml_guard
