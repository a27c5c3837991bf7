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

namespace ps::detail {
namespace {

constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
constexpr int kMaxColumns = 64;  // numbers counted on the first data line; later columns are never read

// What each column role is: x y z, then the normal, then the colour.
enum Role { kX, kY, kZ, kNx, kNy, kNz, kR, kG, kB, kRoles };

int role_of(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  name.erase(std::remove(name.begin(), name.end(), '"'), name.end());
  static const std::array<std::pair<const char*, int>, 26> names = {{
      {"x", kX},         {"y", kY},         {"z", kZ},         {"nx", kNx},       {"ny", kNy},
      {"nz", kNz},       {"normal_x", kNx}, {"normal_y", kNy}, {"normal_z", kNz}, {"normalx", kNx},
      {"normaly", kNy},  {"normalz", kNz},  {"r", kR},         {"g", kG},         {"b", kB},
      {"red", kR},       {"green", kG},     {"blue", kB},      {"nrm_x", kNx},    {"nrm_y", kNy},
      {"nrm_z", kNz},    {"easting", kX},   {"northing", kY},  {"elevation", kZ}, {"height", kZ},
      {"altitude", kZ},
  }};
  for (const auto& [n, r] : names)
    if (name == n) return r;
  return -1;
}

class XyzReader final : public PointSource {
 public:
  explicit XyzReader(const std::string& path, bool pts) : in_(path), pts_(pts) {
    info_.path = path;
    info_.format = "xyz";
    column_.fill(-1);
    bool header_seen = false, count_seen = false;
    std::string_view line;
    while (in_.next_line(line)) {
      LineCursor c = cursor(line);
      if (c.at_end() || line[c.column()] == '#') continue;
      if (line.find('\r') != std::string_view::npos)
        fail(c, "expected lines ending in '\\n' or '\\r\\n' (found a lone '\\r', old Mac line endings)");
      decimal_commas_ = line.find(';') != std::string_view::npos && line.find(',') != std::string_view::npos;
      separator_ = separator_after_first_number(c);
      const std::size_t start = c.column();
      double v = 0.0;
      if (!c.number(v, separator_)) {
        if (header_seen) expected_number(c);
        separator_ = line.find(';') != std::string_view::npos   ? ';'
                     : line.find(',') != std::string_view::npos ? ','
                                                                : 0;
        read_header(line, start);
        header_seen = true;
        continue;
      }
      // A lone whole number before any data is a point count (PTS, and some XYZ exports): skipped.
      if (!header_seen && !count_seen && c.at_end() && v >= 0.0 && v == std::floor(v)) {
        count_seen = true;
        continue;
      }
      int numbers = 1;
      while (numbers < kMaxColumns && (separator_ == 0 || c.take(separator_)) && c.number(v, separator_)) ++numbers;
      if (!header_seen) choose_layout(c, numbers);
      in_.seek(in_.line_offset(), in_.line());
      break;
    }
    if (needed_ == 0) in_.seek(in_.file_size());  // no data at all: an empty source
    info_.has_normals = column_[kNx] >= 0;
    info_.has_colors = column_[kR] >= 0;
  }

  const SourceInfo& info() const override { return info_; }
  const ReadStats& stats() const override { return stats_; }

  std::size_t read(PointSet& batch, std::size_t max_points) override {
    batch.clear();
    if (needed_ == 0) return 0;
    std::string_view line;
    std::array<double, kMaxColumns> v{};
    while (batch.size() < max_points && in_.next_line(line)) {
      LineCursor c = cursor(line);
      if (c.at_end() || line[c.column()] == '#') continue;
      for (int k = 0; k < needed_; ++k) {
        if ((k == 0 || separator_ == 0 || c.take(separator_)) && c.number(v[k], separator_)) continue;
        if (c.at_end())
          fail(c, "expected " + std::to_string(needed_) + " numbers, found " + std::to_string(k));
        expected_number(c);
      }
      const auto at = [&](int role) { return v[std::size_t(column_[role])]; };
      const bool normals = info_.has_normals, colors = info_.has_colors;
      glm::dvec3 n(0.0);
      glm::u8vec3 rgb(0);
      if (normals) n = {at(kNx), at(kNy), at(kNz)};
      if (colors) rgb = {channel(at(kR)), channel(at(kG)), channel(at(kB))};
      emit_point(batch, stats_, normals, colors, {at(kX), at(kY), at(kZ)}, n, rgb);
    }
    return batch.size();
  }

 private:
  // A cursor over `line`, past the UTF-8 byte-order mark some editors put at the start of a file.
  LineCursor cursor(std::string_view line) const {
    LineCursor c(line);
    if (in_.line() == 1) c.skip_prefix(kByteOrderMark);
    return c;
  }

  // ',' or ';' when the line's first number ends at one (blanks between allowed), else 0: blanks.
  static char separator_after_first_number(LineCursor c) {
    double v = 0.0;
    for (const char separator : {';', ','}) {
      LineCursor probe = c;
      if (probe.number(v, separator) && probe.take(separator)) return separator;
    }
    return 0;
  }

  // 8-bit colour channels as PTS and CloudCompare write them (0 to 255), rounded and clamped.
  static std::uint8_t channel(double v) {
    if (!(v > 0.0)) return 0;
    return v >= 255.0 ? 255 : static_cast<std::uint8_t>(std::lround(v));
  }

  // Without a header the count of numbers on the first data line decides.
  void choose_layout(LineCursor& c, int numbers) {
    if (numbers < 3) {
      if (c.at_end()) fail(c, "expected at least 3 numbers (x y z), found " + std::to_string(numbers));
      expected_number(c);
    }
    for (int r = kX; r <= kZ; ++r) column_[std::size_t(r)] = r;
    needed_ = 3;
    if (pts_) {  // Leica PTS: x y z [intensity] [r g b]
      const int rgb = numbers == 6 ? 3 : numbers >= 7 ? 4 : -1;
      if (rgb >= 0) {
        for (int k = 0; k < 3; ++k) column_[std::size_t(kR + k)] = rgb + k;
        needed_ = rgb + 3;
      }
    } else if (numbers >= 6) {
      for (int k = 0; k < 3; ++k) column_[std::size_t(kNx + k)] = 3 + k;
      needed_ = 6;
    }
  }

  // A header line names the columns (CloudCompare writes "//X,Y,Z,R,G,B,Nx,Ny,Nz").
  void read_header(std::string_view line, std::size_t start) {
    std::string_view rest = line.substr(start);
    if (rest.starts_with("//")) rest.remove_prefix(2);
    for (int index = 0; !rest.empty() && index < kMaxColumns; ++index) {
      std::size_t end = 0;
      if (separator_ != 0) {
        end = std::min(rest.find(separator_), rest.size());
      } else {
        while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
        while (end < rest.size() && !is_blank(rest[end])) ++end;
      }
      std::string_view name = rest.substr(0, end);
      rest.remove_prefix(std::min(end + 1, rest.size()));
      while (!name.empty() && is_blank(name.front())) name.remove_prefix(1);
      while (!name.empty() && is_blank(name.back())) name.remove_suffix(1);
      const int r = role_of(std::string(name));
      if (r >= 0 && column_[std::size_t(r)] < 0) column_[std::size_t(r)] = index;  // others: intensity, scalars
    }
    LineCursor at = cursor(line);
    at.skip_blanks();
    if (column_[kX] < 0 || column_[kY] < 0 || column_[kZ] < 0)
      fail(at, "expected a line of numbers, or a header line naming the x, y and z columns; found " +
                   describe_token(at.peek_token()));
    for (int first : {kNx, kR}) {
      const int given = int(column_[std::size_t(first)] >= 0) + int(column_[std::size_t(first + 1)] >= 0) +
                        int(column_[std::size_t(first + 2)] >= 0);
      if (given != 0 && given != 3)
        fail(at, first == kNx ? "a header naming all three normal columns (nx, ny, nz) or none"
                              : "a header naming all three colour columns (r, g, b) or none");
    }
    needed_ = 1 + *std::max_element(column_.begin(), column_.end());
  }

  [[noreturn]] void expected_number(LineCursor& c) const {
    const std::string_view token = c.peek_token();
    if (decimal_commas_)
      fail(c, "a number with a decimal point (decimal commas are not read: write 1.5, not 1,5), found " +
                  describe_token(token));
    fail(c, "expected a number, found " + describe_token(token));
  }

  [[noreturn]] void fail(const LineCursor& c, const std::string& expected) const {
    in_.fail_at(in_.line_offset() + c.column(), in_.line(), expected);
  }

  ByteStream in_;
  bool pts_ = false;
  char separator_ = 0;  // 0: blanks separate the numbers
  bool decimal_commas_ = false;  // the first line held both ',' and ';' (a hint for the error message)
  int needed_ = 0;      // columns each record must have (0: no data)
  std::array<int, kRoles> column_{};
  SourceInfo info_;
  ReadStats stats_;
};

}  // namespace

std::unique_ptr<PointSource> open_xyz(const std::string& path, bool pts) {
  return std::make_unique<XyzReader>(path, pts);
}

}  // namespace ps::detail
