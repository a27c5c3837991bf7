// The paper's passes (Sec. 4 and 4.1, after Botsch & Kobbelt 2003):
//   1. visibility splatting: depth only, every splat's depth pushed back along the view ray;
//   2. accumulation: depth test against pass 1 without depth writes, additive blending of
//      (w * lit colour, w) with the Gaussian weight w into float targets;
//   3. normalization: divide by the sum of weights (FrameContext::resolve).
// Flat mode is a single opaque pass with ordinary depth testing. Shaders: shaders/splat_*.glsl; each
// splat is one instance of a 4-vertex strip (its screen bounding box).
#include "render/splat_renderer.h"

#include "render/gl_context.h"
#include "render/gl_util.h"
#include "render/gpu_layout.h"
#include "render/render_target.h"
#include "splat/compact_splat.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace ps::render {
namespace {

GpuSplat to_gpu(const Splat& s, const glm::dvec3& origin) {
  GpuSplat g{};
  const glm::vec3 c(s.center - origin);
  for (int k = 0; k < 3; ++k) {
    g.center[k] = c[k];
    g.axis_u[k] = s.axis_u[k];
    g.axis_v[k] = s.axis_v[k];
    g.normal[k] = s.normal[k];
  }
  g.tilt[0] = s.alpha;
  g.tilt[1] = s.beta;
  g.color[0] = s.color.x, g.color[1] = s.color.y, g.color[2] = s.color.z, g.color[3] = 255;
  g.clip0[0] = s.clip[0].a, g.clip0[1] = s.clip[0].b, g.clip0[2] = s.clip[0].c;
  g.clip1[0] = s.clip[1].a, g.clip1[1] = s.clip[1].b, g.clip1[2] = s.clip[1].c;
  return g;
}

glm::dvec3 center_of(std::span<const Splat> splats) {
  Bounds b;
  for (const Splat& s : splats) b.extend(s.center);
  return b.empty() ? glm::dvec3(0.0) : b.center();
}

}  // namespace

SplatBatch::SplatBatch(std::span<const Splat> splats) : origin_(center_of(splats)) { upload(splats); }

SplatBatch::SplatBatch(std::span<const Splat> splats, const glm::dvec3& origin) : origin_(origin) { upload(splats); }

void SplatBatch::upload(std::span<const Splat> splats) {
  count_ = splats.size();
  std::vector<GpuSplat> data;
  data.reserve(count_);
  for (const Splat& s : splats) data.push_back(to_gpu(s, origin_));
  glCreateBuffers(1, &vbo_);
  glNamedBufferStorage(vbo_, GLsizeiptr(std::max<std::size_t>(1, data.size()) * sizeof(GpuSplat)),
                       data.empty() ? nullptr : data.data(), 0);
  glCreateVertexArrays(1, &vao_);
  glVertexArrayVertexBuffer(vao_, 0, vbo_, 0, sizeof(GpuSplat));
  auto attr = [&](GLuint loc, GLint n, GLenum type, GLboolean normalized, std::size_t offset) {
    vertex_attribute(vao_, loc, n, type, normalized, offset);
  };
  glVertexArrayBindingDivisor(vao_, 0, 1);  // per-instance for the quads; GL_POINTS ignores instancing
  attr(PS_ATTR_CENTER, 3, GL_FLOAT, GL_FALSE, offsetof(GpuSplat, center));
  attr(PS_ATTR_AXIS_U, 3, GL_FLOAT, GL_FALSE, offsetof(GpuSplat, axis_u));
  attr(PS_ATTR_AXIS_V, 3, GL_FLOAT, GL_FALSE, offsetof(GpuSplat, axis_v));
  attr(PS_ATTR_NORMAL, 3, GL_FLOAT, GL_FALSE, offsetof(GpuSplat, normal));
  attr(PS_ATTR_TILT, 2, GL_FLOAT, GL_FALSE, offsetof(GpuSplat, tilt));
  attr(PS_ATTR_COLOR, 4, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(GpuSplat, color));
  attr(PS_ATTR_CLIP0, 3, GL_FLOAT, GL_FALSE, offsetof(GpuSplat, clip0));
  attr(PS_ATTR_CLIP1, 3, GL_FLOAT, GL_FALSE, offsetof(GpuSplat, clip1));
  check_gl("SplatBatch upload");
}

SplatBatch::~SplatBatch() {
  glDeleteVertexArrays(1, &vao_);
  glDeleteBuffers(1, &vbo_);
}

std::size_t SplatBatch::gpu_bytes() const { return count_ * sizeof(GpuSplat); }

SplatRenderer::Passes SplatRenderer::make_passes(const std::vector<std::string>& defines) {
  auto with = [&](std::initializer_list<const char*> extra) {
    std::vector<std::string> d(defines);
    d.insert(d.end(), extra.begin(), extra.end());
    return Program("splat_vs.glsl", "", "splat_fs.glsl", d);
  };
  return {with({"PASS_VISIBILITY"}), with({"PASS_ACCUMULATE", "COUNT_DRAWN"}),
          with({"PASS_ACCUMULATE", "MODE_PHONG", "COUNT_DRAWN"}), with({"PASS_OPAQUE", "COUNT_DRAWN"})};
}

const SplatRenderer::Passes& SplatRenderer::passes_for(const Passes& early, std::unique_ptr<Passes>& late, bool compact,
                                                      const RenderSettings& settings) {
  if (settings.early_depth_test) return early;
  if (!late) {
    std::vector<std::string> d = {"LATE_DEPTH_TEST"};
    if (compact) d.push_back("COMPACT_INPUT");
    late = std::make_unique<Passes>(make_passes(d));
  }
  return *late;
}

SplatRenderer::SplatRenderer()
    : batch_passes_(make_passes({})), compact_passes_(make_passes({"COMPACT_INPUT"})),
      points_("points_vs.glsl", "", "points_fs.glsl") {
  glCreateBuffers(1, &counters_);
  glNamedBufferStorage(counters_, sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT | GL_MAP_READ_BIT);
  glCreateVertexArrays(1, &compact_vao_);
  for (GLuint loc : {GLuint(PS_ATTR_COMPACT0), GLuint(PS_ATTR_COMPACT1)}) {
    glEnableVertexArrayAttrib(compact_vao_, loc);
    glVertexArrayAttribIFormat(compact_vao_, loc, 4, GL_UNSIGNED_INT, loc == PS_ATTR_COMPACT0 ? 0 : 16);
    glVertexArrayAttribBinding(compact_vao_, loc, 0);
  }
  glVertexArrayBindingDivisor(compact_vao_, 0, 1);  // one record per instance; base_instance offsets it
}

void SplatRenderer::begin(const Camera& camera, RenderTarget& target, const RenderSettings& s) {
  frame_.begin(camera, target, s);
  target.clear_accumulation();
  glBindFramebuffer(GL_FRAMEBUFFER, target.accum_fbo());
  glEnable(GL_DEPTH_TEST);
}

SplatRenderer::~SplatRenderer() {
  glDeleteBuffers(1, &counters_);
  glDeleteVertexArrays(1, &compact_vao_);
  glDeleteBuffers(1, &indirect_);
  glDeleteBuffers(1, &blend_indirect_);
  glDeleteBuffers(1, &node_draws_);
}

void SplatRenderer::draw(const Program& program, std::span<const SplatBatch* const> batches, bool cull,
                         GLenum primitive) {
  program.use();
  const GLint origin_loc = glGetUniformLocation(program.id(), "origin_eye");
  const GLint cull_loc = glGetUniformLocation(program.id(), "cull_backfaces");
  if (cull_loc >= 0) glUniform1i(cull_loc, cull ? 1 : 0);
  for (const SplatBatch* b : batches) {
    if (!b->size()) continue;
    const glm::vec3 o = frame_.origin_eye(b->origin());
    glUniform3f(origin_loc, o.x, o.y, o.z);
    glBindVertexArray(b->vao());
    if (primitive == GL_POINTS) glDrawArrays(GL_POINTS, 0, GLsizei(b->size()));
    else glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(b->size()));  // one instance per splat
  }
}

FrameStats SplatRenderer::run_passes(const Passes& p, RenderTarget& target, const RenderSettings& s, bool fading,
                                     const std::function<void(const Program&)>& draw_pass) {
  FrameStats stats;
  // Depth clamping instead of clipping at the near and far planes: a quad whose corners' plane depths
  // leave [0, 1] (the ground towards its horizon) is drawn whole, its fragments beyond the near plane or
  // behind the eye discarded by the fragment stage as before, instead of cut into more triangles.
  glEnable(GL_DEPTH_CLAMP);
  if (s.mode != ShadingMode::flat) {
    timer_.begin();
    glDepthFunc(GL_GREATER);
    glDepthMask(GL_TRUE);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDisable(GL_BLEND);
    draw_pass(p.visibility);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    timer_.end();
    stats.ms_visibility = timer_.result_ms();
  }

  timer_.begin();
  const GLuint zero = 0;
  glNamedBufferSubData(counters_, 0, sizeof zero, &zero);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PS_SSBO_COUNTERS, counters_);
  if (s.mode == ShadingMode::flat) {
    glDepthFunc(GL_GREATER);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    draw_pass(p.opaque_flat);
  } else {
    glDepthFunc(GL_GEQUAL);
    glDepthMask(GL_FALSE);
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendEquationi(PS_OUT_COVER, GL_MAX);  // the largest fade weight per pixel and group
    glBlendFunc(GL_ONE, GL_ONE);
    draw_pass(s.mode == ShadingMode::phong ? p.accumulate_phong : p.accumulate_flat);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
  }
  timer_.end();
  glDisable(GL_DEPTH_CLAMP);
  stats.ms_accumulate = timer_.result_ms();
  GLuint drawn = 0;
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(counters_, 0, sizeof drawn, &drawn);
  stats.drawn = drawn;
  check_gl("splat passes");

  stats.ms_normalize = frame_.resolve(target, fading && s.mode != ShadingMode::flat);
  return stats;
}

FrameStats SplatRenderer::render(const Camera& camera, std::span<const SplatBatch* const> batches,
                                 RenderTarget& target, const RenderSettings& s) {
  begin(camera, target, s);
  FrameStats stats = run_passes(passes_for(batch_passes_, late_batch_passes_, false, s), target, s, false, [&](const Program& program) {
    draw(program, batches, s.cull_backfaces, GL_TRIANGLE_STRIP);
  });
  for (const SplatBatch* b : batches) stats.submitted += b->size();
  return stats;
}

namespace {

/// Makes `buffer` hold at least `bytes` (storage is immutable: a larger one replaces it) and fills it.
void upload_growing(GLuint& buffer, std::size_t& capacity, const void* data, std::size_t bytes) {
  if (bytes > capacity) {
    glDeleteBuffers(1, &buffer);
    capacity = std::max<std::size_t>(bytes, 2 * capacity);
    glCreateBuffers(1, &buffer);
    glNamedBufferStorage(buffer, GLsizeiptr(capacity), nullptr, GL_DYNAMIC_STORAGE_BIT);
  }
  if (bytes) glNamedBufferSubData(buffer, 0, GLsizeiptr(bytes), data);
}

}  // namespace

FrameStats SplatRenderer::render_compact(const Camera& camera, const CompactDraws& d, RenderTarget& target,
                                         const RenderSettings& s) {
  if (d.commands.size() != d.nodes.size())
    throw std::invalid_argument("render_compact: one node entry per command expected");
  begin(camera, target, s);
  const bool split = !d.blend_commands.empty();
  bool fading = false;
  for (const GpuNodeDraw& n : d.nodes) fading |= n.weight != 1.0f;
  if (split && (d.visible_commands.size() != d.commands.size() || d.blend_commands.size() != d.commands.size()))
    throw std::invalid_argument("render_compact: one visible and one blend command per command expected");
  // The main passes draw the ordinary ranges only: with fades, `visible_commands`.
  const std::span<const DrawArraysIndirectCommand> main = split ? d.visible_commands : d.commands;
  upload_growing(indirect_, indirect_capacity_, main.data(), main.size_bytes());
  upload_growing(node_draws_, node_draws_capacity_, d.nodes.data(), d.nodes.size_bytes());
  if (split) upload_growing(blend_indirect_, blend_indirect_capacity_, d.blend_commands.data(), d.blend_commands.size_bytes());
  const Passes& passes = passes_for(compact_passes_, late_compact_passes_, true, s);
  FrameStats stats = run_passes(passes, target, s, fading, [&](const Program& program) {
    if (d.commands.empty()) return;
    program.use();
    const GLint cull_loc = glGetUniformLocation(program.id(), "cull_backfaces");
    if (cull_loc >= 0) glUniform1i(cull_loc, s.cull_backfaces ? 1 : 0);
    glBindVertexArray(compact_vao_);
    glVertexArrayVertexBuffer(compact_vao_, 0, d.pool, 0, PS_COMPACT_STRIDE);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PS_SSBO_NODE_DRAWS, node_draws_);
    // Fades: the main passes draw the ordinary ranges (the picture after the fade), then the fading
    // parents' own visibility and accumulation passes go to the blend framebuffer (the parents' picture
    // before it); the resolve mixes the two (frame.h).
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, indirect_);
    glMultiDrawArraysIndirect(GL_TRIANGLE_STRIP, nullptr, GLsizei(main.size()), 0);
    if (split && &program != &passes.opaque_flat) {
      glBindFramebuffer(GL_FRAMEBUFFER, target.blend_fbo());
      glBindBuffer(GL_DRAW_INDIRECT_BUFFER, blend_indirect_);
      glMultiDrawArraysIndirect(GL_TRIANGLE_STRIP, nullptr, GLsizei(d.blend_commands.size()), 0);
      glBindFramebuffer(GL_FRAMEBUFFER, target.accum_fbo());

    }
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
  });
  for (const DrawArraysIndirectCommand& c : d.commands) stats.submitted += c.instance_count;
  return stats;
}

void SplatRenderer::warm_up() {
  Camera camera;
  camera.eye = {0.0, 0.0, 3.0};
  camera.target = {0.0, 0.0, 0.0};
  camera.up = {0.0, 1.0, 0.0};
  Splat s;
  s.axis_u = {0.5f, 0.0f, 0.0f};
  s.axis_v = {0.0f, 0.5f, 0.0f};
  s.normal = {0.0f, 0.0f, 1.0f};
  RenderTarget target(8, 8);
  const SplatBatch batch(std::span<const Splat>(&s, 1));
  const SplatBatch* batches[] = {&batch};
  // Compact: the same splat twice in a cell around it, once ordinary and once blend-only (a fade).
  const NodeFrame cell{glm::dvec3(-1.0), glm::dvec3(1.0)};
  const CompactSplat c = encode_splat(s, cell, 0);
  GLuint pool = 0;
  glCreateBuffers(1, &pool);
  std::uint8_t records[2 * PS_COMPACT_STRIDE];
  std::memcpy(records, c.bytes, PS_COMPACT_STRIDE);
  std::memcpy(records + PS_COMPACT_STRIDE, c.bytes, PS_COMPACT_STRIDE);
  glNamedBufferStorage(pool, sizeof records, records, 0);
  const glm::vec3 min_eye(camera.rotation() * (cell.min - camera.eye));
  const float scale = float(std::ldexp(1.0, node_scale_exponent(cell)));
  const GpuNodeDraw plain{{min_eye.x, min_eye.y, min_eye.z}, scale, {2.0f, 2.0f, 2.0f}, 1.0f};
  GpuNodeDraw fading[2] = {plain, plain};
  fading[0].weight = 0.5f, fading[1].weight = -0.5f;
  const DrawArraysIndirectCommand one[1] = {{4u, 1u, 0u, 0u}};
  const DrawArraysIndirectCommand both[2] = {{4u, 1u, 0u, 0u}, {4u, 1u, 0u, 1u}};
  const DrawArraysIndirectCommand visible[2] = {{4u, 1u, 0u, 0u}, {4u, 0u, 0u, 1u}};
  const DrawArraysIndirectCommand blend[2] = {{4u, 0u, 0u, 0u}, {4u, 1u, 0u, 1u}};
  for (const ShadingMode mode : {ShadingMode::flat, ShadingMode::gouraud, ShadingMode::phong}) {
    RenderSettings settings;
    settings.mode = mode;
    render(camera, batches, target, settings);
    render_compact(camera, CompactDraws{pool, one, std::span<const GpuNodeDraw>(&plain, 1), {}, {}}, target, settings);
    render_compact(camera, CompactDraws{pool, both, fading, visible, blend}, target, settings);
  }
  glFinish();
  glDeleteBuffers(1, &pool);
}

FrameStats SplatRenderer::render_points(const Camera& camera, std::span<const SplatBatch* const> batches,
                                        RenderTarget& target, const RenderSettings& s) {
  begin(camera, target, s);
  FrameStats stats;
  for (const SplatBatch* b : batches) stats.submitted += b->size();
  glEnable(GL_PROGRAM_POINT_SIZE);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  timer_.begin();
  draw(points_, batches, false, GL_POINTS);
  timer_.end();
  stats.ms_accumulate = timer_.result_ms();
  stats.drawn = stats.submitted;
  stats.ms_normalize = frame_.resolve(target);
  check_gl("points pass");
  return stats;
}

}  // namespace ps::render
