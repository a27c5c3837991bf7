// Error-message helpers for the text tokenizer (see text_scan.h).
#include "io/text_scan.h"

namespace ps::detail {

std::string describe_token(std::string_view token) {
  if (token.empty()) return "end of line";
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < token.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += char(c);
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (token.size() > kMax) out += "...";
  return out + "'";
}

}  // namespace ps::detail
