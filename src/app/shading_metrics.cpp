#include "app/shading_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ps::app {

RenderedView read_view(const render::RenderTarget& target) {
  RenderedView v;
  v.width = target.width(), v.height = target.height();
  v.color = render::image_from_gl(target.read_color(), v.width, v.height);
  const std::vector<float> up = target.read_surface();
  v.surface.resize(up.size());
  const std::size_t row = std::size_t(v.width) * 4;
  for (int y = 0; y < v.height; ++y)
    std::copy_n(up.begin() + std::ptrdiff_t(std::size_t(v.height - 1 - y) * row), row,
                v.surface.begin() + std::ptrdiff_t(std::size_t(y) * row));
  return v;
}

std::vector<std::uint8_t> interior_mask(const RenderedView& a, const RenderedView& b, int inset) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("interior_mask: view sizes differ");
  const int w = a.width, h = a.height;
  std::vector<std::uint8_t> both(std::size_t(w) * std::size_t(h)), rows(both.size()), out(both.size());
  for (std::size_t i = 0; i < both.size(); ++i) both[i] = a.covered(i) && b.covered(i);
  // Separable erosion by a (2 inset + 1) square: a pixel stays if its whole row window, then column window,
  // stays. Pixels whose window leaves the image are dropped (the image border counts as uncovered).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool keep = x - inset >= 0 && x + inset < w;
      for (int d = -inset; keep && d <= inset; ++d) keep = both[std::size_t(y) * w + std::size_t(x + d)];
      rows[std::size_t(y) * w + std::size_t(x)] = keep;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool keep = y - inset >= 0 && y + inset < h;
      for (int d = -inset; keep && d <= inset; ++d) keep = rows[std::size_t(y + d) * w + std::size_t(x)];
      out[std::size_t(y) * w + std::size_t(x)] = keep;
    }
  return out;
}

namespace {

double normal_angle_deg(const float* a, const float* b) {
  const double la = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
  const double lb = std::sqrt(double(b[0]) * b[0] + double(b[1]) * b[1] + double(b[2]) * b[2]);
  if (la <= 0.0 || lb <= 0.0) return 90.0;
  const double c = std::abs(double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2]) / (la * lb);
  return std::acos(std::min(c, 1.0)) * 180.0 / std::numbers::pi;
}

}  // namespace

ShadingErrors compare_views(const RenderedView& reference, const RenderedView& test, int inset) {
  if (reference.width != test.width || reference.height != test.height)
    throw std::invalid_argument("compare_views: view sizes differ");
  ShadingErrors e;
  const std::size_t n = std::size_t(reference.width) * std::size_t(reference.height);
  for (std::size_t i = 0; i < n; ++i) {
    e.reference_pixels += reference.covered(i);
    e.silhouette_pixels += reference.covered(i) != test.covered(i);
  }
  e.silhouette_fraction = e.reference_pixels ? double(e.silhouette_pixels) / double(e.reference_pixels) : 0.0;
  const std::vector<std::uint8_t> mask = interior_mask(reference, test, inset);
  double se = 0.0, angle_sq = 0.0;
  std::vector<double> angles;
  for (std::size_t i = 0; i < n; ++i) {
    if (!mask[i]) continue;
    ++e.compared;
    for (int k = 0; k < 3; ++k) {
      const double d = double(reference.color.rgba[4 * i + std::size_t(k)]) - double(test.color.rgba[4 * i + std::size_t(k)]);
      se += d * d;
    }
    const double a = normal_angle_deg(&reference.surface[4 * i], &test.surface[4 * i]);
    angles.push_back(a);
    angle_sq += a * a;
  }
  if (!e.compared) {
    e.psnr_db = e.ssim = e.median_normal_deg = e.rms_normal_deg = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  const double mse = se / double(3 * e.compared);
  e.psnr_db = mse > 0.0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
  e.ssim = render::ssim(reference.color, test.color, mask);
  std::nth_element(angles.begin(), angles.begin() + std::ptrdiff_t(angles.size() / 2), angles.end());
  e.median_normal_deg = angles[angles.size() / 2];
  e.rms_normal_deg = std::sqrt(angle_sq / double(e.compared));
  return e;
}

render::Image error_heat_map(const RenderedView& reference, const RenderedView& test, int inset, int full_scale) {
  const std::vector<std::uint8_t> mask = interior_mask(reference, test, inset);
  render::Image out;
  out.width = reference.width, out.height = reference.height;
  out.rgba.assign(mask.size() * 4, 255);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    std::uint8_t* p = &out.rgba[4 * i];
    if (reference.covered(i) != test.covered(i)) {
      p[0] = 40, p[1] = 90, p[2] = 255;
    } else if (!mask[i]) {
      p[0] = p[1] = p[2] = reference.covered(i) ? 200 : 235;
    } else {
      int d = 0;
      for (int k = 0; k < 3; ++k)
        d = std::max(d, std::abs(int(reference.color.rgba[4 * i + std::size_t(k)]) - int(test.color.rgba[4 * i + std::size_t(k)])));
      const double t = std::min(1.0, double(d) / double(std::max(full_scale, 1)));  // black, red, yellow, white
      p[0] = std::uint8_t(255.0 * std::min(1.0, 3.0 * t));
      p[1] = std::uint8_t(255.0 * std::clamp(3.0 * t - 1.0, 0.0, 1.0));
      p[2] = std::uint8_t(255.0 * std::clamp(3.0 * t - 2.0, 0.0, 1.0));
    }
  }
  return out;
}

}  // namespace ps::app
