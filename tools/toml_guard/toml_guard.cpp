// Non-ASCII bytes outside TOML strings and comments (see toml_guard.hpp).
#include "toml_guard.hpp"

#include <fstream>
#include <iterator>

namespace lidarwx::toml_guard {

namespace {

bool is_ascii(char c) { return static_cast<unsigned char>(c) < 0x80U; }

bool is_control(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (u < 0x20U && c != '\t' && c != '\n' && c != '\r') || u == 0x7FU;
}

bool starts_with(std::string_view text, std::size_t i, std::string_view what) {
  return text.compare(i, what.size(), what) == 0;
}

}  // namespace

std::size_t unsafe_character_line(std::string_view text) {
  enum class In { code, comment, basic, literal, ml_basic, ml_literal };
  In in = In::code;
  std::size_t line = 1;
  bool after_line_continuation = false;  // ml_basic: "\" then only whitespace so far
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
    }
    if (is_control(c)) {
      return line;  // never valid TOML, in a string or not
    }
    if (after_line_continuation) {
      if (!is_ascii(c)) {
        return line;
      }
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
        continue;
      }
      after_line_continuation = false;
    }
    switch (in) {
      case In::code:
        if (!is_ascii(c)) {
          return line;
        }
        if (c == '#') {
          in = In::comment;
        } else if (starts_with(text, i, "\"\"\"")) {
          in = In::ml_basic;
          i += 2;
        } else if (starts_with(text, i, "'''")) {
          in = In::ml_literal;
          i += 2;
        } else if (c == '"') {
          in = In::basic;
        } else if (c == '\'') {
          in = In::literal;
        }
        break;
      case In::comment:
        if (c == '\n') {
          in = In::code;
        }
        break;
      case In::basic:
        if (c == '\\') {
          if (i + 1 < text.size() && !is_ascii(text[i + 1])) {
            return line;  // no escape takes a non-ASCII character; toml++ tests it as space
          }
          ++i;  // the escaped character; a newline here is an error toml++ reports
          line += i < text.size() && text[i] == '\n' ? 1U : 0U;
        } else if (c == '"' || c == '\n') {
          in = In::code;
        }
        break;
      case In::literal:
        if (c == '\'' || c == '\n') {
          in = In::code;
        }
        break;
      case In::ml_basic:
        if (c == '\\') {
          const char next = i + 1 < text.size() ? text[i + 1] : '\0';
          if (!is_ascii(next)) {
            return line;  // as in a basic string
          }
          if (next == ' ' || next == '\t' || next == '\r' || next == '\n') {
            after_line_continuation = true;
          } else {
            ++i;  // an escape: the escaped character is not the string's end
          }
        } else if (starts_with(text, i, "\"\"\"")) {
          in = In::code;
          i += 2;
        }
        break;
      case In::ml_literal:
        if (starts_with(text, i, "'''")) {
          in = In::code;
          i += 2;
        }
        break;
    }
  }
  return 0;
}

std::string unsafe_character_message(std::string_view text) {
  const std::size_t line = unsafe_character_line(text);
  return line == 0 ? std::string{}
                   : "non-ASCII character outside a string or comment, or a control character "
                     "(line " + std::to_string(line) + ")";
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
