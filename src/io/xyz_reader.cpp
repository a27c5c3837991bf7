// XYZ / PWN / XYZN text point clouds: the de-facto format written by CGAL (write_XYZ), Meshlab and most
// scanners' "ASCII export", one `x y z [nx ny nz]` record per line (see xyz_reader.h for the rules).
#include "io/xyz_reader.h"

#include "io/byte_stream.h"
#include "io/point_emit.h"
#include "io/text_scan.h"

#include <algorithm>

namespace ps::detail {
namespace {

bool is_data_line(std::string_view line, LineCursor& c) {
  if (c.at_end()) return false;
  return line[c.column()] != '#';
}

class XyzReader final : public PointSource {
 public:
  explicit XyzReader(const std::string& path) : in_(path) {
    info_.path = path;
    info_.format = "xyz";
    // Find the first data line to decide the layout, then rewind to it.
    std::string_view line;
    while (in_.next_line(line)) {
      LineCursor c(line);
      if (!is_data_line(line, c)) continue;
      if (line.find('\r') != std::string_view::npos)
        fail(c, "expected lines ending in '\\n' or '\\r\\n' (found a lone '\\r', old Mac line endings)");
      int numbers = 0;
      double v = 0.0;
      while (numbers < 6 && c.number(v)) ++numbers;
      if (numbers < 3) {
        if (c.at_end())
          fail(c, "expected at least 3 numbers (x y z), found " + std::to_string(numbers));
        fail(c, "expected a number, found " + describe_token(c.peek_token()));
      }
      columns_ = numbers >= 6 ? 6 : 3;
      in_.seek(in_.line_offset(), in_.line());
      break;
    }
    if (columns_ == 0) in_.seek(in_.file_size());  // no data at all: an empty source
    info_.has_normals = columns_ == 6;
  }

  const SourceInfo& info() const override { return info_; }
  const ReadStats& stats() const override { return stats_; }

  std::size_t read(PointSet& batch, std::size_t max_points) override {
    batch.clear();
    if (columns_ == 0) return 0;
    std::string_view line;
    double v[6] = {0, 0, 0, 0, 0, 0};
    while (batch.size() < max_points && in_.next_line(line)) {
      LineCursor c(line);
      if (!is_data_line(line, c)) continue;
      for (int k = 0; k < columns_; ++k) {
        if (c.number(v[k])) continue;
        if (c.at_end()) fail(c, "expected " + std::to_string(columns_) + " numbers, found " + std::to_string(k));
        fail(c, "expected a number, found " + describe_token(c.peek_token()));
      }
      emit_point(batch, stats_, columns_ == 6, false, {v[0], v[1], v[2]}, {v[3], v[4], v[5]}, glm::u8vec3(0));
    }
    return batch.size();
  }

 private:
  [[noreturn]] void fail(const LineCursor& c, const std::string& expected) const {
    in_.fail_at(in_.line_offset() + c.column(), in_.line(), expected);
  }

  ByteStream in_;
  int columns_ = 0;
  SourceInfo info_;
  ReadStats stats_;
};

}  // namespace

std::unique_ptr<PointSource> open_xyz(const std::string& path) { return std::make_unique<XyzReader>(path); }

}  // namespace ps::detail
