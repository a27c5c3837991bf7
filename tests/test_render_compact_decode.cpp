// The GPU decoder of compact splats (shaders/compact_splat.glsl) against the CPU's ps::decode_splat
// (src/splat/compact_splat.cpp, docs/FORMAT.md "Compact splat"), field by field, on llvmpipe through a
// compute shader: random 32-byte patterns, encoded random and fitted splats, and hand-made edge codes, in
// nodes of different extents. A deliberately wrong decoder must fail the same comparison.
#include "render_test_util.h"

#include "geom/analytic_surfaces.h"
#include "geom/random.h"
#include "render/shader.h"
#include "render/shader_sources.h"
#include "splat/compact_splat.h"
#include "splat/cover.h"

#include "compact_fixture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace ps {
namespace {

using test::gl;

// Tolerances. The CPU decodes in double and rounds each field to float once; the GPU computes every step
// in float, whose + - * are correctly rounded (relative 2^-24 = 6e-8) and whose division, sqrt and
// inversesqrt GLSL allows 2.5 / 3 / 2 ulps. Each field below is at most about ten such steps deep, so its
// error is a few 1e-7 relative to its natural size; the tolerances keep a margin of ~10 over that and
// stay far below the format's own quantization (centre step 1/65535 = 1.5e-5 of the extent, directions
// 1.6101 / 2^13 = 2e-4 rad, radii 2^-12 relative), so a decoder that misreads any bit fails them.
// - centre: float(E) (2^-24), q / 65535 (2.5 ulp) and the product (1 ulp), against the CPU's double
//   fma and its difference from the box minimum (ulp(|min|) / E, 1e-8 for the boxes below): relative to
//   the extent of its axis, 1e-6; an axis of zero extent must decode to exactly 0.
// - axes: r is exact on both sides (an integer times powers of two); U and V come from normalize (n_p),
//   Duff's basis (an absolute error of a few ulps of 1: the cancellation in 1 + s x^2 a is absolute,
//   not relative) and the normalized rim point: |d axis| <= 1e-5 r; a zero radius must give exactly 0.
// - n-bar: normalize(x U + y V + z n_p) with U, V, n_p as above: 1e-5 rad.
// - clip lines: (a, b) from the chord P_s - P_e of two rim directions, each a few ulps of 1 off. For a
//   one-step arc the chord is only 5.6e-3 long (the smallest step, 1.4375 / 2^8), which multiplies
//   their error by 1 / 5.6e-3: up to ~4e-7 / 5.6e-3 = 7e-5 in the CPU's formulation. The GPU therefore
//   takes (a, b) along P_s + P_e (the same line, exactly) whenever that is the longer vector, so that
//   the conditioning stays within sqrt 2 and a, b, c all land within 1e-5; an absent line is exactly
//   (0, 0, 1).
// - alpha, beta, octant: integer logic and exact half conversion: exact. Colour: byte / 255 through a
//   division of up to 2.5 ulps: the byte must come back exactly (round(255 x)) and the value within 3
//   ulps of byte / 255.
constexpr double kCentreTol = 1e-6;
constexpr double kAxisTol = 1e-5;
constexpr double kNormalTol = 1e-5;
constexpr double kClipTol = 1e-5;
constexpr double kColourTol = 3.0 * 0x1p-24;
constexpr double kPi = std::numbers::pi;

// Per record: 8 vec4 out: centre + octant, axis_u, axis_v, normal, tilt, colour, clip0, clip1.
constexpr int kOutVec4 = 8;

const char* kComputeMain = R"glsl(
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Records { uvec4 records[]; };  // 2 per splat
layout(std430, binding = 1) readonly buffer Nodes { vec4 nodes[]; };       // extent xyz, scale w
layout(std430, binding = 2) writeonly buffer Decoded { vec4 decoded[]; };  // 8 per splat
uniform uint count;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= count) return;
  uvec4 w0 = records[2u * i], w1 = records[2u * i + 1u];
#ifdef SWAP_WORDS
  uint t = w0.z;  // a deliberately wrong decoder: the angle/octant word read as the tilts' and back
  w0.z = w1.y;
  w1.y = t;
#endif
  CompactSplat s = decode_compact_splat(w0, w1, nodes[i].xyz, nodes[i].w);
  uint o = 8u * i;
  decoded[o + 0u] = vec4(s.center, float(s.octant));
  decoded[o + 1u] = vec4(s.axis_u, 0.0);
  decoded[o + 2u] = vec4(s.axis_v, 0.0);
  decoded[o + 3u] = vec4(s.normal, 0.0);
  decoded[o + 4u] = vec4(s.tilt, 0.0, 0.0);
  decoded[o + 5u] = vec4(s.color, 0.0);
  decoded[o + 6u] = vec4(s.clip0, 0.0);
  decoded[o + 7u] = vec4(s.clip1, 0.0);
}
)glsl";

// The decoder must also compile where it will run: a vertex stage reading the record as two attributes.
const char* kVertexMain = R"glsl(
layout(location = 0) in uvec4 a_words0;
layout(location = 1) in uvec4 a_words1;
uniform vec4 node;
out vec3 v_center;
void main() {
  CompactSplat s = decode_compact_splat(a_words0, a_words1, node.xyz, node.w);
  v_center = s.center + s.axis_u + s.axis_v + s.normal * s.tilt.x + s.color + s.clip0 + s.clip1 + float(s.octant);
  gl_Position = vec4(v_center, 1.0);
}
)glsl";

std::string shader_text(const char* main, const std::string& defines) {
  // compact_splat.glsl is include-only (no #version); the embedder's preprocess_shader wants a file with a
  // #version line, so the test assembles the same text itself from the embedded sources.
  return "#version 450 core\n" + defines + render::shader_sources().at("compact_splat.glsl") + main;
}

GLuint compile(GLenum stage, const std::string& text) {
  try {
    return render::compile_shader_source(stage, text, "compact decode test shader");
  } catch (const render::GlError& e) {
    ADD_FAILURE() << "compile error: " << e.what();
    return 0;
  }
}

GLuint compute_program(bool swap_words) {
  const GLuint cs = compile(GL_COMPUTE_SHADER, shader_text(kComputeMain, swap_words ? "#define SWAP_WORDS\n" : ""));
  if (!cs) return 0;
  const GLuint p = glCreateProgram();
  glAttachShader(p, cs);
  glLinkProgram(p);
  glDeleteShader(cs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  EXPECT_TRUE(ok) << "compute program does not link";
  return p;
}

struct Case {
  CompactSplat record;
  NodeFrame frame;
};

/// The node scale S from the documented rule (S/2 <= max extent < S, S = 1 for 0), in double.
double node_scale(const NodeFrame& f) {
  const glm::dvec3 e = f.max - f.min;
  const double m = std::max({e.x, e.y, e.z});
  if (!(m > 0.0)) return 1.0;
  int exp = 0;
  std::frexp(m, &exp);
  return std::ldexp(1.0, exp);
}

/// What the GPU decoded, record by record.
struct GpuSplat {
  glm::vec3 center, axis_u, axis_v, normal, color, clip[2];
  glm::vec2 tilt;
  float octant;
};

std::vector<GpuSplat> decode_on_gpu(const std::vector<Case>& cases, bool swap_words) {
  gl();
  const GLuint program = compute_program(swap_words);
  if (!program) return {};
  const std::size_t n = cases.size();
  std::vector<std::uint32_t> words(8 * n);
  std::vector<float> nodes(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* b = cases[i].record.bytes;
    for (int k = 0; k < 8; ++k)  // little-endian by construction, whatever the host
      words[8 * i + std::size_t(k)] = std::uint32_t(b[4 * k]) | std::uint32_t(b[4 * k + 1]) << 8 |
                                      std::uint32_t(b[4 * k + 2]) << 16 | std::uint32_t(b[4 * k + 3]) << 24;
    const glm::dvec3 e = cases[i].frame.max - cases[i].frame.min;
    nodes[4 * i + 0] = float(e.x);
    nodes[4 * i + 1] = float(e.y);
    nodes[4 * i + 2] = float(e.z);
    nodes[4 * i + 3] = float(node_scale(cases[i].frame));
  }
  GLuint buffers[3];
  glCreateBuffers(3, buffers);
  glNamedBufferStorage(buffers[0], GLsizeiptr(words.size() * 4), words.data(), 0);
  glNamedBufferStorage(buffers[1], GLsizeiptr(nodes.size() * 4), nodes.data(), 0);
  glNamedBufferStorage(buffers[2], GLsizeiptr(n * kOutVec4 * 16), nullptr, GL_DYNAMIC_STORAGE_BIT);
  for (GLuint i = 0; i < 3; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, buffers[i]);
  glUseProgram(program);
  glUniform1ui(glGetUniformLocation(program, "count"), GLuint(n));
  glDispatchCompute(GLuint((n + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> out(n * kOutVec4 * 4);
  glGetNamedBufferSubData(buffers[2], 0, GLsizeiptr(out.size() * 4), out.data());
  render::check_gl("compact decode dispatch");
  glUseProgram(0);
  glDeleteBuffers(3, buffers);
  glDeleteProgram(program);

  std::vector<GpuSplat> result(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* v = &out[i * kOutVec4 * 4];
    const auto vec3_at = [v](int slot) { return glm::vec3(v[4 * slot], v[4 * slot + 1], v[4 * slot + 2]); };
    GpuSplat& g = result[i];
    g.center = vec3_at(0);
    g.octant = v[3];
    g.axis_u = vec3_at(1);
    g.axis_v = vec3_at(2);
    g.normal = vec3_at(3);
    g.tilt = {v[16], v[17]};
    g.color = vec3_at(5);
    g.clip[0] = vec3_at(6);
    g.clip[1] = vec3_at(7);
  }
  return result;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The largest error of each field over a set of records, each as measured against its tolerance.
struct Errors {
  double centre = 0, axis = 0, normal = 0, clip = 0, colour = 0;
  std::size_t exact_mismatches = 0;  // tilt, octant, colour byte, zero axes, absent lines
  std::size_t failed = 0, records = 0, active_lines = 0, zero_axes = 0;
  std::string first;

  void add(std::size_t index, const Case& c, const GpuSplat& g) {
    ++records;
    std::uint8_t octant = 255;
    const Splat d = decode_splat(c.record, c.frame, &octant);
    const glm::dvec3 ext = c.frame.max - c.frame.min;
    std::string why;
    const auto check = [&why](double err, double tol, double& max, const char* what) {
      if (std::isnan(err)) err = kInf;
      max = std::max(max, err);
      if (err > tol) why += std::string(" ") + what + " " + std::to_string(err);
    };
    const auto exact = [this, &why](bool ok, const char* what) {
      if (ok) return;
      ++exact_mismatches;
      why += std::string(" ") + what;
    };

    double ec = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double expected = d.center[k] - c.frame.min[k];
      ec = std::max(
          ec, ext[k] > 0.0 ? std::abs(double(g.center[k]) - expected) / ext[k] : (g.center[k] == 0.0f ? 0.0 : kInf));
    }
    check(ec, kCentreTol, centre, "centre");

    for (const auto& [cpu, gpu] : {std::pair{d.axis_u, g.axis_u}, std::pair{d.axis_v, g.axis_v}}) {
      const double r = glm::length(glm::dvec3(cpu));
      if (r == 0.0) {
        ++zero_axes;
        exact(gpu == glm::vec3(0.0f), "zero axis");
      } else {
        check(glm::length(glm::dvec3(gpu) - glm::dvec3(cpu)) / r, kAxisTol, axis, "axis");
      }
    }
    check(test::angle_between(glm::dvec3(d.normal), glm::dvec3(g.normal)), kNormalTol, normal, "n-bar");
    exact(g.tilt.x == d.alpha && g.tilt.y == d.beta, "tilt");
    exact(g.octant == float(octant), "octant");
    for (int k = 0; k < 3; ++k) {
      exact(std::lround(double(g.color[k]) * 255.0) == long(d.color[k]), "colour byte");
      check(std::abs(double(g.color[k]) - double(d.color[k]) / 255.0), kColourTol, colour, "colour");
    }
    for (int k = 0; k < 2; ++k) {
      const ClipLine& l = d.clip[std::size_t(k)];
      const glm::vec3 line = g.clip[k];
      if (!l.active()) {
        exact(line == glm::vec3(0.0f, 0.0f, 1.0f), "absent clip line");
        continue;
      }
      ++active_lines;
      const double e =
          std::max({std::abs(double(line.x) - l.a), std::abs(double(line.y) - l.b), std::abs(double(line.z) - l.c)});
      check(e, kClipTol, clip, "clip");
    }
    if (why.empty()) return;
    if (failed++ < 5) first += "record " + std::to_string(index) + ":" + why + "\n";
  }

  void print(const std::string& name) const {
    std::cout << name << ": " << records << " records, " << active_lines << " clip lines, " << zero_axes
              << " zero axes; max centre/extent " << centre << ", axis/r " << axis << ", n-bar " << normal
              << " rad, clip " << clip << ", colour " << colour << "; exact mismatches " << exact_mismatches
              << ", failed " << failed << "\n";
  }
};

Errors compare(const std::vector<Case>& cases, const std::vector<GpuSplat>& gpu) {
  Errors e;
  EXPECT_EQ(gpu.size(), cases.size());
  for (std::size_t i = 0; i < std::min(cases.size(), gpu.size()); ++i) e.add(i, cases[i], gpu[i]);
  return e;
}

// Nodes of different extents and offsets: unit, far from the origin, a zero extent on one axis and on all,
// a power-of-two extent (S = 2 E), tiny and large boxes, flat ones.
std::vector<NodeFrame> frames() {
  return {{{0, 0, 0}, {1, 1, 1}},
          {{6.4e6, -3.0, 100.0}, {6.4e6 + 16.0, 13.0, 108.0}},
          {{-2.5, 1e5, 3.0}, {1.5, 1e5 + 2.0, 7.0}},
          {{0, 0, 5}, {2, 3, 5}},
          {{7, 7, 7}, {7, 7, 7}},
          {{0, 0, 0}, {4, 1, 1}},
          {{1e-3, 2e-3, 3e-3}, {1e-3 + 1e-4, 2e-3 + 3e-5, 3e-3 + 7e-5}},
          {{-1e6, -1e6, -1e6}, {-1e6 + 1e4, -1e6 + 5e3, -1e6 + 2e2}},
          {{-0.75, -0.25, 0.5}, {0.25, 0.5, 0.5625}}};
}

void put16(CompactSplat& c, int offset, std::uint32_t v) {
  c.bytes[offset] = std::uint8_t(v & 0xFFu);
  c.bytes[offset + 1] = std::uint8_t(v >> 8);
}

void put_clips(CompactSplat& c, std::uint64_t line0, std::uint64_t line1) {
  const std::uint64_t bits = (line0 & 0xFFFFFu) | (line1 & 0xFFFFFu) << 20;
  for (int i = 0; i < 5; ++i) c.bytes[27 + i] = std::uint8_t(bits >> (8 * i));
}

std::vector<Case> random_patterns() {
  const std::vector<NodeFrame> nodes = frames();
  SplitMix64 rng(31);
  std::vector<Case> cases;
  for (int i = 0; i < 20000; ++i) {
    Case c{{}, nodes[std::size_t(i) % nodes.size()]};
    for (std::uint8_t& b : c.record.bytes) b = std::uint8_t(i < 9 ? 0x00 : i < 18 ? 0xFF : rng.next());
    cases.push_back(c);
  }
  return cases;
}

// Random splats of realistic shape (radii 1e-4 to 10 node sizes, aspect to 100, tilted normals and
// tilts, hand-made clip lines at every angle) encoded in the nodes above, and a fitted cover of a cube
// (clip lines along its edges from an actual fit) placed in octree cells.
std::vector<Case> encoded_splats() {
  const std::vector<NodeFrame> nodes = frames();
  SplitMix64 rng(77);
  std::vector<Case> cases;
  for (int i = 0; i < 20000; ++i) {
    const NodeFrame& f = nodes[std::size_t(i) % nodes.size()];
    const glm::dvec3 ext = f.max - f.min;
    const double size = std::max({ext.x, ext.y, ext.z, 1e-3});
    Splat s;
    for (int k = 0; k < 3; ++k) s.center[k] = f.min[k] + rng.uniform() * ext[k];
    glm::dvec3 n = test::random_unit(rng), u = glm::normalize(glm::cross(n, test::random_unit(rng)));
    if (rng.next() % 8 == 0) n = {0, 0, 1}, u = {1, 0, 0};
    const glm::dvec3 v = glm::cross(n, u);
    const double ru = size * std::pow(10.0, rng.uniform(-4, 1)), rv = ru * std::pow(10.0, rng.uniform(-2, 0));
    s.axis_u = glm::vec3(u * ru);
    s.axis_v = glm::vec3(v * rv);
    const double tilt = rng.uniform(0, 80) * kPi / 180, az = rng.uniform(0, 2 * kPi);
    s.normal = glm::vec3(std::cos(tilt) * n + std::sin(tilt) * (std::cos(az) * u + std::sin(az) * v));
    s.alpha = rng.next() % 4 == 0 ? 0.0f : float(rng.uniform(-1, 1) * std::pow(10.0, rng.uniform(-3, 2)));
    s.beta = rng.next() % 4 == 0 ? 0.0f : float(rng.uniform(-1, 1) * std::pow(10.0, rng.uniform(-3, 2)));
    const int lines = int(rng.next() % 3);
    for (int k = 0; k < lines; ++k) {
      const double psi = rng.uniform(0, 2 * kPi);
      const double cs[] = {rng.uniform(-1, 1), 1 - 1e-3, -1 + 1e-3, 0.0};
      const double c = cs[rng.next() % 4];
      s.clip[std::size_t(k)] = {float(std::cos(psi)), float(std::sin(psi)), float(c)};
    }
    s.color = {std::uint8_t(rng.next()), std::uint8_t(rng.next()), std::uint8_t(rng.next())};
    cases.push_back({encode_splat(s, f, std::uint8_t(rng.next() % 8)), f});
  }
  CoverParams params;
  params.epsilon = 1e-3;
  const Cover cover = cover_point_set(sample_analytic(AnalyticSurface::cube, 6000, 3), params);
  for (const int depth : {0, 2})
    for (const test::Placed& p : test::place(cover.splats, depth, 5))
      cases.push_back({encode_splat(p.splat, p.frame, p.octant), p.frame});
  return cases;
}

// Hand-made edge codes, each field drawn from its list of extremes: centres at 0 and 0xFFFF, axis-aligned
// and folded octahedral codes (65535 reading as 65534), the ends of the angle range, zero, subnormal,
// smallest normal and saturated radii, hemisphere pole and equator, halves that are zero, subnormal,
// largest finite, infinite or NaN, and clip lines absent, one step long (wrapping too), half circles
// and nearly full ones in every quadrant.
std::vector<Case> edge_codes() {
  const std::vector<NodeFrame> nodes = frames();
  const std::uint32_t centres[] = {0, 1, 32767, 65534, 65535};
  const std::pair<std::uint32_t, std::uint32_t> octs[] = {
      {32767, 32767}, {0, 32767},     {65534, 32767}, {65535, 32767}, {32767, 0},     {32767, 65534},
      {32767, 65535}, {0, 0},         {65534, 0},     {0, 65534},     {65534, 65534}, {65535, 65535},
      {16383, 16384}, {49151, 16383}, {0, 65535},     {12345, 60000}, {65535, 0},     {32768, 32766}};
  const std::uint32_t angles[] = {0, 1, 4096, 8191};
  const std::uint32_t radii[] = {0, 1, 0x07FF, 0x0800, 0x0801, 0x5800, 0xF7FF, 0xF800, 0xFFFE, 0xFFFF};
  const std::pair<std::uint32_t, std::uint32_t> hemis[] = {{32767, 32767}, {65534, 32767}, {0, 32767}, {32767, 65534},
                                                           {32767, 0},     {65535, 65535}, {0, 0},     {65535, 0}};
  const std::uint32_t halves[] = {0x0000, 0x8000, 0x0001, 0x8001, 0x03FF, 0x0400, 0x3C00, 0xBC00, 0x7BFF,
                                  0xFBFF, 0x7C00, 0xFC00, 0x7C01, 0x7E00, 0xFE00, 0xFFFF, 0x7FFF, 0x1234};
  const std::pair<std::uint32_t, std::uint32_t> clips[] = {
      {0, 0},     {517, 517}, {1023, 1023}, {0, 512},   {256, 768}, {512, 0},   {768, 256}, {5, 6},
      {1023, 0},  {255, 256}, {511, 512},   {767, 768}, {0, 1023},  {100, 99},  {300, 700}, {900, 100},
      {128, 384}, {384, 640}, {640, 896},   {896, 128}, {1, 513},   {700, 701}, {0, 1},     {1000, 10}};
  SplitMix64 rng(5);
  const auto pick = [&rng](const auto& list) { return list[rng.next() % std::size(list)]; };
  std::vector<Case> cases;
  for (int i = 0; i < 6000; ++i) {
    Case c{{}, nodes[std::size_t(i) % nodes.size()]};
    for (int k = 0; k < 3; ++k) put16(c.record, 2 * k, pick(centres));
    const auto [ox, oy] = pick(octs);
    put16(c.record, 6, ox);
    put16(c.record, 8, oy);
    put16(c.record, 10, pick(angles) | std::uint32_t(rng.next() % 8) << 13);
    put16(c.record, 12, pick(radii));
    put16(c.record, 14, pick(radii));
    const auto [ha, hb] = pick(hemis);
    put16(c.record, 16, ha);
    put16(c.record, 18, hb);
    put16(c.record, 20, pick(halves));
    put16(c.record, 22, pick(halves));
    for (int k = 0; k < 3; ++k) c.record.bytes[24 + k] = std::uint8_t(k == 0 ? i : rng.next());
    const auto [s0, e0] = pick(clips);
    const auto [s1, e1] = pick(clips);
    put_clips(c.record, s0 | e0 << 10, s1 | e1 << 10);
    cases.push_back(c);
  }
  return cases;
}

void expect_match(const std::vector<Case>& cases, const std::string& name) {
  const Errors e = compare(cases, decode_on_gpu(cases, false));
  e.print(name);
  EXPECT_EQ(e.records, cases.size());
  EXPECT_EQ(e.failed, 0u) << name << ":\n" << e.first;
  EXPECT_EQ(e.exact_mismatches, 0u);
  EXPECT_LE(e.centre, kCentreTol);
  EXPECT_LE(e.axis, kAxisTol);
  EXPECT_LE(e.normal, kNormalTol);
  EXPECT_LE(e.clip, kClipTol);
  EXPECT_LE(e.colour, kColourTol);
}

TEST(CompactDecode, RandomBytePatternsMatchTheCpuDecoder) {
  expect_match(random_patterns(), "random bytes");
}

TEST(CompactDecode, EncodedSplatsMatchTheCpuDecoder) {
  const std::vector<Case> cases = encoded_splats();
  expect_match(cases, "encoded splats");
  std::size_t lines = 0;
  for (const Case& c : cases)
    for (const ClipLine& l : decode_splat(c.record, c.frame).clip) lines += l.active();
  EXPECT_GT(lines, 10000u) << "the clip lines went unchecked";
}

TEST(CompactDecode, EdgeCodesMatchTheCpuDecoder) {
  const std::vector<Case> cases = edge_codes();
  expect_match(cases, "edge codes");
  std::size_t zero_axes = 0, saturated = 0, absent = 0;
  for (const Case& c : cases) {
    const Splat d = decode_splat(c.record, c.frame);
    zero_axes += (d.axis_u == glm::vec3(0.0f)) + (d.axis_v == glm::vec3(0.0f));
    saturated += std::abs(d.alpha) == 65504.0f;
    absent += !d.clip[0].active();
  }
  EXPECT_GT(zero_axes, 500u);
  EXPECT_GT(saturated, 300u);
  EXPECT_GT(absent, 300u);
}

TEST(CompactDecode, AWrongDecoderFailsTheComparison) {
  // Negative control: the same comparison must reject a decoder that reads two words swapped (the U
  // angle and octant against the tilts), by far more than the tolerances.
  const std::vector<Case> cases = random_patterns();
  const Errors e = compare(cases, decode_on_gpu(cases, true));
  e.print("swapped words (must fail)");
  EXPECT_GT(e.failed, cases.size() * 9 / 10);
  EXPECT_GT(e.axis, 100 * kAxisTol);
  EXPECT_GT(e.normal, 100 * kNormalTol);
  EXPECT_GT(e.exact_mismatches, cases.size() / 2);
}

TEST(CompactDecode, EveryFieldCheckRejectsAnErrorBeyondItsTolerance) {
  // Negative controls for the comparison itself: the GPU's own results, with one field moved by twice its
  // tolerance (or an exact field by its smallest step), must fail on every record.
  const std::vector<Case> cases = edge_codes();
  const std::vector<GpuSplat> good = decode_on_gpu(cases, false);
  ASSERT_EQ(good.size(), cases.size());
  const struct {
    const char* name;
    void (*change)(const Case&, GpuSplat&);
  } changes[] = {
      {"centre",
       [](const Case& c, GpuSplat& g) {
         const double e = c.frame.max.x - c.frame.min.x;
         g.center.x += e > 0.0 ? float(2.0 * kCentreTol * e) : 1e-30f;
       }},
      {"axis",
       [](const Case&, GpuSplat& g) {
         if (g.axis_u == glm::vec3(0.0f)) g.axis_u.x = 1e-30f;
         g.axis_u *= float(1.0 + 2.0 * kAxisTol);
       }},
      {"n-bar",
       [](const Case&, GpuSplat& g) {
         const glm::vec3 other = std::abs(g.normal.x) < 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
         g.normal = glm::normalize(g.normal + float(2.0 * kNormalTol) * glm::normalize(glm::cross(g.normal, other)));
       }},
      {"clip", [](const Case&, GpuSplat& g) { g.clip[1].z += float(2.0 * kClipTol); }},
      {"tilt", [](const Case&, GpuSplat& g) { g.tilt.y = std::nextafter(g.tilt.y, 1e9f); }},
      {"colour",
       [](const Case&, GpuSplat& g) {
         g.color.z = g.color.z >= 0.5f ? g.color.z - 1.0f / 255.0f : g.color.z + 1.0f / 255.0f;
       }},
      {"octant", [](const Case&, GpuSplat& g) { g.octant = float((int(g.octant) + 1) % 8); }},
  };
  for (const auto& change : changes) {
    std::vector<GpuSplat> bad = good;
    for (std::size_t i = 0; i < bad.size(); ++i) change.change(cases[i], bad[i]);
    EXPECT_EQ(compare(cases, bad).failed, cases.size()) << change.name;
  }
}

TEST(CompactDecode, CompilesInAVertexStage) {
  gl();
  const GLuint vs = compile(GL_VERTEX_SHADER, shader_text(kVertexMain, ""));
  EXPECT_NE(vs, 0u);
  glDeleteShader(vs);
}

}  // namespace
}  // namespace ps
