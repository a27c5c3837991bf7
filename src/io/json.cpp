// Recursive-descent JSON parser after RFC 8259 (strings with escapes incl. \uXXXX and surrogate pairs,
// numbers via from_chars, depth-limited so hostile input cannot overflow the stack).
#include "io/json.h"

#include "io/input_error.h"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace ps {
namespace {

class Parser {
 public:
  Parser(const std::string& text, const std::string& source) : s_(text), source_(source) {}

  JsonValue document() {
    JsonValue v = value(0);
    space();
    if (i_ != s_.size()) fail("end of input after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& expected) const {
    std::uint64_t line = 1;
    for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) line += s_[k] == '\n';
    throw InputError(source_, i_, line, "expected " + expected);
  }
  void space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    space();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("'") + c + "'");
  }
  bool word(const char* w) {
    const std::size_t n = std::char_traits<char>::length(w);
    if (s_.compare(i_, n, w) == 0) {
      i_ += n;
      return true;
    }
    return false;
  }

  JsonValue value(int depth) {
    if (depth > 256) fail("nesting shallower than 256 levels");
    space();
    if (i_ >= s_.size()) fail("a value");
    const char c = s_[i_];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') return JsonValue(string());
    if (word("true")) return JsonValue(true);
    if (word("false")) return JsonValue(false);
    if (word("null")) return JsonValue();
    return JsonValue(number());
  }

  JsonValue object(int depth) {
    expect('{');
    JsonValue::Object o;
    if (eat('}')) return JsonValue(std::move(o));
    do {
      space();
      if (i_ >= s_.size() || s_[i_] != '"') fail("a string key");
      std::string key = string();
      expect(':');
      o[key] = value(depth + 1);
    } while (eat(','));
    expect('}');
    return JsonValue(std::move(o));
  }

  JsonValue array(int depth) {
    expect('[');
    JsonValue::Array a;
    if (eat(']')) return JsonValue(std::move(a));
    do a.push_back(value(depth + 1));
    while (eat(','));
    expect(']');
    return JsonValue(std::move(a));
  }

  double number() {
    double d = 0.0;
    const char* begin = s_.data() + i_;
    const auto [end, ec] = std::from_chars(begin, s_.data() + s_.size(), d);
    if (ec != std::errc() || end == begin) fail("a value (number, string, object, array, true, false or null)");
    i_ += std::size_t(end - begin);
    return d;
  }

  static void utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
      out += char(cp);
    } else if (cp < 0x800) {
      out += char(0xC0 | (cp >> 6));
      out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += char(0xE0 | (cp >> 12));
      out += char(0x80 | ((cp >> 6) & 0x3F));
      out += char(0x80 | (cp & 0x3F));
    } else {
      out += char(0xF0 | (cp >> 18));
      out += char(0x80 | ((cp >> 12) & 0x3F));
      out += char(0x80 | ((cp >> 6) & 0x3F));
      out += char(0x80 | (cp & 0x3F));
    }
  }

  std::uint32_t hex4() {
    if (i_ + 4 > s_.size()) fail("four hex digits");
    std::uint32_t v = 0;
    const auto [end, ec] = std::from_chars(s_.data() + i_, s_.data() + i_ + 4, v, 16);
    if (ec != std::errc() || end != s_.data() + i_ + 4) fail("four hex digits");
    i_ += 4;
    return v;
  }

  std::string string() {
    ++i_;  // opening quote
    std::string out;
    while (true) {
      if (i_ >= s_.size()) fail("a closing '\"'");
      const char c = s_[i_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("no control characters inside a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) fail("an escape character");
      switch (s_[i_++]) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          std::uint32_t cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && word("\\u")) {
            const std::uint32_t lo = hex4();
            if (lo >= 0xDC00 && lo < 0xE000) cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          utf8(out, cp);
          break;
        }
        default: --i_; fail("a valid escape (\\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX)");
      }
    }
  }

  const std::string& s_;
  const std::string& source_;
  std::size_t i_ = 0;
};

}  // namespace

std::string json_string(std::string_view s) {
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

const JsonValue* JsonValue::find(const std::string& key) const {
  if (!is_object()) return nullptr;
  const auto& o = as_object();
  const auto it = o.find(key);
  return it == o.end() ? nullptr : &it->second;
}

JsonValue parse_json(const std::string& text, const std::string& source) { return Parser(text, source).document(); }

JsonValue read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "a readable JSON file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_json(ss.str(), path);
}

}  // namespace ps
