#include "render/image_io.h"

#include "io/input_error.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace ps::render {
namespace {

void commit(const std::string& partial, const std::string& path, bool ok) {
  if (!ok || std::rename(partial.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(partial.c_str());
    throw std::runtime_error("cannot write " + path + ": " + why);
  }
}

}  // namespace

Image image_from_gl(const std::vector<std::uint8_t>& rgba, int width, int height) {
  Image img{width, height, std::vector<std::uint8_t>(rgba.size())};
  const std::size_t row = std::size_t(width) * 4;
  for (int y = 0; y < height; ++y)
    std::memcpy(img.rgba.data() + std::size_t(y) * row, rgba.data() + std::size_t(height - 1 - y) * row, row);
  return img;
}

void write_png(const std::string& path, const Image& image, bool keep_alpha) {
  const std::string partial = path + ".partial";
  const int comp = keep_alpha ? 4 : 3;
  std::vector<std::uint8_t> px;
  if (keep_alpha) {
    px = image.rgba;
  } else {
    px.reserve(std::size_t(image.width) * std::size_t(image.height) * 3);
    for (std::size_t i = 0; i < image.rgba.size(); i += 4) px.insert(px.end(), image.rgba.begin() + long(i), image.rgba.begin() + long(i) + 3);
  }
  errno = 0;
  const int ok = stbi_write_png(partial.c_str(), image.width, image.height, comp, px.data(), image.width * comp);
  commit(partial, path, ok != 0);
}

Image read_png(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
  if (!data) throw InputError(path, 0, 0, std::string("a PNG image (") + stbi_failure_reason() + ")");
  Image img{w, h, std::vector<std::uint8_t>(data, data + std::size_t(w) * std::size_t(h) * 4)};
  stbi_image_free(data);
  return img;
}

void write_pfm(const std::string& path, const std::vector<float>& values, int width, int height) {
  const std::string partial = path + ".partial";
  std::FILE* f = std::fopen(partial.c_str(), "wb");
  if (!f) commit(partial, path, false);
  bool ok = std::fprintf(f, "Pf\n%d %d\n-1.0\n", width, height) > 0;  // negative scale: little-endian
  ok = ok && std::fwrite(values.data(), sizeof(float), values.size(), f) == values.size();
  ok = (std::fclose(f) == 0) && ok;
  commit(partial, path, ok);
}

double psnr(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("psnr: image sizes differ");
  double se = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4)
    for (int c = 0; c < 3; ++c, ++n) {
      const double d = double(a.rgba[i + std::size_t(c)]) - double(b.rgba[i + std::size_t(c)]);
      se += d * d;
    }
  if (se == 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 / (se / double(n)));
}

}  // namespace ps::render
