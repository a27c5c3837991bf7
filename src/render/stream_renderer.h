// Drawing a store through the streaming runtime (stream/streamer.h): the GPU splat pool that holds the
// 32-byte compact records unchanged, the uploads and moves a FramePlan asks for, and the indirect
// multi-draw of the frame's cut (one command per contiguous payload range, decoded in the vertex stage).
#pragma once

#include "render/splat_renderer.h"
#include "stream/streamer.h"

#include <cstdint>
#include <string>
#include <vector>

namespace ps::render {

/// A GL buffer of compact records that grows (by doubling, copying what it holds) up to `max_bytes`.
class SplatPool {
 public:
  explicit SplatPool(std::uint64_t max_bytes);
  ~SplatPool();
  SplatPool(const SplatPool&) = delete;
  SplatPool& operator=(const SplatPool&) = delete;

  /// Carries out the plan's moves (into a new buffer) and uploads, growing the buffer to the plan's
  /// pool_bytes_needed first. Never larger than max_bytes.
  void apply(const stream::FramePlan& plan);
  unsigned buffer() const { return buffer_; }
  std::uint64_t capacity() const { return capacity_; }

 private:
  void grow(std::uint64_t bytes);
  std::uint64_t max_, capacity_ = 0;
  unsigned buffer_ = 0;
};

/// The view the runtime selects for: the camera's eye, rotation, field of view and near plane, and
/// the target's aspect and height.
stream::StreamView stream_view_of(const Camera& camera, int width, int height);

struct StreamFrame {
  stream::StreamStats stream;
  FrameStats render;
  double ms_upload = 0.0;  ///< CPU time of the upload and move calls (GL may defer the copies)
  double ms_draw = 0.0;    ///< GPU time of the passes (timer queries)
  std::vector<std::string> warnings;
};

/// Owns the pool and draws frames of a Streamer (needs a current GL context for its whole life).
class StreamRenderer {
 public:
  explicit StreamRenderer(stream::Streamer& streamer);

  /// Uploads the pinned top (Streamer::prime) in steps of at most one upload budget. Returns the
  /// warnings of nodes that could not be loaded.
  std::vector<std::string> prime();
  /// Streams and draws one frame of `camera` into `target`.
  StreamFrame render(const Camera& camera, RenderTarget& target, const RenderSettings& settings);
  /// Streams one frame (selection, loads, uploads) without drawing it, for a target of width x height.
  StreamFrame stream(const Camera& camera, int width, int height);
  const SplatPool& pool() const { return pool_; }
  void warm_up() { renderer_.warm_up(); }  ///< SplatRenderer::warm_up

 private:
  StreamFrame advance(const Camera& camera, int width, int height);
  stream::Streamer& streamer_;
  SplatPool pool_;
  SplatRenderer renderer_;
  std::vector<DrawArraysIndirectCommand> commands_, visible_commands_, blend_commands_;
  std::vector<GpuNodeDraw> nodes_;
  stream::FramePlan plan_;  ///< reused from frame to frame
};

}  // namespace ps::render
