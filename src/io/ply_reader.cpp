// PLY point clouds (see ply_reader.h for which vertex properties are used): the elements before the
// vertex element are skipped, the vertex records are decoded in batches, the rest of the file is
// never read (so trailing data and later elements cost nothing).
#include "io/ply_reader.h"

#include "io/point_emit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace ps::detail {
namespace {

enum Slot { kX, kY, kZ, kNx, kNy, kNz, kR, kG, kB, kSlots };

// The first of `names` that the element has, or -1.
int find_any(const PlyElement& e, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    const int i = e.find(n);
    if (i >= 0) return i;
  }
  return -1;
}

class PlyPointReader final : public PointSource {
 public:
  PlyPointReader(ByteStream in, PlyHeader header) : in_(std::move(in)), header_(std::move(header)) {
    const int v = header_.find("vertex");
    if (v < 0) in_.fail_at(header_.data_offset, header_.data_line - 1, "expected an element 'vertex' in the PLY header");
    const PlyElement& vertex = header_.elements[std::size_t(v)];
    const auto fail_header = [&](const std::string& what) {
      in_.fail_at(vertex.header_offset, vertex.header_line, what);
    };
    std::vector<int> slots(vertex.properties.size(), -1);
    const auto want = [&](int property, int slot, const char* name) {
      if (property < 0) return;
      if (vertex.properties[std::size_t(property)].is_list)
        fail_header(std::string("expected vertex property '") + name + "' to be a scalar, not a list");
      slots[std::size_t(property)] = slot;
    };
    const std::array<int, 3> xyz{vertex.find("x"), vertex.find("y"), vertex.find("z")};
    for (int k = 0; k < 3; ++k) {
      const char* name = k == 0 ? "x" : k == 1 ? "y" : "z";
      if (xyz[std::size_t(k)] < 0) fail_header(std::string("expected a vertex property '") + name + "'");
      want(xyz[std::size_t(k)], kX + k, name);
    }
    const std::array<int, 3> n{find_any(vertex, {"nx", "normal_x"}), find_any(vertex, {"ny", "normal_y"}),
                               find_any(vertex, {"nz", "normal_z"})};
    const int normals_found = int(n[0] >= 0) + int(n[1] >= 0) + int(n[2] >= 0);
    if (normals_found != 0 && normals_found != 3)
      fail_header("expected all three of the vertex properties nx, ny, nz or none");
    if (normals_found == 3)
      for (int k = 0; k < 3; ++k) want(n[std::size_t(k)], kNx + k, "nx/ny/nz");
    const std::array<int, 3> c{find_any(vertex, {"red", "diffuse_red", "r"}),
                               find_any(vertex, {"green", "diffuse_green", "g"}),
                               find_any(vertex, {"blue", "diffuse_blue", "b"})};
    const bool colors = c[0] >= 0 && c[1] >= 0 && c[2] >= 0;
    if (colors)
      for (int k = 0; k < 3; ++k) {
        want(c[std::size_t(k)], kR + k, "red/green/blue");
        color_types_[std::size_t(k)] = vertex.properties[std::size_t(c[std::size_t(k)])].type;
      }

    info_.path = in_.path();
    info_.format = header_.format_name();
    info_.declared_count = vertex.count;
    info_.has_normals = normals_found == 3;
    info_.has_colors = colors;

    for (int e = 0; e < v; ++e) PlyElementReader(in_, header_, std::size_t(e), {}).skip_all();
    reader_.emplace(in_, header_, std::size_t(v), std::move(slots));
    info_.plausible_count = reader_->plausible_remaining();
  }

  const SourceInfo& info() const override { return info_; }
  const ReadStats& stats() const override { return stats_; }

  std::size_t read(PointSet& batch, std::size_t max_points) override {
    batch.clear();
    const std::size_t expect = std::size_t(std::min<std::uint64_t>({reader_->remaining(), max_points, 1u << 20}));
    batch.positions.reserve(expect);
    if (info_.has_normals) batch.normals.reserve(expect);
    if (info_.has_colors) batch.colors.reserve(expect);
    std::array<double, kSlots> v{};
    while (batch.size() < max_points && reader_->remaining() > 0) {
      reader_->read(v.data());
      glm::u8vec3 color(0);
      if (info_.has_colors)
        color = glm::u8vec3(ply_color_channel(v[kR], color_types_[0]), ply_color_channel(v[kG], color_types_[1]),
                            ply_color_channel(v[kB], color_types_[2]));
      emit_point(batch, stats_, info_.has_normals, info_.has_colors, {v[kX], v[kY], v[kZ]},
                 {v[kNx], v[kNy], v[kNz]}, color);
    }
    return batch.size();
  }

 private:
  ByteStream in_;
  PlyHeader header_;
  std::optional<PlyElementReader> reader_;
  std::array<PlyType, 3> color_types_{PlyType::UInt8, PlyType::UInt8, PlyType::UInt8};
  SourceInfo info_;
  ReadStats stats_;
};

}  // namespace

std::unique_ptr<PointSource> open_ply_points(ByteStream in, PlyHeader header) {
  return std::make_unique<PlyPointReader>(std::move(in), std::move(header));
}

std::unique_ptr<PointSource> open_ply_points(const std::string& path) {
  ByteStream in(path);
  PlyHeader header = read_ply_header(in);
  return open_ply_points(std::move(in), std::move(header));
}

}  // namespace ps::detail
