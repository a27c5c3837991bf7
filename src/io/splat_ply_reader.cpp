// Reader for the splat PLY (docs/FORMAT.md), on the shared PLY header and record decoder: any PLY
// encoding, properties in any order and of any numeric type, unknown properties ignored.
#include "io/byte_stream.h"
#include "io/ply_format.h"
#include "io/text_scan.h"
#include "io/splat_ply.h"

#include <array>
#include <cmath>

namespace ps {
namespace {

// Property names in slot order. The first 14 are required.
constexpr std::array<const char*, 26> kNames = {
    "x", "y", "z", "ux", "uy", "uz", "vx", "vy", "vz", "nx", "ny", "nz", "alpha", "beta",
    "red", "green", "blue", "clip0_a", "clip0_b", "clip0_c", "clip1_a", "clip1_b", "clip1_c",
    "x_lo", "y_lo", "z_lo"};
constexpr std::size_t kRequired = 14;

}  // namespace

std::vector<Splat> read_splat_ply(const std::string& path, Bounds* bounds) {
  detail::ByteStream in(path);
  const detail::PlyHeader header = detail::read_ply_header(in);
  if (bounds) {
    *bounds = Bounds{};
    for (const std::string& comment : header.comments) {
      if (!comment.starts_with("bounds ")) continue;
      detail::LineCursor c(std::string_view(comment).substr(7));
      double v[6];
      bool ok = true;
      for (double& x : v) ok = ok && c.number(x) && std::isfinite(x);
      if (!ok || !c.at_end() || v[0] > v[3] || v[1] > v[4] || v[2] > v[5]) continue;  // not ours: ignored
      bounds->extend({v[0], v[1], v[2]});
      bounds->extend({v[3], v[4], v[5]});
    }
  }
  const int element = header.find("splat");
  if (element < 0) in.fail_at(0, 1, "a PLY with an element 'splat' (a phongsplat splat file)");
  const detail::PlyElement& e = header.elements[std::size_t(element)];
  for (std::size_t i = 0; i < std::size_t(element); ++i) {  // skip elements before the splats
    detail::PlyElementReader skipper(in, header, i, std::vector<int>(header.elements[i].properties.size(), -1));
    skipper.skip_all();
  }
  std::vector<int> slots(e.properties.size(), -1);
  std::array<bool, kNames.size()> present{};
  for (std::size_t k = 0; k < kNames.size(); ++k) {
    const int p = e.find(kNames[k]);
    if (p < 0) {
      if (k < kRequired) in.fail_at(0, 1, std::string("property '") + kNames[k] + "' in element 'splat'");
      continue;
    }
    if (e.properties[std::size_t(p)].is_list) in.fail_at(0, 1, std::string("scalar property '") + kNames[k] + "'");
    slots[std::size_t(p)] = int(k);
    present[k] = true;
  }
  detail::PlyElementReader reader(in, header, std::size_t(element), slots);
  std::vector<Splat> out;
  out.reserve(std::size_t(reader.plausible_remaining()));  // never the header's count alone
  std::array<double, kNames.size()> v{};
  while (reader.remaining()) {
    v.fill(0.0);
    v[14] = v[15] = v[16] = 200.0;
    v[19] = v[22] = 1.0;  // inactive clip lines
    reader.read(v.data());
    double sum = 0.0;
    for (double x : v) sum += x;
    if (!std::isfinite(sum))
      in.fail_at(reader.record_offset(), reader.record_line(), "finite splat values (found NaN or Inf)");
    Splat s;
    s.center = glm::dvec3(v[0], v[1], v[2]) + glm::dvec3(v[23], v[24], v[25]);
    s.axis_u = glm::vec3(float(v[3]), float(v[4]), float(v[5]));
    s.axis_v = glm::vec3(float(v[6]), float(v[7]), float(v[8]));
    s.normal = glm::vec3(float(v[9]), float(v[10]), float(v[11]));
    s.alpha = float(v[12]);
    s.beta = float(v[13]);
    const detail::PlyType color_type = present[14] ? e.properties[std::size_t(e.find("red"))].type
                                                   : detail::PlyType::UInt8;
    s.color = {detail::ply_color_channel(v[14], color_type), detail::ply_color_channel(v[15], color_type),
               detail::ply_color_channel(v[16], color_type)};
    s.clip[0] = {float(v[17]), float(v[18]), float(v[19])};
    s.clip[1] = {float(v[20]), float(v[21]), float(v[22])};
    out.push_back(s);
  }
  return out;
}

bool is_splat_ply(const std::string& path) {
  if (path.size() < 4 || detail::lower_extension(path) != ".ply") return false;
  try {
    detail::ByteStream in(path);
    return detail::read_ply_header(in).find("splat") >= 0;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace ps
