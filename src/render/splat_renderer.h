// Phong splat rendering (Botsch, Spernat, Kobbelt 2004, Sec. 4): visibility, accumulation and
// normalization passes over GPU batches of splats.
#pragma once

#include "render/frame.h"
#include "splat/splat.h"

#include <glm/glm.hpp>

#include <span>

namespace ps::render {

/// Splats on the GPU, stored relative to `origin` (double) so that float positions stay small.
class SplatBatch {
 public:
  /// Uploads `splats`; origin defaults to the centre of their bounding box.
  explicit SplatBatch(std::span<const Splat> splats);
  SplatBatch(std::span<const Splat> splats, const glm::dvec3& origin);
  ~SplatBatch();
  SplatBatch(const SplatBatch&) = delete;
  SplatBatch& operator=(const SplatBatch&) = delete;

  std::size_t size() const { return count_; }
  const glm::dvec3& origin() const { return origin_; }
  std::size_t gpu_bytes() const;
  unsigned vao() const { return vao_; }

 private:
  void upload(std::span<const Splat> splats);
  std::size_t count_ = 0;
  glm::dvec3 origin_{0.0};
  unsigned vao_ = 0, vbo_ = 0;
};

class SplatRenderer {
 public:
  SplatRenderer();  ///< compiles the pass programs (needs a current context)
  ~SplatRenderer();
  SplatRenderer(const SplatRenderer&) = delete;
  SplatRenderer& operator=(const SplatRenderer&) = delete;

  /// Renders `batches` into `target` (cleared first) and resolves it. Returns the frame's statistics.
  FrameStats render(const Camera& camera, std::span<const SplatBatch* const> batches, RenderTarget& target,
                    const RenderSettings& settings);
  /// Baseline for benchmarks: the splat centres as one-pixel GL_POINTS, same target and resolve.
  FrameStats render_points(const Camera& camera, std::span<const SplatBatch* const> batches, RenderTarget& target,
                           const RenderSettings& settings);

  FrameContext& frame() { return frame_; }

 private:
  /// Common start of a frame: counts, Frame block, cleared targets, accumulation framebuffer bound.
  FrameStats begin(const Camera& camera, std::span<const SplatBatch* const> batches, RenderTarget& target,
                   const RenderSettings& settings);
  void draw(const Program& program, std::span<const SplatBatch* const> batches, bool cull, GLenum primitive);

  FrameContext frame_;
  Program visibility_, accumulate_flat_, accumulate_phong_, opaque_flat_, points_;
  PassTimer timer_;
  unsigned counters_ = 0;  // SSBO: splats that produced a quad in the last accumulation pass
};

}  // namespace ps::render
