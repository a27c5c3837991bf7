// render::ssim against a direct evaluation of Wang et al.'s Eq. 13 (a 2-d 11 x 11 Gaussian window per
// pixel, no separable filtering, no shared code) on random images, and against closed forms: 1 for
// equal images, (2 ab + C1) / (a^2 + b^2 + C1) for two flat images of luma a and b.
#include "render/image_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ps::render {
namespace {

Image random_image(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  Image img{w, h, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h) * 4, 255)};
  for (std::size_t i = 0; i < img.rgba.size(); ++i)
    if (i % 4 != 3) img.rgba[i] = std::uint8_t(rng() % 256);
  return img;
}

Image flat_image(int w, int h, std::uint8_t v) {
  return {w, h, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h) * 4, v)};
}

double direct_ssim(const Image& a, const Image& b) {
  auto Y = [](const Image& im, int x, int y) {
    const std::uint8_t* p = &im.rgba[(std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * 4];
    return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
  };
  double g[11][11], sum = 0.0;
  for (int j = 0; j < 11; ++j)
    for (int i = 0; i < 11; ++i) sum += g[j][i] = std::exp(-((i - 5) * (i - 5) + (j - 5) * (j - 5)) / (2 * 2.25));
  const double c1 = 6.5025, c2 = 58.5225;
  double total = 0.0;
  int n = 0;
  for (int y = 0; y + 11 <= a.height; ++y)
    for (int x = 0; x + 11 <= a.width; ++x, ++n) {
      double mx = 0, my = 0;
      for (int j = 0; j < 11; ++j)
        for (int i = 0; i < 11; ++i) mx += g[j][i] / sum * Y(a, x + i, y + j), my += g[j][i] / sum * Y(b, x + i, y + j);
      double vx = 0, vy = 0, cxy = 0;
      for (int j = 0; j < 11; ++j)
        for (int i = 0; i < 11; ++i) {
          const double dx = Y(a, x + i, y + j) - mx, dy = Y(b, x + i, y + j) - my;
          vx += g[j][i] / sum * dx * dx, vy += g[j][i] / sum * dy * dy, cxy += g[j][i] / sum * dx * dy;
        }
      total += (2 * mx * my + c1) * (2 * cxy + c2) / ((mx * mx + my * my + c1) * (vx + vy + c2));
    }
  return total / n;
}

TEST(Ssim, MatchesADirectEvaluation) {
  const Image a = random_image(31, 23, 1), b = random_image(31, 23, 2);
  Image c = a;  // a lightly perturbed copy: SSIM near but below 1
  for (std::size_t i = 0; i < c.rgba.size(); i += 7) c.rgba[i] = std::uint8_t(std::min(255, c.rgba[i] + 20));
  EXPECT_NEAR(ssim(a, b), direct_ssim(a, b), 1e-9);
  EXPECT_NEAR(ssim(a, c), direct_ssim(a, c), 1e-9);
  EXPECT_LT(ssim(a, b), 0.2) << "independent noise";
  EXPECT_GT(ssim(a, c), 0.8);
  EXPECT_LT(ssim(a, c), 1.0);
}

TEST(Ssim, ClosedForms) {
  const Image a = random_image(16, 12, 3);
  EXPECT_DOUBLE_EQ(ssim(a, a), 1.0);
  const double c1 = 6.5025, va = 100.0, vb = 180.0;
  EXPECT_NEAR(ssim(flat_image(20, 20, 100), flat_image(20, 20, 180)), (2 * va * vb + c1) / (va * va + vb * vb + c1),
              1e-9);
}

TEST(Ssim, RejectsMismatchedOrTinyImages) {
  EXPECT_THROW(ssim(flat_image(20, 20, 1), flat_image(21, 20, 1)), std::invalid_argument);
  EXPECT_THROW(ssim(flat_image(10, 20, 1), flat_image(10, 20, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace ps::render
