// Internal to src/io: fast tokenizing of one text line (ASCII PLY, XYZ/PWN, OFF, OBJ) without iostreams.
// Numbers go through std::from_chars; a leading '+' is accepted, "nan"/"inf" parse (and are then
// rejected or skipped by the caller), and a number must end at whitespace ("1.5x" is not a number).
#pragma once

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>

namespace ps::detail {

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Quotes a token for an error message ("'abc'", shortened and with control bytes escaped), or says
/// "end of line" for an empty one.
std::string describe_token(std::string_view token);

/// A cursor over one line of text.
class LineCursor {
 public:
  explicit LineCursor(std::string_view line) : begin_(line.data()), p_(line.data()), end_(line.data() + line.size()) {}

  void skip_blanks() {
    while (p_ != end_ && is_blank(*p_)) ++p_;
  }
  /// True when only blanks are left.
  bool at_end() {
    skip_blanks();
    return p_ == end_;
  }
  /// Byte position of the cursor within the line.
  std::size_t column() const { return std::size_t(p_ - begin_); }

  /// The next blank-separated token (empty at the end of the line).
  std::string_view token() {
    skip_blanks();
    const char* s = p_;
    while (p_ != end_ && !is_blank(*p_)) ++p_;
    return {s, std::size_t(p_ - s)};
  }
  /// The token number() or integer() would look at, without consuming it.
  std::string_view peek_token() {
    const char* keep = p_;
    std::string_view t = token();
    p_ = keep;
    return t;
  }

  /// Skips `prefix` when the cursor stands on it (a byte-order mark, a comment marker).
  bool skip_prefix(std::string_view prefix) {
    if (std::size_t(end_ - p_) < prefix.size() || std::string_view(p_, prefix.size()) != prefix) return false;
    p_ += prefix.size();
    return true;
  }
  /// Skips blanks, then `c` when it is next. Returns whether it was.
  bool take(char c) {
    skip_blanks();
    if (p_ == end_ || *p_ != c) return false;
    ++p_;
    return true;
  }

  /// Skips one field: up to `separator` (not consumed) or the end of the line; for separator 0, one
  /// blank-separated token.
  void skip_field(char separator) {
    if (separator == 0) {
      token();
      return;
    }
    while (p_ != end_ && *p_ != separator) ++p_;
  }

  /// Parses the next token as a double. On failure returns false and leaves the cursor on the token.
  /// A number ends at a blank, the end of the line, or `separator` (when not 0: CSV's ',' or ';').
  bool number(double& value, char separator = 0) {
    skip_blanks();
    const char* s = p_;
    if (s != end_ && *s == '+' && s + 1 != end_ && *(s + 1) != '-') ++s;
    auto [ptr, ec] = std::from_chars(s, end_, value);
    if (ptr == s || (ptr != end_ && !is_blank(*ptr) && (separator == 0 || *ptr != separator))) return false;
    if (ec == std::errc::result_out_of_range) value = out_of_range_value(s, ptr);
    else if (ec != std::errc()) return false;
    p_ = ptr;
    return true;
  }
  /// Parses the next token as a (signed, decimal) integer.
  bool integer(std::int64_t& value) {
    skip_blanks();
    const char* s = p_;
    if (s != end_ && *s == '+' && s + 1 != end_ && *(s + 1) != '-') ++s;
    auto [ptr, ec] = std::from_chars(s, end_, value);
    if (ec != std::errc() || ptr == s || (ptr != end_ && !is_blank(*ptr))) return false;
    p_ = ptr;
    return true;
  }

 private:
  // from_chars leaves the value alone on overflow/underflow; strtod says which (HUGE_VAL or 0).
  static double out_of_range_value(const char* s, const char* e) {
    const std::string copy(s, e);
    return std::strtod(copy.c_str(), nullptr);
  }

  const char* begin_;
  const char* p_;
  const char* end_;
};

}  // namespace ps::detail
