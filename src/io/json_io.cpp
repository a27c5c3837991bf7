// nlohmann::json behind the readers' error contract: parse errors become InputError with the byte offset
// nlohmann reports, and JsonField turns every missing member, short array or wrong type into a message
// naming the file and the key path.
#include "io/json_io.h"

#include "io/input_error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace ps {
namespace {

using nlohmann::json;

// What is at a field, for "found ...": scalars with their value (strings cut short), containers by kind.
std::string describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    case json::value_t::string: {
      const std::string& s = v.get_ref<const std::string&>();
      if (s.size() <= 40) return "the string " + json_text(s);
      // Cut at a character boundary (not inside a UTF-8 sequence), so that json_text keeps the text.
      std::size_t cut = 40;
      while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
      return "the string " + json_text(s.substr(0, cut)) + "...";
    }
    case json::value_t::array:
      return "an array of " + std::to_string(v.size()) + " elements";
    case json::value_t::object:
      return "an object";
    case json::value_t::binary:
      return "binary data";
    case json::value_t::discarded:
      return "a discarded value";
    default:
      return "the number " + v.dump();
  }
}

}  // namespace

json json_from_text(std::string_view text, const std::string& source) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // e.byte counts from 1 (text.size() + 1 at the end of the input); offsets here count from 0.
    const std::uint64_t offset = std::min<std::uint64_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    std::uint64_t line = 1;
    for (std::size_t k = 0; k < offset; ++k) line += text[k] == '\n';
    // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 2: <what went wrong>";
    // the position is said by InputError, the rest is what the parser expected.
    std::string what = e.what();
    const std::size_t column = what.find(", column ");
    const std::size_t colon = column == std::string::npos ? std::string::npos : what.find(": ", column);
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw InputError(source, offset, line, "expected valid JSON: " + what);
  } catch (const json::exception& e) {
    // Raised while parsing without a position: out_of_range.406, a number too large for a double
    // ("99E999999"; found by fuzz_camera). "[json.exception.out_of_range.406] number overflow ...".
    std::string what = e.what();
    if (const std::size_t close = what.find("] "); what.rfind("[json.exception.", 0) == 0 && close != std::string::npos)
      what = what.substr(close + 2);
    throw InputError(source, "expected valid JSON: " + what);
  }
}

json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "a readable JSON file");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError(path, 0, 0, "a readable JSON file (reading failed)");
  return json_from_text(text, path);
}

JsonField::JsonField(const json& doc, std::string file) : value_(&doc), file_(std::move(file)) {}

JsonField::JsonField(const json* value, const JsonField& parent, std::string step, std::string absent)
    : value_(value), file_(parent.file_), path_(parent.path_ + step), absent_(std::move(absent)) {}

std::string JsonField::where() const {
  return path_.empty() ? "the top level" : "key " + path_;
}

void JsonField::fail(const std::string& expected) const {
  const std::string found = value_ ? describe(*value_) : "nothing (" + absent_ + ")";
  throw InputError(file_, where() + ": expected " + expected + ", found " + found);
}

const json& JsonField::require(const char* expected, bool ok) const {
  if (!value_ || !ok) fail(expected);
  return *value_;
}

const json& JsonField::value() const {
  return require("a value", true);
}

JsonField JsonField::operator[](std::string_view key) const {
  const auto& object = require("an object", value_ && value_->is_object());
  const auto it = object.find(key);
  const std::string name = json_text(std::string(key));
  return JsonField(it == object.end() ? nullptr : &*it, *this, path_.empty() ? name : "." + name, "no member " + name);
}

JsonField JsonField::operator[](std::size_t index) const {
  const auto& array = require("an array", value_ && value_->is_array());
  return JsonField(index < array.size() ? &array[index] : nullptr, *this, "[" + std::to_string(index) + "]",
                   "the array has " + std::to_string(array.size()) + " elements");
}

std::size_t JsonField::size() const {
  return require("an array", value_ && value_->is_array()).size();
}

double JsonField::number() const {
  return require("a number", value_ && value_->is_number()).get<double>();
}

double JsonField::number(double lo, double hi) const {
  char range[80];
  std::snprintf(range, sizeof range, "a number in [%.17g, %.17g]", lo, hi);
  const double v = require(range, value_ && value_->is_number()).get<double>();
  if (!(v >= lo && v <= hi)) fail(range);
  return v;
}

double JsonField::number_or(double fallback, double lo, double hi) const {
  return exists() ? number(lo, hi) : fallback;
}

std::uint64_t JsonField::whole(std::uint64_t lo, std::uint64_t hi) const {
  const std::string expected = "a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const auto& v = require(expected.c_str(), value_ && value_->is_number());
  std::uint64_t out = 0;
  if (v.is_number_unsigned()) {
    out = v.get<std::uint64_t>();
  } else if (v.is_number_integer()) {  // negative (non-negative integers parse as unsigned)
    fail(expected);
  } else {
    const double d = v.get<double>();
    // 2^64 is the first double above every uint64; NaN fails the comparisons.
    if (!(d >= 0.0 && d < 18446744073709551616.0) || d != std::floor(d)) fail(expected);
    out = std::uint64_t(d);
  }
  if (out < lo || out > hi) fail(expected);
  return out;
}

std::vector<double> JsonField::numbers(std::size_t count) const {
  const std::string expected = "an array of " + std::to_string(count) + " numbers";
  const auto& a = require(expected.c_str(), value_ && value_->is_array() && value_->size() == count);
  std::vector<double> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    if (!a[i].is_number()) (*this)[i].fail("a number");
    out[i] = a[i].get<double>();
  }
  return out;
}

const std::string& JsonField::string() const {
  return require("a string", value_ && value_->is_string()).get_ref<const std::string&>();
}

bool JsonField::boolean() const {
  return require("true or false", value_ && value_->is_boolean()).get<bool>();
}

std::string json_text(const nlohmann::ordered_json& value) {
  return value.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

std::string json_members_per_line(const nlohmann::ordered_json& object) {
  std::string out = "{";
  bool first = true;
  for (const auto& [key, value] : object.items()) {
    out += first ? "\n  " : ",\n  ";
    out += json_text(key) + ": " + json_text(value);
    first = false;
  }
  return out + "\n}\n";
}

double json_rounded(double value, int decimals) {
  if (!std::isfinite(value)) return value;
  char text[400];  // %.Nf of the largest double has 309 digits before the point
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return std::strtod(text, nullptr);
}

double json_significant(double value, int digits) {
  if (!std::isfinite(value)) return value;
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", digits, value);
  return std::strtod(text, nullptr);
}

}  // namespace ps
