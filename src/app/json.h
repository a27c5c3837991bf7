// JSON string quoting for the one-line summaries the commands print.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace ps::app {

/// `s` as a JSON string literal, quotes included (control characters and non-ASCII bytes escaped as
/// \u00XX byte by byte, so any file name prints as valid JSON).
inline std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += char(c);
    } else if (c < 0x20 || c >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out + "\"";
}

}  // namespace ps::app
