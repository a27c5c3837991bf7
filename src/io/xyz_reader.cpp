// XYZ / PWN / XYZN / CSV / PTS text point clouds: the de-facto formats written by CGAL (write_XYZ), Meshlab,
// CloudCompare and most scanners' "ASCII export", one record per line (see xyz_reader.h for the rules).
#include "io/xyz_reader.h"

#include "io/byte_stream.h"
#include "io/point_emit.h"
#include "io/text_scan.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <vector>

namespace ps::detail {
namespace {

constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
constexpr int kMaxColumns = 4096;     // a header may name up to this many columns
constexpr int kLayoutLines = 1000;    // data lines looked at to tell colours from normals (no header)

// What each column role is: x y z, then the normal, then the colour.
enum Role { kX, kY, kZ, kNx, kNy, kNz, kR, kG, kB, kRoles };

// A header field's role, or -1. Case, quotes, blanks, '_' and a trailing unit in parentheses or brackets
// ("X (m)") do not matter. `unit_colour` is set for CloudCompare's float colours (Rf Gf Bf, in [0, 1]).
int role_of(std::string_view field, bool& unit_colour) {
  std::string name;
  for (const char ch : field) {
    if (ch == '(' || ch == '[') break;
    if (ch == '"' || ch == '\'' || ch == '_' || is_blank(ch)) continue;
    name += char(std::tolower(static_cast<unsigned char>(ch)));
  }
  static const std::array<std::pair<const char*, int>, 26> names = {{
      {"x", kX},         {"y", kY},        {"z", kZ},           {"easting", kX},   {"northing", kY},
      {"elevation", kZ}, {"height", kZ},   {"altitude", kZ},    {"nx", kNx},       {"ny", kNy},
      {"nz", kNz},       {"normalx", kNx}, {"normaly", kNy},    {"normalz", kNz},  {"nrmx", kNx},
      {"nrmy", kNy},     {"nrmz", kNz},    {"r", kR},           {"g", kG},         {"b", kB},
      {"red", kR},       {"green", kG},    {"blue", kB},        {"rf", kR},        {"gf", kG},
      {"bf", kB},
  }};
  unit_colour = name == "rf" || name == "gf" || name == "bf";
  for (const auto& [n, r] : names)
    if (name == n) return r;
  return -1;
}

enum class Flavour { text, normals, pts };

class XyzReader final : public PointSource {
 public:
  XyzReader(const std::string& path, Flavour flavour) : in_(path), flavour_(flavour) {
    info_.path = path;
    info_.format = "xyz";
    bool header_seen = false, count_seen = false;
    std::string_view line;
    while (in_.next_line(line)) {
      LineCursor c = cursor(line);
      if (c.at_end()) continue;
      check_line_ending(line, c);
      if (line[c.column()] == '#') {  // a comment, unless it is the header ("# x y z r g b")
        if (!header_seen && header_names_xyz(line.substr(c.column() + 1))) {
          read_header(line, c.column() + 1);
          header_seen = true;
        }
        continue;
      }
      const std::size_t start = c.column();
      if (header_seen) {  // the first record: columns as the header named them (text where none is read)
        if (!count_seen && is_count_line(c)) {  // a point count after the header
          count_seen = true;
          continue;
        }
        separator_ = header_separator_;
        const std::uint64_t offset = in_.line_offset(), line_number = in_.line();
        in_.seek(offset, line_number);
        if (!unit_colours_ && reads(kR)) unit_colours_ = colours_look_unit();
        in_.seek(offset, line_number);
        break;
      }
      if (starts_a_name(line[start]) && !starts_a_number(c)) {  // a header line: its first field is a name
        read_header(line, start);
        header_seen = true;
        continue;
      }
      separator_ = separator_of(line, c);
      double v = 0.0;
      if (!c.number(v, separator_)) expected_number(c);
      // A lone whole number before any data is a point count (PTS, and some XYZ exports): skipped.
      if (!count_seen && c.at_end() && v >= 0.0 && v == std::floor(v)) {
        count_seen = true;
        continue;
      }
      int numbers = 1;
      while (numbers < 64 && (separator_ == 0 || c.take(separator_)) && c.number(v, separator_)) ++numbers;
      const std::uint64_t offset = in_.line_offset(), line_number = in_.line();
      choose_layout(c, numbers, offset, line_number);
      in_.seek(offset, line_number);
      break;
    }
    if (role_at_.empty()) in_.seek(in_.file_size());  // no data at all: an empty source
    info_.has_normals = reads(kNx);
    info_.has_colors = reads(kR);
  }

  const SourceInfo& info() const override { return info_; }
  const ReadStats& stats() const override { return stats_; }

  std::size_t read(PointSet& batch, std::size_t max_points) override {
    batch.clear();
    if (role_at_.empty()) return 0;
    std::string_view line;
    std::array<double, kRoles> v{};
    while (batch.size() < max_points && in_.next_line(line)) {
      LineCursor c = cursor(line);
      if (c.at_end() || line[c.column()] == '#') continue;
      check_line_ending(line, c);
      if (flavour_ == Flavour::pts && is_count_line(c)) continue;  // the next scan's point count
      parse_record(c, v);
      const bool normals = info_.has_normals, colors = info_.has_colors;
      glm::u8vec3 rgb(0);
      if (colors)
        rgb = unit_colours_ ? glm::u8vec3(unit_to_8bit(v[kR]), unit_to_8bit(v[kG]), unit_to_8bit(v[kB]))
                            : glm::u8vec3(channel(v[kR]), channel(v[kG]), channel(v[kB]));
      emit_point(batch, stats_, normals, colors, {v[kX], v[kY], v[kZ]}, {v[kNx], v[kNy], v[kNz]}, rgb);
    }
    return batch.size();
  }

 private:
  bool reads(int role) const { return std::find(role_at_.begin(), role_at_.end(), role) != role_at_.end(); }

  // Calls `record(cursor)` on each of the next kLayoutLines data lines (comments, blank lines and PTS
  // count lines skipped, as read() skips them) until it returns false; returns whether none did.
  template <class F>
  bool each_layout_line(F record) {
    std::string_view line;
    for (int lines = 0; lines < kLayoutLines && in_.next_line(line);) {
      LineCursor c = cursor(line);
      if (c.at_end() || line[c.column()] == '#' || (flavour_ == Flavour::pts && is_count_line(c))) continue;
      ++lines;
      if (!record(c)) return false;
    }
    return true;
  }

  // A cursor over `line`, past the UTF-8 byte-order mark some editors put at the start of a file.
  LineCursor cursor(std::string_view line) const {
    LineCursor c(line);
    if (in_.line() == 1) c.skip_prefix(kByteOrderMark);
    return c;
  }

  // Lines end in '\n' or "\r\n" (which the stream strips): a '\r' left in a line is an old Mac line end,
  // and everything after it would be lost as extra columns.
  void check_line_ending(std::string_view line, const LineCursor& c) const {
    if (line.find('\r') != std::string_view::npos)
      fail(c, "expected lines ending in '\\n' or '\\r\\n' (found a lone '\\r', old Mac line endings)");
  }

  static bool starts_a_name(char ch) {
    return std::isalpha(static_cast<unsigned char>(ch)) || ch == '/' || ch == '"' || ch == '\'' || ch == '_';
  }

  // "nan" and "inf" start with letters but are numbers (of records that are then skipped).
  static bool starts_a_number(LineCursor c) {
    double v = 0.0;
    for (const char separator : {'\0', ',', ';'}) {
      LineCursor probe = c;
      if (probe.number(v, separator)) return true;
    }
    return false;
  }

  static bool is_count_line(LineCursor c) {
    double v = 0.0;
    return c.number(v) && c.at_end() && v >= 0.0 && v == std::floor(v);
  }

  // ';' when the first number ends at one, or the line holds ';' and its first field a ',' (decimal
  // commas); blanks when blanks separate fields that hold commas between digits (decimal commas again);
  // else ',' when the first number ends at one; else blanks. Decimal commas are then an error that says so.
  char separator_of(std::string_view line, LineCursor c) {
    double v = 0.0;
    LineCursor probe = c;
    if (probe.number(v, ';') && probe.take(';')) return ';';
    const std::size_t semicolon = line.find(';');
    if (semicolon != std::string_view::npos && line.substr(0, semicolon).find(',') != std::string_view::npos) {
      decimal_commas_ = true;
      return ';';
    }
    const auto digit = [&](std::size_t i) { return i < line.size() && std::isdigit(static_cast<unsigned char>(line[i])); };
    bool comma_in_number = false, blank_between_numbers = false;
    for (std::size_t i = 1; i + 1 < line.size(); ++i) {
      comma_in_number |= line[i] == ',' && digit(i - 1) && digit(i + 1);
      blank_between_numbers |= is_blank(line[i]) && digit(i - 1) &&
                               (digit(i + 1) || line[i + 1] == '-' || line[i + 1] == '+' || is_blank(line[i + 1]));
    }
    if (comma_in_number && blank_between_numbers) {
      decimal_commas_ = true;
      return 0;
    }
    probe = c;
    if (probe.number(v, ',') && probe.take(',')) return ',';
    return 0;
  }

  // 8-bit colour channels as PTS and CloudCompare write them (0 to 255), rounded and clamped.
  static std::uint8_t channel(double v) {
    if (!(v > 0.0)) return 0;
    return v >= 255.0 ? 255 : static_cast<std::uint8_t>(std::lround(v));
  }

  // One record into v (by role); columns without a role are skipped, whatever they hold.
  void parse_record(LineCursor& c, std::array<double, kRoles>& v) const {
    const int needed = int(role_at_.size());
    for (int k = 0; k < needed; ++k) {
      if (k > 0 && separator_ != 0 && !c.take(separator_)) {
        if (c.at_end()) short_line(c, k);
        fail(c, std::string("expected '") + separator_ + "' between columns, found " + describe_token(c.peek_token()));
      }
      const int role = role_at_[std::size_t(k)];
      if (role < 0) {
        if (separator_ == 0 && c.at_end()) short_line(c, k);
        c.skip_field(separator_);
        continue;
      }
      if (c.number(v[std::size_t(role)], separator_)) continue;
      if (c.at_end()) short_line(c, k);
      expected_number(c);
    }
  }

  [[noreturn]] void short_line(const LineCursor& c, int found) const {
    fail(c, "expected " + std::to_string(role_at_.size()) + (named_ ? " columns (as the header line names them)" : " numbers") +
                ", found " + std::to_string(found));
  }

  // Without a header: the count of numbers on the first data line, and for plain text files whether
  // columns 4 to 6 are colours (whole numbers 0-255 on every line looked at, some above 1: CloudCompare's
  // "x y z r g b [nx ny nz]") rather than normals.
  void choose_layout(LineCursor& c, int numbers, std::uint64_t offset, std::uint64_t line_number) {
    if (numbers < 3) {
      if (c.at_end()) fail(c, "expected at least 3 numbers (x y z), found " + std::to_string(numbers));
      expected_number(c);
    }
    role_at_ = {kX, kY, kZ};
    auto add = [&](std::initializer_list<int> roles) { role_at_.insert(role_at_.end(), roles); };
    if (flavour_ == Flavour::pts) {  // Leica PTS: x y z [intensity] [r g b]
      if (numbers == 6) add({kR, kG, kB});
      if (numbers >= 7) add({-1, kR, kG, kB});
    } else if (numbers >= 6) {
      in_.seek(offset, line_number);
      if (flavour_ == Flavour::text && columns_look_like_colours()) {
        add({kR, kG, kB});
        if (numbers >= 9) add({kNx, kNy, kNz});
      } else {
        add({kNx, kNy, kNz});
      }
    }
  }

  bool columns_look_like_colours() {
    bool above_one = false;
    const bool whole_bytes = each_layout_line([&](LineCursor& c) {
      double v[6];
      for (int k = 0; k < 6; ++k)
        if ((k > 0 && separator_ != 0 && !c.take(separator_)) || !c.number(v[k], separator_)) return false;
      for (int k = 3; k < 6; ++k) {
        if (!(v[k] >= 0.0 && v[k] <= 255.0 && v[k] == std::floor(v[k]))) return false;
        above_one |= v[k] > 1.0;
      }
      return true;
    });
    return whole_bytes && above_one;
  }

  // ';' when a header line holds one, else ',' when it holds one, else blanks.
  static char header_separator(std::string_view rest) {
    return rest.find(';') != std::string_view::npos   ? ';'
           : rest.find(',') != std::string_view::npos ? ','
                                                      : 0;
  }

  // Colours named r g b hold reals in [0, 1] (some not whole) on each of the first data lines, rather than
  // 0-255: read them as the PLY reader reads float colours.
  bool colours_look_unit() {
    bool fraction = false;
    std::array<double, kRoles> v{};
    const bool within_unit = each_layout_line([&](LineCursor& c) {
      parse_record(c, v);
      for (int k = kR; k <= kB; ++k) {
        if (!(v[std::size_t(k)] >= 0.0 && v[std::size_t(k)] <= 1.0)) return false;
        fraction |= v[std::size_t(k)] != std::floor(v[std::size_t(k)]);
      }
      return true;
    });
    return within_unit && fraction;
  }

  // The fields of a header line, split as its separator says.
  static std::vector<std::string_view> header_fields(std::string_view rest) {
    std::vector<std::string_view> out;
    while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
    if (rest.starts_with("//")) rest.remove_prefix(2);
    const char sep = header_separator(rest);
    while (!rest.empty() && int(out.size()) < kMaxColumns) {
      std::size_t end = 0;
      if (sep != 0) {
        end = std::min(rest.find(sep), rest.size());
      } else {
        while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
        if (rest.empty()) break;
        while (end < rest.size() && !is_blank(rest[end])) ++end;
      }
      out.push_back(rest.substr(0, end));
      rest.remove_prefix(std::min(end + 1, rest.size()));
    }
    return out;
  }

  static bool header_names_xyz(std::string_view rest) {
    bool seen[3] = {false, false, false}, unit = false;
    for (const std::string_view f : header_fields(rest)) {
      const int r = role_of(f, unit);
      if (r >= kX && r <= kZ) seen[r] = true;
    }
    return seen[0] && seen[1] && seen[2];
  }

  // A header line names the columns (CloudCompare writes "//X,Y,Z,R,G,B,Nx,Ny,Nz").
  void read_header(std::string_view line, std::size_t start) {
    const std::vector<std::string_view> fields = header_fields(line.substr(start));
    std::array<int, kRoles> column;
    column.fill(-1);
    bool unit_colour[3] = {false, false, false};
    for (std::size_t index = 0; index < fields.size(); ++index) {
      bool unit = false;
      const int r = role_of(fields[index], unit);
      if (r < 0 || column[std::size_t(r)] >= 0) continue;  // another field (intensity, scalars), or a repeat
      column[std::size_t(r)] = int(index);
      if (r >= kR) unit_colour[r - kR] = unit;
    }
    LineCursor at = cursor(line);
    at.skip_blanks();
    if (column[kX] < 0 || column[kY] < 0 || column[kZ] < 0)
      fail(at, "expected a line of numbers, or a header line naming the x, y and z columns; found " +
                   describe_token(line.substr(start)));
    for (int first : {kNx, kR}) {
      const int given = int(column[std::size_t(first)] >= 0) + int(column[std::size_t(first + 1)] >= 0) +
                        int(column[std::size_t(first + 2)] >= 0);
      if (given != 0 && given != 3)
        fail(at, first == kNx ? "a header naming all three normal columns (nx, ny, nz) or none"
                              : "a header naming all three colour columns (r, g, b) or none");
    }
    if (column[kR] >= 0 && !(unit_colour[0] == unit_colour[1] && unit_colour[1] == unit_colour[2]))
      fail(at, "colour columns of one kind: r g b (0-255) or rf gf bf (0-1)");
    unit_colours_ = unit_colour[0];
    role_at_.assign(std::size_t(1 + *std::max_element(column.begin(), column.end())), -1);
    for (int r = 0; r < kRoles; ++r)
      if (column[std::size_t(r)] >= 0) role_at_[std::size_t(column[std::size_t(r)])] = r;
    named_ = true;
    header_separator_ = header_separator(line.substr(start));
  }

  [[noreturn]] void expected_number(LineCursor& c) const {
    std::string_view token = c.peek_token();
    if (separator_ != 0) token = token.substr(0, token.find(separator_));
    if (token.empty() && !c.at_end()) fail(c, "expected a number, found an empty field");
    if (decimal_commas_ && token.find(',') != std::string_view::npos)
      fail(c, "a number with a decimal point (decimal commas are not read: write 1.5, not 1,5), found " +
                  describe_token(token));
    fail(c, "expected a number, found " + describe_token(token));
  }

  [[noreturn]] void fail(const LineCursor& c, const std::string& expected) const {
    in_.fail_at(in_.line_offset() + c.column(), in_.line(), expected);
  }

  ByteStream in_;
  Flavour flavour_ = Flavour::text;
  char separator_ = 0;           // 0: blanks separate the columns
  char header_separator_ = 0;    // the header line's
  bool decimal_commas_ = false;  // the first data line held ',' beside other separators (for the message)
  bool unit_colours_ = false;    // colours in [0, 1] (Rf Gf Bf) rather than 0-255
  bool named_ = false;           // the layout came from a header line
  std::vector<int> role_at_;     // each column's role up to the last one read (-1: skipped); empty: no data
  SourceInfo info_;
  ReadStats stats_;
};

}  // namespace

std::unique_ptr<PointSource> open_xyz(const std::string& path, XyzFlavour flavour) {
  const Flavour f = flavour == XyzFlavour::pts       ? Flavour::pts
                    : flavour == XyzFlavour::normals ? Flavour::normals
                                                     : Flavour::text;
  return std::make_unique<XyzReader>(path, f);
}

}  // namespace ps::detail
