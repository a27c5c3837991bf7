// A small JSON reader (RFC 8259) for the files phongsplat reads back: cameras, store metadata.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace ps {

/// A parsed JSON value. Numbers are doubles; objects keep their keys sorted.
class JsonValue {
 public:
  using Array = std::vector<JsonValue>;
  using Object = std::map<std::string, JsonValue>;

  JsonValue() = default;  ///< null
  explicit JsonValue(bool b) : v_(b) {}
  explicit JsonValue(double d) : v_(d) {}
  explicit JsonValue(std::string s) : v_(std::move(s)) {}
  explicit JsonValue(Array a) : v_(std::make_shared<Array>(std::move(a))) {}
  explicit JsonValue(Object o) : v_(std::make_shared<Object>(std::move(o))) {}

  bool is_null() const { return v_.index() == 0; }
  bool is_bool() const { return v_.index() == 1; }
  bool is_number() const { return v_.index() == 2; }
  bool is_string() const { return v_.index() == 3; }
  bool is_array() const { return v_.index() == 4; }
  bool is_object() const { return v_.index() == 5; }

  bool as_bool() const { return std::get<1>(v_); }
  double as_number() const { return std::get<2>(v_); }
  const std::string& as_string() const { return std::get<3>(v_); }
  const Array& as_array() const { return *std::get<4>(v_); }
  const Object& as_object() const { return *std::get<5>(v_); }
  /// Member `key` of an object, or nullptr (also when this is not an object).
  const JsonValue* find(const std::string& key) const;

 private:
  std::variant<std::monostate, bool, double, std::string, std::shared_ptr<Array>, std::shared_ptr<Object>> v_;
};

/// `s` as a JSON string literal, quotes included (control characters and non-ASCII bytes escaped as
/// \u00XX byte by byte, so any file name prints as valid JSON).
std::string json_string(std::string_view s);

/// Parses `text`; throws InputError naming `source`, the byte offset and line of the problem.
JsonValue parse_json(const std::string& text, const std::string& source);
/// Reads and parses a file (InputError when it cannot be read).
JsonValue read_json_file(const std::string& path);

}  // namespace ps
