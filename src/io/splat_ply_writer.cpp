// Writer for the splat PLY (docs/FORMAT.md). Each record is 95 bytes: the paper's 17 floats of a Phong
// splat (Sec. 4.1: centre, two scaled tangents, centre normal... here n-bar plus alpha, beta), an sRGB
// colour, two clip lines, and the float residual of the centre that restores double precision for scans
// far from the origin (x = x + x_lo, evaluated in double).
#include "io/splat_ply.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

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

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " " + path + ": " + std::strerror(errno));
}

}  // namespace

void write_splat_ply(const std::string& path, const std::vector<Splat>& splats) {
  const std::string partial = path + ".partial";
  std::FILE* f = std::fopen(partial.c_str(), "wb");
  if (!f) fail("cannot create", partial);
  std::string header = "ply\nformat binary_little_endian 1.0\n"
                       "comment phongsplat Phong splats (Botsch, Spernat, Kobbelt 2004); see docs/FORMAT.md\n"
                       "element splat " + std::to_string(splats.size()) + "\n" + kHeaderBody;
  bool ok = std::fwrite(header.data(), 1, header.size(), f) == header.size();

  std::vector<unsigned char> buf;
  buf.reserve(kRecordBytes * 4096);
  auto put = [&](float v) {
    unsigned char b[4];
    std::memcpy(b, &v, 4);  // the build is little-endian only (static_assert in the reader)
    buf.insert(buf.end(), b, b + 4);
  };
  for (std::size_t i = 0; ok && i < splats.size(); ++i) {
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
      ok = std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
      buf.clear();
    }
  }
  ok = (std::fflush(f) == 0) && ok;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(partial.c_str());
    fail("cannot write", partial);
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) {
    std::remove(partial.c_str());
    fail("cannot rename into place", path);
  }
}

}  // namespace ps
