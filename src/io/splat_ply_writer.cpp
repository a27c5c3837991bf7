// Writer for the splat PLY (docs/FORMAT.md). Each record is 95 bytes: the paper's 17 floats of a Phong
// splat (Sec. 4.1: centre, two scaled tangents, centre normal... here n-bar plus alpha, beta), an sRGB
// colour, two clip lines, and the float residual of the centre that restores double precision for scans
// far from the origin (x = x + x_lo, evaluated in double).
#include "io/splat_ply.h"
#include "io/little_endian.h"

#include "io/atomic_file.h"

#include <cstdio>
#include <cstring>

namespace ps {
namespace {

constexpr const char* kHeaderBody =
    "property float x\nproperty float y\nproperty float z\n"
    "property float ux\nproperty float uy\nproperty float uz\n"
    "property float vx\nproperty float vy\nproperty float vz\n"
    "property float nx\nproperty float ny\nproperty float nz\n"
    "property float alpha\nproperty float beta\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    "property float clip0_a\nproperty float clip0_b\nproperty float clip0_c\n"
    "property float clip1_a\nproperty float clip1_b\nproperty float clip1_c\n"
    "property float x_lo\nproperty float y_lo\nproperty float z_lo\n"
    "end_header\n";

constexpr std::size_t kRecordBytes = 23 * 4 + 3;

}  // namespace

void write_splat_ply(const std::string& path, const std::vector<Splat>& splats, const Bounds* bounds) {
  AtomicFile f(path);
  std::string header = "ply\nformat binary_little_endian 1.0\n"
                       "comment phongsplat Phong splats (Botsch, Spernat, Kobbelt 2004); see docs/FORMAT.md\n";
  if (bounds && !bounds->empty()) {
    char line[200];
    std::snprintf(line, sizeof line, "comment bounds %.17g %.17g %.17g %.17g %.17g %.17g\n", bounds->min.x,
                  bounds->min.y, bounds->min.z, bounds->max.x, bounds->max.y, bounds->max.z);
    header += line;
  }
  header += "element splat " + std::to_string(splats.size()) + "\n" + kHeaderBody;
  f.write(header);

  std::vector<unsigned char> buf;
  buf.reserve(kRecordBytes * 4096);
  auto put = [&](float v) { append_le(buf, v); };
  for (std::size_t i = 0; i < splats.size(); ++i) {
    const Splat& s = splats[i];
    const glm::vec3 c(s.center);
    for (int k = 0; k < 3; ++k) put(c[k]);
    for (int k = 0; k < 3; ++k) put(s.axis_u[k]);
    for (int k = 0; k < 3; ++k) put(s.axis_v[k]);
    for (int k = 0; k < 3; ++k) put(s.normal[k]);
    put(s.alpha);
    put(s.beta);
    buf.insert(buf.end(), {s.color.x, s.color.y, s.color.z});
    for (const ClipLine& l : s.clip) put(l.a), put(l.b), put(l.c);
    for (int k = 0; k < 3; ++k) put(float(s.center[k] - double(c[k])));
    if (buf.size() >= kRecordBytes * 4096 || i + 1 == splats.size()) {
      f.write(buf.data(), buf.size());
      buf.clear();
    }
  }
  f.commit();
}

}  // namespace ps
