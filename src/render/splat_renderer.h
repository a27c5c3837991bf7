// Phong splat rendering (Botsch, Spernat, Kobbelt 2004, Sec. 4): visibility, accumulation and
// normalization passes over GPU batches of splats.
#pragma once

#include "render/frame.h"
#include "render/gpu_layout.h"
#include "splat/splat.h"

#include <glm/glm.hpp>

#include <functional>
#include <memory>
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

/// Compact splats (32-byte store records) in a GPU pool, drawn by one indirect multi-draw per pass:
/// command i draws `instance_count` records from record `base_instance` on, decoded in the frame of
/// `nodes[i]` (stream_renderer.h builds these from a streamed cut).
struct CompactDraws {
  unsigned pool = 0;  ///< GL buffer of records (PS_COMPACT_STRIDE bytes each)
  std::span<const DrawArraysIndirectCommand> commands;
  std::span<const GpuNodeDraw> nodes;  ///< one per command; `weight` scales the Gaussian blending weights
  /// With blend-only ranges (fades, stream/fade.h), one entry per command each: `visible_commands` has the
  /// blend-only ones at instance_count 0 (the visibility pass, the main accumulation, flat mode) and
  /// `blend_commands` only them (their own passes into the blend framebuffer). Empty: no blend-only
  /// ranges. When any node's weight is not 1, the resolve mixes the two pictures (frame.h).
  std::span<const DrawArraysIndirectCommand> visible_commands, blend_commands;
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
  /// Renders compact splats from a pool (same passes, same settings).
  FrameStats render_compact(const Camera& camera, const CompactDraws& draws, RenderTarget& target,
                            const RenderSettings& settings);
  /// Baseline for benchmarks: the splat centres as one-pixel GL_POINTS, same target and resolve.
  FrameStats render_points(const Camera& camera, std::span<const SplatBatch* const> batches, RenderTarget& target,
                           const RenderSettings& settings);

  FrameContext& frame() { return frame_; }

  /// Draws a one-splat frame through every program and GL state the passes use (each mode; batch and
  /// compact input; with and without fades) into a small target and waits for it. Drivers that compile
  /// a variant of a shader for each state on first use (llvmpipe does) then do it here, before a viewer's
  /// first frame, instead of stalling the first frames that meet each state (measured on llvmpipe: the
  /// first frame with fades took 210 ms longer than the next).
  void warm_up();

 private:
  struct Passes {
    Program visibility, accumulate_flat, accumulate_phong, opaque_flat;
  };
  static Passes make_passes(const std::vector<std::string>& defines);
  /// `early` or, when settings.early_depth_test is off, its LATE_DEPTH_TEST twin (`late`, made on first use).
  const Passes& passes_for(const Passes& early, std::unique_ptr<Passes>& late, bool compact,
                           const RenderSettings& settings);
  /// Common start of a frame: Frame block, cleared targets, accumulation framebuffer bound.
  void begin(const Camera& camera, RenderTarget& target, const RenderSettings& settings);
  /// The visibility, accumulation and normalization passes; `draw` issues one pass's draw calls.
  /// `fading`: some node draws with a weight other than 1, so the resolve mixes in the fade targets.
  FrameStats run_passes(const Passes& passes, RenderTarget& target, const RenderSettings& settings, bool fading,
                        const std::function<void(const Program&)>& draw);
  void draw(const Program& program, std::span<const SplatBatch* const> batches, bool cull, GLenum primitive);

  FrameContext frame_;
  Passes batch_passes_, compact_passes_;
  std::unique_ptr<Passes> late_batch_passes_, late_compact_passes_;  // early_depth_test off: made when first asked
  Program points_;
  PassTimer timer_;
  unsigned counters_ = 0;  // SSBO: splats that produced a quad in the last accumulation pass
  unsigned compact_vao_ = 0, indirect_ = 0, blend_indirect_ = 0, node_draws_ = 0;  // compact draws
  std::size_t indirect_capacity_ = 0, blend_indirect_capacity_ = 0, node_draws_capacity_ = 0;  // bytes
};

}  // namespace ps::render
