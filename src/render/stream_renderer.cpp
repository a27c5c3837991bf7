#include "render/stream_renderer.h"

#include "render/gl_context.h"
#include "splat/compact_splat.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace ps::render {

SplatPool::SplatPool(std::uint64_t max_bytes) : max_(max_bytes) {}

SplatPool::~SplatPool() {
  glDeleteBuffers(1, &buffer_);
}

void SplatPool::grow(std::uint64_t bytes) {
  if (bytes <= capacity_) return;
  std::uint64_t cap = std::max<std::uint64_t>(capacity_, 1u << 20);
  while (cap < bytes) cap *= 2;
  cap = std::min(cap, max_);
  if (cap < bytes)
    throw GlError("splat pool: " + std::to_string(bytes) + " bytes asked of a budget of " + std::to_string(max_));
  GLuint fresh = 0;
  glCreateBuffers(1, &fresh);
  glNamedBufferStorage(fresh, GLsizeiptr(cap), nullptr, GL_DYNAMIC_STORAGE_BIT);
  if (buffer_ && capacity_) glCopyNamedBufferSubData(buffer_, fresh, 0, 0, GLsizeiptr(capacity_));
  glDeleteBuffers(1, &buffer_);
  buffer_ = fresh;
  capacity_ = cap;
  check_gl("splat pool grow");
}

void SplatPool::apply(const stream::FramePlan& plan) {
  grow(plan.pool_bytes_needed);
  if (!plan.moves.empty()) {
    GLuint fresh = 0;
    glCreateBuffers(1, &fresh);
    glNamedBufferStorage(fresh, GLsizeiptr(capacity_), nullptr, GL_DYNAMIC_STORAGE_BIT);
    for (const stream::MoveOp& m : plan.moves)
      glCopyNamedBufferSubData(buffer_, fresh, GLintptr(m.from), GLintptr(m.to), GLsizeiptr(m.bytes));
    glDeleteBuffers(1, &buffer_);
    buffer_ = fresh;
  }
  for (const stream::UploadOp& u : plan.uploads)
    glNamedBufferSubData(buffer_, GLintptr(u.pool_offset), GLsizeiptr(u.bytes), u.data);
  check_gl("splat pool upload");
}

stream::StreamView stream_view_of(const Camera& camera, int width, int height) {
  stream::StreamView v;
  v.eye = camera.eye;
  v.rotation = camera.rotation();
  v.fov_y_deg = camera.fov_y_deg;
  v.aspect = double(width) / double(height);
  v.viewport_height = height;
  v.near = camera.near_plane();
  return v;
}

StreamRenderer::StreamRenderer(stream::Streamer& streamer)
    : streamer_(streamer), pool_(streamer.config().budgets.gpu_bytes) {}

std::vector<std::string> StreamRenderer::prime() {
  stream::FramePlan plan;
  std::vector<std::string> warnings;
  while (streamer_.prime(plan)) {
    pool_.apply(plan);
    warnings.insert(warnings.end(), plan.warnings.begin(), plan.warnings.end());
  }
  warnings.insert(warnings.end(), plan.warnings.begin(), plan.warnings.end());
  return warnings;
}

StreamFrame StreamRenderer::advance(const Camera& camera, int width, int height) {
  StreamFrame out;
  stream::FramePlan& plan = plan_;
  streamer_.frame(stream_view_of(camera, width, height), plan);
  const auto t0 = std::chrono::steady_clock::now();
  pool_.apply(plan);
  out.ms_upload = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.stream = plan.stats;
  out.warnings.swap(plan.warnings);
  return out;
}

StreamFrame StreamRenderer::stream(const Camera& camera, int width, int height) {
  return advance(camera, width, height);
}

StreamFrame StreamRenderer::render(const Camera& camera, RenderTarget& target, const RenderSettings& settings) {
  StreamFrame out = advance(camera, target.width(), target.height());
  const stream::FramePlan& plan = plan_;

  // One command per range; each node's frame relative to the eye in double (large coordinates).
  const stream::Hierarchy& h = streamer_.hierarchy();
  const glm::dmat3 rotation = camera.rotation();
  commands_.clear();
  visible_commands_.clear();
  blend_commands_.clear();
  nodes_.clear();
  bool blend_only = false;
  for (const stream::DrawRange& r : plan.cut.ranges) {
    const stream::StreamNode& n = h[r.node];
    const std::uint64_t base = streamer_.pool_offset(r.node) / stream::kSplatBytes + r.first;
    commands_.push_back({4u, r.count, 0u, std::uint32_t(base)});
    visible_commands_.push_back({4u, r.blend_only ? 0u : r.count, 0u, std::uint32_t(base)});
    blend_commands_.push_back({4u, r.blend_only ? r.count : 0u, 0u, std::uint32_t(base)});
    blend_only |= r.blend_only;
    const glm::dvec3 extent = n.cell.max - n.cell.min;
    const int e = node_scale_exponent(NodeFrame{n.cell.min, n.cell.max});
    const glm::vec3 min_eye(rotation * (n.cell.min - camera.eye));
    nodes_.push_back({{min_eye.x, min_eye.y, min_eye.z},
                      float(std::ldexp(1.0, e)),
                      {float(extent.x), float(extent.y), float(extent.z)},
                      r.blend_only ? -r.weight : r.weight});
  }
  CompactDraws draws{pool_.buffer(), commands_, nodes_, {}, {}};
  if (blend_only) draws.visible_commands = visible_commands_, draws.blend_commands = blend_commands_;
  out.render = renderer_.render_compact(camera, draws, target, settings);
  out.ms_draw = out.render.ms_total();
  return out;
}

}  // namespace ps::render
