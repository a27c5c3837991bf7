// What every pass of a frame shares: settings, lights, the Frame uniform block, GL state for reversed-Z,
// timing, and the normalization pass that turns accumulated weights into the final image.
#pragma once

#include "render/camera.h"
#include "render/render_target.h"
#include "render/shader.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace ps::render {

/// flat: constant normal, no blending; gouraud: constant normal, Gaussian blending; phong: the linear
/// normal field of Eq. 2 with blending (the paper); the same splats for all three.
enum class ShadingMode { flat, gouraud, phong };
const char* to_string(ShadingMode m);
/// Parses "flat", "gouraud", "phong"; throws std::invalid_argument otherwise.
ShadingMode parse_shading_mode(const std::string& s);

struct DirectionalLight {
  glm::dvec3 direction{0.0, 0.0, 1.0};  ///< towards the light, world space
  glm::vec3 color{1.0f};                ///< linear intensity
};

struct RenderSettings {
  ShadingMode mode = ShadingMode::phong;
  glm::vec3 background{1.0f};  ///< sRGB
  bool cull_backfaces = false;  ///< drop splats whose centre normal and plane both face away (closed models)
  float gaussian_sigma = 0.4f;  ///< blending kernel exp(-r^2 / 2 sigma^2), r in units of the splat radius
  float visibility_offset = 0.1f;  ///< visibility-pass depth offset along the splat centre's view ray, in radii
  float ambient = 0.08f, diffuse = 0.85f, specular = 0.35f, shininess = 48.0f;
  float headlight = 1.0f;  ///< intensity of the light at the eye
  /// Every pass takes its per-pixel depth from the rasterizer: the depth of the splat's plane at the
  /// quad's corners interpolates exactly to each pixel's ray-plane depth (splat_vs.glsl), so the test runs
  /// before the fragment stage and hidden fragments cost no shading. false: the fragment stage computes
  /// the depth and writes gl_FragDepth, which makes every driver test after shading (the reference; the
  /// pictures agree to float rounding, test_render_splat).
  bool early_depth_test = true;
  std::vector<DirectionalLight> lights;  ///< up to PS_MAX_LIGHTS - 1 more
};

/// What a frame did; milliseconds from GL timer queries.
struct FrameStats {
  std::size_t submitted = 0;  ///< splats (or triangles) sent
  std::size_t drawn = 0;      ///< splats that produced a quad (the rest were culled: off-screen, back-facing)
  double ms_visibility = 0.0, ms_accumulate = 0.0, ms_normalize = 0.0;
  double ms_total() const { return ms_visibility + ms_accumulate + ms_normalize; }
};

/// GL timer query around a pass (GL_TIME_ELAPSED); result() waits for the GPU.
class PassTimer {
 public:
  PassTimer();
  ~PassTimer();
  PassTimer(const PassTimer&) = delete;
  PassTimer& operator=(const PassTimer&) = delete;
  void begin();
  void end();
  double result_ms() const;

 private:
  unsigned id_ = 0;
};

/// Owns the Frame uniform buffer and the normalization program. begin() fills the block for a camera
/// and target and sets reversed-Z state; origin_eye() is what a batch at `origin` gets as its offset.
class FrameContext {
 public:
  FrameContext();
  ~FrameContext();
  FrameContext(const FrameContext&) = delete;
  FrameContext& operator=(const FrameContext&) = delete;

  void begin(const Camera& camera, const RenderTarget& target, const RenderSettings& settings);
  /// Eye-space position of a batch origin, computed in double: (R (origin - eye)) as float.
  glm::vec3 origin_eye(const glm::dvec3& origin) const;
  /// Normalization pass: accumulation targets -> resolved colour and surface. Returns milliseconds.
  /// `fade_coverage`: a frame with fades (stream/fade.h). The ordinary splats (M, the picture after the
  /// fade) and the blend-only fading parents (P, PS_OUT_BLEND, drawn through passes of their own) are
  /// normalized separately; where the parent lies in front of (or within 5% of the depth of) the surface M
  /// shows, or only fading children make M, the pixel is mix(M, P, 1 - w) with 1 - w from PS_OUT_COVER;
  /// where only the parent covers, P over the background; elsewhere M (shaders/normalize_fs.glsl).
  double resolve(RenderTarget& target, bool fade_coverage = false);

 private:
  unsigned ubo_ = 0, empty_vao_ = 0;
  Program normalize_;
  Camera camera_;
  glm::dmat3 rotation_{1.0};
  PassTimer timer_;
};

}  // namespace ps::render
