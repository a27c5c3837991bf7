// Prints the round-trip errors of the 32-byte compact splat (src/splat/compact_splat.h) on covers of
// analytic surfaces and fandisk (when data/ has it), placed in octree nodes, and on random extreme splats:
// max and RMS of each error, one JSON line per dataset and node depth, then one line with the bounds
// derived in tests/test_splat_compact.cpp. Errors relative to the node do not depend on its depth; the
// centre error relative to the splat's radius (sqrt(r_u r_v)) does.
// usage: report_compact [--samples N] [--synthetic N] [--data DIR (default: data)]
#include "app/cli.h"
#include "geom/analytic_surfaces.h"
#include "geom/random.h"
#include "io/json_io.h"
#include "io/mesh.h"
#include "io/point_source.h"
#include "splat/compact_splat.h"
#include "splat/cover.h"

#include "compact_fixture.h"  // tests/: the placements the test measures

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace ps;
constexpr double kPi = std::numbers::pi, kDeg = 180.0 / std::numbers::pi;

using test::Placed;

using test::Stat;

struct Errors {
  Stat centre, centre_by_radius, radius, plane, u_axis, nbar, field, clip;
  std::size_t colour_mismatches = 0, octant_mismatches = 0, narrow_clips = 0, dropped_clips = 0, tiny_radii = 0;
  double tiny_radius_abs = 0.0, clip_inward = 0.0, encode_ns = 0.0, decode_ns = 0.0;
};

using test::angle_between;
using test::dir;
using test::scale_of;

// Clip line -> the arc of the unit circle it keeps (centre psi, half-width beta); beta < 0: no clipping.
glm::dvec2 arc_of(const ClipLine& l) {
  const double len = std::hypot(double(l.a), double(l.b));
  if (!(len > 0.0) || l.c / len >= 1.0) return {0.0, -1.0};
  return {std::atan2(double(l.b), double(l.a)), std::acos(std::clamp(-l.c / len, -1.0, 1.0))};
}

// The original with its frame turned like the decoded one, (U, V) -> (V, -U) per quarter turn.
Splat matched(Splat s, const Splat& decoded) {
  const glm::dvec3 u = dir(s.axis_u), v = dir(s.axis_v), d = dir(decoded.axis_u);
  const double dots[4] = {glm::dot(d, u), glm::dot(d, v), -glm::dot(d, u), -glm::dot(d, v)};
  for (long i = std::max_element(dots, dots + 4) - dots; i > 0; --i) {
    std::swap(s.axis_u, s.axis_v);
    s.axis_v = -s.axis_v;
    std::swap(s.alpha, s.beta);
    for (ClipLine& l : s.clip) l = {l.b, -l.a, l.c};
  }
  return s;
}

void measure(const Placed& p, const Splat& d, std::uint8_t octant, Errors& e) {
  const Splat& s = p.splat;
  e.octant_mismatches += octant != p.octant;
  e.colour_mismatches += d.color != s.color;
  const glm::dvec3 ext = p.frame.max - p.frame.min;
  e.centre.add(glm::length(d.center - glm::clamp(s.center, p.frame.min, p.frame.max)) / glm::length(ext));
  if (!(s.radius_u() > 0.0 && s.radius_v() > 0.0)) return;
  e.centre_by_radius.add(glm::length(d.center - s.center) / std::sqrt(s.radius_u() * s.radius_v()));
  const Splat o = matched(s, d);
  for (const auto& [r, rd] : {std::pair{o.radius_u(), d.radius_u()}, std::pair{o.radius_v(), d.radius_v()}}) {
    if (r >= 0x1p-23 * scale_of(p.frame)) {
      e.radius.add(std::abs(rd - r) / r);
    } else {  // below the 12-bit range: subnormal codes, absolute error in units of S
      ++e.tiny_radii;
      e.tiny_radius_abs = std::max(e.tiny_radius_abs, std::abs(rd - r) / scale_of(p.frame));
    }
  }
  e.plane.add(angle_between(o.plane_normal(), d.plane_normal()));
  e.u_axis.add(angle_between(dir(o.axis_u), dir(d.axis_u)));
  e.nbar.add(angle_between(glm::dvec3(o.normal), glm::dvec3(d.normal)));
  const glm::dvec2 at[] = {{0, 0},      {1, 0},     {-1, 0}, {0, 1}, {0, -1}, {0.70710678, 0.70710678},
                           {-0.6, 0.8}, {0.3, -0.2}};
  for (const glm::dvec2& uv : at) e.field.add(angle_between(o.normal_at(uv.x, uv.y), d.normal_at(uv.x, uv.y)));
  for (int k = 0; k < 2; ++k) {
    const glm::dvec2 a = arc_of(o.clip[k]), b = arc_of(d.clip[k]);
    if (a.y < 0.0) continue;
    e.narrow_clips += a.y < 1.6101 / 512;  // keeps less than one rim step
    if (b.y < 0.0) {
      ++e.dropped_clips;
      e.clip.add(kPi - a.y);
      continue;
    }
    // How far each end of the kept arc moved outwards (negative: inwards).
    const double out_start = std::remainder(a.x - a.y - (b.x - b.y), 2.0 * kPi);
    const double out_end = std::remainder(b.x + b.y - (a.x + a.y), 2.0 * kPi);
    e.clip.add(std::max(std::abs(out_start), std::abs(out_end)));
    e.clip_inward = std::max({e.clip_inward, -out_start, -out_end});
  }
}

Errors round_trip(const std::vector<Placed>& placed) {
  Errors e;
  std::vector<CompactSplat> bytes(placed.size());
  std::vector<Splat> decoded(placed.size());
  std::vector<std::uint8_t> octants(placed.size());
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < placed.size(); ++i)
    bytes[i] = encode_splat(placed[i].splat, placed[i].frame, placed[i].octant);
  const auto t1 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < placed.size(); ++i) decoded[i] = decode_splat(bytes[i], placed[i].frame, &octants[i]);
  const auto t2 = std::chrono::steady_clock::now();
  const double n = double(std::max<std::size_t>(placed.size(), 1));
  e.encode_ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / n;
  e.decode_ns = std::chrono::duration<double, std::nano>(t2 - t1).count() / n;
  for (std::size_t i = 0; i < placed.size(); ++i) measure(placed[i], decoded[i], octants[i], e);
  return e;
}

// Octree cells `depth` levels below the cube around the centres; random colours.
std::vector<Placed> place(const std::vector<Splat>& splats, int depth) {
  return test::place(splats, depth, 11);
}
using test::random_unit;

std::vector<Placed> synthetic(std::size_t count) {
  SplitMix64 rng(2024);
  std::vector<Placed> out(count);
  for (Placed& p : out) {
    const double size = std::pow(10.0, rng.uniform(-2, 3)), offset = rng.uniform(-1e6, 1e6);
    p.frame = {glm::dvec3(offset),
               glm::dvec3(offset) + size * glm::dvec3(1.0, rng.uniform(0.2, 1), rng.uniform(0.2, 1))};
    Splat& s = p.splat;
    for (int i = 0; i < 3; ++i) s.center[i] = p.frame.min[i] + rng.uniform() * (p.frame.max[i] - p.frame.min[i]);
    const glm::dvec3 n = random_unit(rng), u = glm::normalize(glm::cross(n, random_unit(rng))), v = glm::cross(n, u);
    const double ru = size * std::pow(10.0, rng.uniform(-6, 1)), rv = ru * std::pow(10.0, rng.uniform(-3, 0));
    s.axis_u = glm::vec3(u * ru);
    s.axis_v = glm::vec3(v * rv);
    const double tilt = rng.uniform(0, 89) * kPi / 180, az = rng.uniform(0, 2 * kPi);
    s.normal = glm::vec3(std::cos(tilt) * n + std::sin(tilt) * (std::cos(az) * u + std::sin(az) * v));
    s.alpha = float((rng.next() % 2 ? 1 : -1) * std::pow(10.0, rng.uniform(-6, 3)));
    s.beta = float((rng.next() % 2 ? 1 : -1) * std::pow(10.0, rng.uniform(-6, 3)));
    for (int k = 0; k < int(rng.next() % 3); ++k) {
      const double psi = rng.uniform(0, 2 * kPi), near = std::pow(10.0, rng.uniform(-5, -1));
      const double cs[] = {rng.uniform(-1, 1), 1 - near, -1 + near, 0.0};
      const double c = cs[rng.next() % 4];
      s.clip[std::size_t(k)] = {float(std::cos(psi)), float(std::sin(psi)), float(c)};
    }
    s.color = {std::uint8_t(rng.next()), std::uint8_t(rng.next()), std::uint8_t(rng.next())};
    p.octant = std::uint8_t(rng.next() % 8);
  }
  return out;
}

void print(const char* dataset, double epsilon, int depth, const std::vector<Placed>& placed) {
  const Errors e = round_trip(placed);
  // Errors to 4 significant digits, angles to 1e-5 degrees, times to the nanosecond, as people read them.
  auto sig4 = [](double v) { return json_significant(v, 4); };
  auto deg5 = [](double v) { return json_rounded(v * kDeg, 5); };
  nlohmann::ordered_json line;
  line["report"] = "compact_splat";
  line["dataset"] = dataset;
  line["epsilon"] = json_significant(epsilon, 3);
  line["node_depth"] = depth;
  line["splats"] = placed.size();
  line["bytes_per_splat"] = kCompactSplatBytes;
  line["centre_rel_diag_max"] = sig4(e.centre.max);
  line["centre_rel_diag_rms"] = sig4(e.centre.rms());
  line["centre_rel_radius_max"] = sig4(e.centre_by_radius.max);
  line["centre_rel_radius_rms"] = sig4(e.centre_by_radius.rms());
  line["radius_rel_max"] = sig4(e.radius.max);
  line["radius_rel_rms"] = sig4(e.radius.rms());
  line["tiny_radii"] = e.tiny_radii;
  line["tiny_radius_abs_S_max"] = sig4(e.tiny_radius_abs);
  line["plane_normal_deg_max"] = deg5(e.plane.max);
  line["plane_normal_deg_rms"] = deg5(e.plane.rms());
  line["u_axis_deg_max"] = deg5(e.u_axis.max);
  line["u_axis_deg_rms"] = deg5(e.u_axis.rms());
  line["nbar_deg_max"] = deg5(e.nbar.max);
  line["nbar_deg_rms"] = deg5(e.nbar.rms());
  line["normal_field_deg_max"] = deg5(e.field.max);
  line["normal_field_deg_rms"] = deg5(e.field.rms());
  line["clip_lines"] = e.clip.n;
  line["clip_rim_uv_max"] = sig4(e.clip.max);
  line["clip_rim_uv_rms"] = sig4(e.clip.rms());
  line["clip_rim_inward_uv_max"] = sig4(e.clip_inward);
  line["clips_dropped"] = e.dropped_clips;
  line["clips_narrow"] = e.narrow_clips;
  line["colour_mismatches"] = e.colour_mismatches;
  line["octant_mismatches"] = e.octant_mismatches;
  line["encode_ns"] = json_rounded(e.encode_ns, 0);
  line["decode_ns"] = json_rounded(e.decode_ns, 0);
  std::puts(json_text(line).c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t samples = 20000, synthetic_count = 100000;
  std::string data = "data";  // tools/fetch-data.sh output, from the repository root
  CLI::App cli("report_compact", "report_compact");
  ps::app::setup_cli(cli, "usage: report_compact [--samples N] [--synthetic N] [--data DIR]\n");
  cli.add_option("--samples", samples)->transform(ps::app::whole_in(1, 1ll << 40));
  cli.add_option("--synthetic", synthetic_count)->transform(ps::app::whole_in(1, 1ll << 40));
  cli.add_option("--data", data);
  const int status = ps::app::tool_main("report_compact", [&] {
    return ps::app::parse_cli(cli, std::vector<std::string>(argv + 1, argv + argc)) ? -1 : 0;
  });
  if (status >= 0) return status;
  const struct {
    AnalyticSurface surface;
    double epsilon;
    const char* name;
  } sets[] = {{AnalyticSurface::sphere, 1e-3, "sphere"},
              {AnalyticSurface::sphere, 1e-2, "sphere"},
              {AnalyticSurface::torus, 2e-3, "torus"},
              {AnalyticSurface::cube, 1e-3, "cube"},
              {AnalyticSurface::cube, 1e-2, "cube"}};
  for (const auto& set : sets) {
    CoverParams params;
    params.epsilon = set.epsilon;
    const Cover c = cover_point_set(sample_analytic(set.surface, samples, 7), params);
    for (const int depth : {0, 3}) print(set.name, set.epsilon, depth, place(c.splats, depth));
  }
  const std::string fandisk = data + "/cgal/data/meshes/fandisk.off";
  if (std::filesystem::exists(fandisk)) {
    Mesh mesh = read_mesh(fandisk);
    compute_corner_normals(mesh, 45.0);
    MeshSampling sampling;
    sampling.samples = std::max<std::size_t>(samples, 50000);
    auto source = sample_mesh(std::move(mesh), sampling, fandisk);
    const PointSet pts = read_all(*source);
    const Bounds box = bounds_of(pts.positions);
    for (const double rel : {1e-3, 4e-3}) {
      CoverParams params;
      params.epsilon = rel * glm::length(box.extent());
      const Cover c = cover_point_set(pts, params);
      for (const int depth : {0, 3}) print("fandisk", params.epsilon, depth, place(c.splats, depth));
    }
  }
  print("synthetic", 0.0, -1, synthetic(synthetic_count));
  const double plane = 3.0 / (32767.0 * std::numbers::sqrt2);
  nlohmann::ordered_json bounds;
  bounds["report"] = "compact_splat_bounds";
  bounds["centre_rel_diag"] = json_significant(1.0 / 131070.0, 4);
  bounds["radius_rel"] = json_significant(std::ldexp(1.0, -12), 4);
  bounds["plane_normal_deg"] = json_rounded(plane * kDeg, 5);
  bounds["u_axis_deg"] = json_rounded((plane + 1.6101 / 16384) * kDeg, 5);
  bounds["nbar_deg"] = json_rounded(1.5 / 32767.0 * kDeg, 5);
  bounds["clip_rim_uv"] = json_significant(1.6101 / 256, 4);
  bounds["clip_rim_inward_uv"] = json_significant(1e-4, 2);
  std::puts(json_text(bounds).c_str());
  return 0;
}
