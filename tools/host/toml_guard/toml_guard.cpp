// Characters Debian's toml++ cannot take safely (see toml_guard.hpp).
#include "toml_guard.hpp"

#include <fstream>
#include <iterator>

namespace lidarwx::toml_guard {

namespace {

bool is_control(unsigned char u) {
  return (u < 0x20U && u != '\t' && u != '\n' && u != '\r') || u == 0x7FU;
}

// The code points whose whitespace test in toml++ 3.3.0 ends in __builtin_unreachable()
// (U+00A1..U+0499, U+2C5E..U+3057 but U+3000, U+FB26..U+FEFE), with some margin.
bool reaches_unreachable(char32_t c) {
  return (c >= 0xA1 && c <= 0x499) || (c >= 0x2C5E && c <= 0x30FF && c != 0x3000) ||
         (c >= 0xF7A6 && c <= 0xFEFE);
}

// One UTF-8 sequence at text[*i] (a lead byte >= 0x80); false when malformed. Advances *i
// to its last byte.
bool decode(std::string_view text, std::size_t* i, char32_t* out) {
  const auto lead = static_cast<unsigned char>(text[*i]);
  std::size_t extra = 0;
  char32_t c = 0;
  if ((lead & 0xE0U) == 0xC0U) {
    extra = 1;
    c = lead & 0x1FU;
  } else if ((lead & 0xF0U) == 0xE0U) {
    extra = 2;
    c = lead & 0x0FU;
  } else if ((lead & 0xF8U) == 0xF0U) {
    extra = 3;
    c = lead & 0x07U;
  } else {
    return false;
  }
  if (extra >= text.size() - *i) {
    return false;  // truncated
  }
  for (std::size_t k = 1; k <= extra; ++k) {
    const auto b = static_cast<unsigned char>(text[*i + k]);
    if ((b & 0xC0U) != 0x80U) {
      return false;
    }
    c = (c << 6U) | (b & 0x3FU);
  }
  *i += extra;
  *out = c;
  return true;
}

}  // namespace

std::size_t unsafe_character_line(std::string_view text) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto u = static_cast<unsigned char>(text[i]);
    if (u == '\n') {
      ++line;
    } else if (is_control(u)) {
      return line;
    } else if (u >= 0x80U) {
      char32_t c = 0;
      if (!decode(text, &i, &c) || reaches_unreachable(c)) {
        return line;
      }
    }
  }
  return 0;
}

std::string unsafe_character_message(std::string_view text) {
  const std::size_t line = unsafe_character_line(text);
  return line == 0 ? std::string{}
                   : "character toml++ 3.3.0 cannot read safely (line " + std::to_string(line) +
                         "): a control character, malformed UTF-8, or one of U+00A1..U+0499, "
                         "U+2C5E..U+30FF, U+F7A6..U+FEFE";
}

bool read_text_file(const std::string& path, std::string* text, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  text->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *error = path + ": cannot read";
    return false;
  }
  return true;
}

}  // namespace lidarwx::toml_guard
