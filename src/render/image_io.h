// Writing (and, for golden-image tests, reading) the images a render produces.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ps::render {

/// An 8-bit RGBA image, rows top-down.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
};

/// Flips OpenGL's bottom-up rows into an Image.
Image image_from_gl(const std::vector<std::uint8_t>& rgba_bottom_up, int width, int height);

/// Writes a PNG (RGB, or RGBA when keep_alpha). Written to path + ".partial" and renamed into place.
/// Throws std::runtime_error on failure.
void write_png(const std::string& path, const Image& image, bool keep_alpha = false);
/// Reads a PNG into RGBA. Throws InputError.
Image read_png(const std::string& path);

/// Writes a single-channel float image as PFM (Pf, little-endian, rows bottom-up as PFM wants), e.g. the
/// eye-space depth. `values` are bottom-up (OpenGL order). Atomic like write_png.
void write_pfm(const std::string& path, const std::vector<float>& values, int width, int height);

/// Peak signal-to-noise ratio over RGB in dB (infinity for identical images). Sizes must match.
double psnr(const Image& a, const Image& b);

/// Mean structural similarity (Wang, Bovik, Sheikh, Simoncelli 2004, Eq. 13) of the images' luma
/// (Y = 0.299 R + 0.587 G + 0.114 B of the stored 8-bit values): Gaussian windows of 11 x 11 pixels,
/// sigma 1.5, at every pixel whose window lies inside the image; C1 = (0.01 L)^2, C2 = (0.03 L)^2 with
/// L = 255. 1 for identical images. Sizes must match and be at least 11 x 11 (std::invalid_argument).
double ssim(const Image& a, const Image& b);

/// The same mean taken only over the windows centred on pixels where `mask` (one byte per pixel, rows top
/// down as in Image, nonzero = in) is set; NaN when no such window lies inside the image.
double ssim(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask);

}  // namespace ps::render
