#include "render/image_io.h"

#include "io/atomic_file.h"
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

Image image_from_gl(const std::vector<std::uint8_t>& rgba, int width, int height) {
  Image img{width, height, std::vector<std::uint8_t>(rgba.size())};
  const std::size_t row = std::size_t(width) * 4;
  for (int y = 0; y < height; ++y)
    std::memcpy(img.rgba.data() + std::size_t(y) * row, rgba.data() + std::size_t(height - 1 - y) * row, row);
  return img;
}

void write_png(const std::string& path, const Image& image, bool keep_alpha) {
  const int comp = keep_alpha ? 4 : 3;
  std::vector<std::uint8_t> px;
  if (keep_alpha) {
    px = image.rgba;
  } else {
    px.reserve(std::size_t(image.width) * std::size_t(image.height) * 3);
    for (std::size_t i = 0; i < image.rgba.size(); i += 4) px.insert(px.end(), image.rgba.begin() + long(i), image.rgba.begin() + long(i) + 3);
  }
  std::vector<std::uint8_t> png;  // encoded in memory, then written whole
  const int ok = stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<std::uint8_t>*>(context);
        out->insert(out->end(), static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
      },
      &png, image.width, image.height, comp, px.data(), image.width * comp);
  if (!ok) throw std::runtime_error("cannot encode " + path + " as PNG (" + std::to_string(image.width) + " x " +
                                    std::to_string(image.height) + ")");
  write_file_atomic(path, png.data(), png.size());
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
  AtomicFile f(path);
  f.write("Pf\n" + std::to_string(width) + " " + std::to_string(height) + "\n-1.0\n");  // negative scale: little-endian
  f.write(values.data(), values.size() * sizeof(float));
  f.commit();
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

namespace {

std::vector<double> luma(const Image& img) {
  std::vector<double> y(std::size_t(img.width) * std::size_t(img.height));
  for (std::size_t i = 0; i < y.size(); ++i)
    y[i] = 0.299 * img.rgba[4 * i] + 0.587 * img.rgba[4 * i + 1] + 0.114 * img.rgba[4 * i + 2];
  return y;
}

/// Separable Gaussian filtering of `in` (w x h), kept where the window fits: (w - 10) x (h - 10) values.
std::vector<double> blur(const std::vector<double>& in, int w, int h, const double (&k)[11]) {
  const int ow = w - 10, oh = h - 10;
  std::vector<double> rows(std::size_t(ow) * std::size_t(h)), out(std::size_t(ow) * std::size_t(oh));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < ow; ++x) {
      double s = 0.0;
      for (int i = 0; i < 11; ++i) s += k[i] * in[std::size_t(y) * std::size_t(w) + std::size_t(x + i)];
      rows[std::size_t(y) * std::size_t(ow) + std::size_t(x)] = s;
    }
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      double s = 0.0;
      for (int i = 0; i < 11; ++i) s += k[i] * rows[std::size_t(y + i) * std::size_t(ow) + std::size_t(x)];
      out[std::size_t(y) * std::size_t(ow) + std::size_t(x)] = s;
    }
  return out;
}

}  // namespace

double ssim(const Image& a, const Image& b) { return ssim(a, b, {}); }

double ssim(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("ssim: image sizes differ");
  if (!mask.empty() && mask.size() != std::size_t(a.width) * std::size_t(a.height))
    throw std::invalid_argument("ssim: the mask is not one byte per pixel");
  if (a.width < 11 || a.height < 11) throw std::invalid_argument("ssim: images smaller than the 11 x 11 window");
  double k[11], sum = 0.0;
  for (int i = 0; i < 11; ++i) sum += k[i] = std::exp(-0.5 * double((i - 5) * (i - 5)) / (1.5 * 1.5));
  for (double& v : k) v /= sum;
  const int w = a.width, h = a.height;
  const std::vector<double> x = luma(a), y = luma(b);
  std::vector<double> xx(x.size()), yy(x.size()), xy(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) xx[i] = x[i] * x[i], yy[i] = y[i] * y[i], xy[i] = x[i] * y[i];
  const std::vector<double> mx = blur(x, w, h, k), my = blur(y, w, h, k), sxx = blur(xx, w, h, k),
                            syy = blur(yy, w, h, k), sxy = blur(xy, w, h, k);
  const double c1 = (0.01 * 255.0) * (0.01 * 255.0), c2 = (0.03 * 255.0) * (0.03 * 255.0);
  double total = 0.0;
  std::size_t count = 0;
  const int ow = w - 10;
  for (std::size_t i = 0; i < mx.size(); ++i) {
    // Window i is centred on pixel (i % ow + 5, i / ow + 5).
    if (!mask.empty() && !mask[(i / std::size_t(ow) + 5) * std::size_t(w) + i % std::size_t(ow) + 5]) continue;
    const double vx = sxx[i] - mx[i] * mx[i], vy = syy[i] - my[i] * my[i], cov = sxy[i] - mx[i] * my[i];
    total += ((2.0 * mx[i] * my[i] + c1) * (2.0 * cov + c2)) /
             ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
    ++count;
  }
  return count ? total / double(count) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace ps::render
