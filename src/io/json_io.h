// JSON through nlohmann::json: files read with the readers' error contract (InputError naming the file,
// byte offset and what was expected), checked access into a parsed document that names the file and key
// path of whatever is missing or mistyped, and the one way phongsplat serializes what it writes.
//
// Only the forward declarations are included here, so that headers handing documents around (the store
// reader) stay cheap; code that builds or inspects values includes <nlohmann/json.hpp> itself.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ps {

/// Parses `text` as one JSON document (RFC 8259: nothing but whitespace after the value; no comments, no
/// NaN or Infinity; strings in UTF-8). A syntax error throws InputError whose file() is `source`, whose
/// offset() (from 0) and line() are where the parser gave up -- the first byte that cannot continue the
/// text, or the last byte of a whole token that cannot stand where it is -- and whose message says what
/// the parser expected there.
/// Numbers keep nlohmann's types (whole numbers as integers); a duplicated key keeps its last value.
nlohmann::json json_from_text(std::string_view text, const std::string& source);

/// Reads the file at `path` and parses it as json_from_text does (InputError naming `path` also when the
/// file cannot be read).
nlohmann::json read_json_file(const std::string& path);

/// A value inside a parsed document together with how it was reached: the document's file name and the
/// key path from its root. Reaching into the document never fails for a missing member or an element past
/// the end of an array (that yields a field that does not exist(), for optional members); asking a field for
/// a typed value does, with an InputError that names both, e.g.
///   meta.json: key "cube"."size": expected a number, found the string "x"
///   meta.json: key "cube"."origin"[2]: expected a number, found nothing (the array has 2 elements)
/// instead of nlohmann's type_error or the undefined behaviour of indexing a const value that is not there.
/// These errors have no byte position (nlohmann keeps none for parsed values): offset() and line() are 0.
/// A field refers into the document it was made from, which must outlive it and every field reached from it.
class JsonField {
 public:
  /// The root of `doc`; `file` names it in messages.
  JsonField(const nlohmann::json& doc, std::string file);

  /// False for a missing member or an element past the end of an array.
  bool exists() const { return value_ != nullptr; }
  /// The value itself; throws (expected "a value") when it does not exist.
  const nlohmann::json& value() const;
  const std::string& file() const { return file_; }
  /// `key "cube"."origin"[2]`, or `the top level` for the root.
  std::string where() const;

  /// Member `key`. Throws unless this field is an object; a missing member gives a field that does not exist.
  JsonField operator[](std::string_view key) const;
  /// Element `index`. Throws unless this field is an array; past the end gives a field that does not exist.
  JsonField operator[](std::size_t index) const;
  /// Number of elements; throws unless this field is an array.
  std::size_t size() const;

  /// A JSON number, integer or not. Throws when missing or of another type.
  double number() const;
  /// A number in [lo, hi] (a comparison that NaN fails).
  double number(double lo, double hi) const;
  /// A number when the field exists, else `fallback`.
  double number_or(double fallback, double lo, double hi) const;
  /// A whole number in [lo, hi]: an integer, or a number with no fractional part (3.0).
  std::uint64_t whole(std::uint64_t lo, std::uint64_t hi) const;
  /// An array of exactly `count` numbers; an error names the bad element.
  std::vector<double> numbers(std::size_t count) const;
  const std::string& string() const;
  bool boolean() const;

  /// Throws InputError "<file>: <where()>: expected <expected>, found <what is there>".
  [[noreturn]] void fail(const std::string& expected) const;

 private:
  JsonField(const nlohmann::json* value, const JsonField& parent, std::string step, std::string absent);
  const nlohmann::json& require(const char* expected, bool ok) const;

  const nlohmann::json* value_;
  std::string file_;
  std::string path_;    ///< `"cube"."origin"[2]`; empty for the root
  std::string absent_;  ///< why a field that does not exist is missing, for messages
};

/// `value` serialized on one line without spaces (as every JSON line phongsplat prints). Strings are
/// escaped as RFC 8259 requires (quotes, backslashes, control characters) and otherwise written as the
/// UTF-8 they are, so they parse back to the same bytes; bytes that are not valid UTF-8 (a file name in
/// Latin-1, say) cannot be represented and become U+FFFD rather than invalid output. Numbers are written
/// with the fewest digits that read back as the same double; integers as integers; NaN and infinities
/// as null.
std::string json_text(const nlohmann::ordered_json& value);

/// An object with one member per line (`"key": <json_text of the value>`), then a newline: files meant
/// for people and line tools (meta.json), whose top-level members each fit on one line.
std::string json_members_per_line(const nlohmann::ordered_json& object);

/// `value` rounded to `decimals` places (the double nearest to what printf's %.Nf prints), for figures
/// reported at a chosen resolution (timings to the millisecond); json_text then writes them as short as
/// that decimal. NaN and infinities are returned unchanged.
double json_rounded(double value, int decimals);
/// `value` rounded to `digits` significant digits (what printf's %.Ng prints), likewise.
double json_significant(double value, int digits);

}  // namespace ps
