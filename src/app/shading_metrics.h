// Image error where it means something (issue 11): shading compared on the pixels both images cover, a few
// pixels inside both silhouettes, and the silhouettes compared on their own. Full-image PSNR mixes the
// two and is dominated by edge alignment.
#pragma once

#include "render/image_io.h"
#include "render/render_target.h"

#include <cstdint>
#include <vector>

namespace ps::app {

/// One rendered view: the resolved colour and the surface image (eye-space normal xyz, eye depth; depth 0
/// where nothing was drawn), both with rows top down.
struct RenderedView {
  render::Image color;
  std::vector<float> surface;  ///< 4 floats a pixel
  int width = 0, height = 0;
  bool covered(std::size_t pixel) const { return surface[4 * pixel + 3] > 0.0f; }
};

/// Reads `target` after a frame (render targets store rows bottom up; this flips them).
RenderedView read_view(const render::RenderTarget& target);

struct ShadingErrors {
  std::size_t reference_pixels = 0;   ///< pixels the reference covers
  std::size_t compared = 0;           ///< pixels covered by both, `inset` pixels inside both silhouettes
  double psnr_db = 0.0;               ///< RGB over the compared pixels (infinity when identical)
  double ssim = 0.0;                  ///< mean SSIM of the 11x11 windows centred on compared pixels
  double median_normal_deg = 0.0;     ///< angle between the normals, orientation ignored
  double rms_normal_deg = 0.0;
  std::size_t silhouette_pixels = 0;  ///< covered by exactly one of the two
  double silhouette_fraction = 0.0;   ///< silhouette_pixels / reference_pixels
};

/// The pixels covered in both views whose (2 inset + 1)^2 neighbourhood is covered in both (a square
/// erosion of the common coverage): one byte a pixel, rows top down.
std::vector<std::uint8_t> interior_mask(const RenderedView& a, const RenderedView& b, int inset);

/// `test` against `reference` (same size): shading on interior_mask(reference, test, inset), silhouettes
/// on the coverage masks. Throws std::invalid_argument for different sizes.
ShadingErrors compare_views(const RenderedView& reference, const RenderedView& test, int inset);

/// A false-colour heat map of the per-pixel RGB error (largest channel difference, 0 black .. `full_scale`
/// and above white through red and yellow) on the compared pixels; silhouette pixels blue, the rest grey.
render::Image error_heat_map(const RenderedView& reference, const RenderedView& test, int inset, int full_scale = 32);

}  // namespace ps::app
