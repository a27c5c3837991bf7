// io/json_io.h: parse errors carry the file, byte offset and line; checked fields name the file and key path
// of whatever is missing or mistyped; what phongsplat writes is valid JSON that reads back to the same
// bytes and numbers.
#include "io/json_io.h"

#include "io/input_error.h"

#include "input_error_expect.h"
#include "test_tmp.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>

namespace ps {
namespace {

using nlohmann::json;

// The offset is where the parser gave up: the first byte that cannot continue a JSON text (the end of the
// input when the text stops early), or the last byte of a whole token that cannot stand where it is; the
// line counts the newlines before it.
TEST(JsonRead, SyntaxErrorsNameTheFileOffsetAndLine) {
  const struct {
    std::string text;
    std::size_t offset;
    std::uint64_t line;
  } cases[] = {
      {R"({"a": tru})", 9, 1},       // 'tru' cannot go on with '}'
      {R"({"a": 1)", 7, 1},          // ends inside the object
      {"{} x", 3, 1},                // something after the value
      {"{\n  \"a\": 1,\n}", 12, 3},  // a key expected after the comma
      {"", 0, 1},                    // nothing at all
      {"\"a\tb\"", 2, 1},            // a raw control character inside a string
      {"[1, \"\xff\"]", 5, 1},       // a byte that is not UTF-8
      {"[1, 2,\n NaN]", 8, 2},       // not a JSON number
      {"{\"a\": 01}", 7, 1},         // no leading zeros
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    const InputError e =
        test::expect_input_error([&] { (void)json_from_text(c.text, "doc.json"); }, "doc.json", "expected");
    EXPECT_EQ(e.offset(), c.offset) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
  }
}

TEST(JsonRead, ANumberBeyondDoubleIsAnInputErrorNotAnOutOfRange) {
  // Found by fuzz_camera: nlohmann throws out_of_range (406, no position) for a number that overflows a
  // double, which escaped the readers' InputError contract.
  for (const std::string text : {"{\"fov\": 99E999999}", "[1, -1e400]"}) {
    try {
      (void)json_from_text(text, "camera.json");
      ADD_FAILURE() << text << " parsed";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "camera.json");
      EXPECT_NE(std::string(e.what()).find("number overflow"), std::string::npos) << e.what();
    }
  }
}

TEST(JsonRead, FilesAreReadWhole) {
  const std::string good = test::write_scratch_file("good.json", "{\"a\": [1, 2.5, \"x\"], \"a\": true}\n");
  const json doc = read_json_file(good);
  EXPECT_EQ(doc.at("a"), true) << "a duplicated key keeps its last value";
  const std::string bad = test::write_scratch_file("bad.json", "{\"a\": [1, 2.5 \"x\"]}");
  const InputError e = test::expect_input_error([&] { (void)read_json_file(bad); }, bad, "expected");
  EXPECT_EQ(e.offset(), std::strlen("{\"a\": [1, 2.5 \"x")) << "the closing quote of the string a comma should precede";
  const std::string missing = test::scratch_for_test("missing.json");
  test::expect_input_error([&] { (void)read_json_file(missing); }, missing, "readable");
}

// Hostile nesting must not overflow the stack (reading or freeing the document).
TEST(JsonRead, DeepNestingDoesNotCrash) {
  const std::size_t depth = 200000;
  const std::string text = std::string(depth, '[') + std::string(depth, ']');
  try {
    const json doc = json_from_text(text, "deep.json");
    EXPECT_TRUE(doc.is_array());
  } catch (const InputError&) {  // refusing it is fine too
  }
}

// What a checked field says when the document is not as expected: "<file>: key <path>: expected <what>,
// found <what is there>".
std::string failure(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "meta.json");
    EXPECT_EQ(e.offset(), 0u) << "a parsed value has no byte position";
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got " << typeid(e).name() << ": " << e.what();
    return "";
  }
  ADD_FAILURE() << "nothing was thrown";
  return "";
}

TEST(JsonField, MistakesNameTheFileAndTheKeyPath) {
  const json doc = json::parse(R"({"cube": {"origin": [1, "x", 3], "size": 8, "level": 2.5},
                                    "name": "store", "we\"ird": null, "list": [[1, 2], {"k": false}]})");
  const JsonField root(doc, "meta.json");
  EXPECT_EQ(failure([&] { root["cube"]["origin"][1].number(); }),
            R"(meta.json: key "cube"."origin"[1]: expected a number, found the string "x")");
  EXPECT_EQ(failure([&] { root["cube"]["origin"][3].number(); }),
            R"(meta.json: key "cube"."origin"[3]: expected a number, found nothing (the array has 3 elements))");
  EXPECT_EQ(failure([&] { root["cube"]["edge"].number(); }),
            R"(meta.json: key "cube"."edge": expected a number, found nothing (no member "edge"))");
  EXPECT_EQ(failure([&] { root["cube"]["origin"]["x"]; }),
            R"(meta.json: key "cube"."origin": expected an object, found an array of 3 elements)");
  EXPECT_EQ(failure([&] { root["cube"][std::size_t(0)]; }),
            R"(meta.json: key "cube": expected an array, found an object)");
  EXPECT_EQ(failure([&] { root["name"].number(); }),
            R"(meta.json: key "name": expected a number, found the string "store")");
  EXPECT_EQ(failure([&] { root["we\"ird"].string(); }), R"(meta.json: key "we\"ird": expected a string, found null)");
  EXPECT_EQ(failure([&] { root["list"][1]["k"].number(); }),
            R"(meta.json: key "list"[1]."k": expected a number, found false)");
  EXPECT_EQ(failure([&] { root["list"][0].numbers(3); }),
            R"(meta.json: key "list"[0]: expected an array of 3 numbers, found an array of 2 elements)");
  EXPECT_EQ(failure([&] { root["cube"]["origin"].numbers(3); }),
            R"(meta.json: key "cube"."origin"[1]: expected a number, found the string "x")");
  const json array = json::parse("[1, 2]");
  EXPECT_EQ(failure([&] { JsonField(array, "meta.json")["cube"]; }),
            "meta.json: the top level: expected an object, found an array of 2 elements");
  // Long strings are cut in the message, at a character boundary.
  const json longer = {{"s", std::string(38, 'a') + "\xc3\xa9\xc3\xa9" + std::string(20, 'b')}};
  const std::string cut = failure([&] { JsonField(longer, "meta.json")["s"].number(); });
  EXPECT_NE(cut.find("\"" + std::string(38, 'a') + "\xc3\xa9\"..."), std::string::npos) << cut;
}

TEST(JsonField, TypedValuesAndRanges) {
  const json doc = json::parse(R"({"i": 3, "f": 3.0, "half": 3.5, "neg": -1, "big": 1e30, "max": 18446744073709551615,
                                    "s": "3", "t": true, "x": [0.5, -2, 1e300]})");
  const JsonField root(doc, "meta.json");
  EXPECT_EQ(root["i"].whole(0, 10), 3u);
  EXPECT_EQ(root["f"].whole(0, 10), 3u) << "a number without a fractional part is whole";
  EXPECT_EQ(root["max"].whole(0, std::numeric_limits<std::uint64_t>::max()), std::numeric_limits<std::uint64_t>::max());
  for (const char* key : {"half", "neg", "big", "s"})
    EXPECT_NE(failure([&] { root[key].whole(0, ~0ull); }).find("expected a whole number in [0, 18446744073709551615]"),
              std::string::npos)
        << key;
  EXPECT_NE(failure([&] { root["i"].whole(4, 10); }).find("expected a whole number in [4, 10], found the number 3"),
            std::string::npos);
  EXPECT_EQ(root["half"].number(0.0, 4.0), 3.5);
  EXPECT_NE(failure([&] { root["half"].number(0.0, 1.0); }).find("expected a number in [0, 1], found the number 3.5"),
            std::string::npos);
  EXPECT_EQ(root["missing"].number_or(7.0, 0.0, 10.0), 7.0);
  EXPECT_EQ(root["i"].number_or(7.0, 0.0, 10.0), 3.0);
  EXPECT_NE(failure([&] { root["s"].number_or(7.0, 0.0, 10.0); }).find(R"(key "s": expected a number)"),
            std::string::npos);
  EXPECT_EQ(root["x"].numbers(3), (std::vector<double>{0.5, -2.0, 1e300}));
  EXPECT_EQ(root["x"].size(), 3u);
  EXPECT_EQ(root["s"].string(), "3");
  EXPECT_TRUE(root["t"].boolean());
  EXPECT_TRUE(root["t"].exists());
  EXPECT_FALSE(root["missing"].exists());
  EXPECT_FALSE(root["x"][3].exists());
  EXPECT_EQ(root["x"][2].value(), json(1e300));
  EXPECT_NE(failure([&] { root["missing"].value(); }).find("expected a value, found nothing"), std::string::npos);
}

// Every byte string that is UTF-8 survives json_text -> parse unchanged; the text holds no raw control
// characters (RFC 8259 section 7 requires them escaped).
TEST(JsonWrite, StringsReadBackAsTheSameBytes) {
  std::string all_ascii;
  for (int c = 1; c < 128; ++c) all_ascii += char(c);
  const std::string strings[] = {
      "plain",
      "a \"quoted\" name",
      "C:\\data\\scan.ply",
      "tab\there, newline\nthere, bell\a, escape\x1b, DEL\x7f",
      all_ascii,
      "caf\xc3\xa9 \xe6\x97\xa5\xe6\x9c\xac \xf0\x9f\x98\x80",  // 2-, 3- and 4-byte UTF-8
      "",
  };
  for (const std::string& s : strings) {
    const std::string text = json_text(s);
    for (const char c : text) EXPECT_GE(static_cast<unsigned char>(c), 0x20) << "raw control byte in " << text;
    EXPECT_EQ(json::parse(text).get<std::string>(), s) << text;
    // The same inside a document written one member per line.
    nlohmann::ordered_json doc;
    doc[s] = s;
    doc["after"] = 1;
    const json back = json::parse(json_members_per_line(doc));
    EXPECT_EQ(back.at(s), s);
  }
  EXPECT_EQ(json_text(std::string("caf\xc3\xa9")), "\"caf\xc3\xa9\"") << "UTF-8 is written as it is";
}

TEST(JsonWrite, BytesThatAreNotUtf8BecomeReplacementCharactersNotInvalidJson) {
  const std::string latin1 = "caf\xe9.ply";  // é in Latin-1
  const std::string text = json_text(latin1);
  const std::string back = json::parse(text).get<std::string>();
  EXPECT_EQ(back, "caf\xef\xbf\xbd.ply");  // U+FFFD where the byte was
}

TEST(JsonWrite, NumbersReadBackAsTheSameDoubles) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::uint64_t> bits;
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t b = bits(rng);
    double d = 0.0;
    std::memcpy(&d, &b, sizeof d);
    if (!std::isfinite(d)) continue;
    const json back = json::parse(json_text(d));
    ASSERT_TRUE(back.is_number()) << json_text(d);
    EXPECT_EQ(back.get<double>(), d) << json_text(d);
    ++checked;
  }
  EXPECT_GT(checked, 19000);
  EXPECT_EQ(json_text(0.1), "0.1");
  EXPECT_EQ(json_text(std::numeric_limits<std::uint64_t>::max()), "18446744073709551615");
  EXPECT_EQ(json_text(-3), "-3");
  EXPECT_EQ(json_text(std::nan("")), "null");
  EXPECT_EQ(json_text(std::numeric_limits<double>::infinity()), "null");
}

TEST(JsonWrite, RoundingHelpersGiveTheDecimalPrintfWouldPrint) {
  EXPECT_EQ(json_rounded(0.1234567, 3), 0.123);
  EXPECT_EQ(json_text(json_rounded(12.3456789, 3)), "12.346");
  EXPECT_EQ(json_rounded(-7.25, 0), -7.0);  // printf rounds half to even: -7.25 -> "-7"
  EXPECT_EQ(json_significant(123456.7, 4), 123500.0);
  EXPECT_EQ(json_significant(0.000123456, 2), 0.00012);
  EXPECT_TRUE(std::isnan(json_rounded(std::nan(""), 3)));
  EXPECT_EQ(json_rounded(1e300, 2), 1e300);
}

TEST(JsonWrite, MembersPerLineIsOneObjectWithAMemberOnEachLine) {
  nlohmann::ordered_json doc;
  doc["format"] = "phongsplat-store";
  doc["cube"]["origin"] = {1.5, -2, 3};
  doc["cube"]["size"] = 8;
  doc["levels"] = nlohmann::ordered_json::array();
  doc["empty"] = nlohmann::ordered_json::object();
  const std::string text = json_members_per_line(doc);
  EXPECT_EQ(json::parse(text), json::parse(doc.dump()));
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u) << text;
  EXPECT_EQ(lines.front(), "{");
  EXPECT_EQ(lines[1], "  \"format\": \"phongsplat-store\",");
  EXPECT_EQ(lines[2].rfind("  \"cube\": {", 0), 0u) << lines[2];
  EXPECT_EQ(lines.back(), "}");
  EXPECT_EQ(text.back(), '\n');
}

}  // namespace
}  // namespace ps
