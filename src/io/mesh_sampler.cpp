// Meshes as PointSources (see mesh.h): a file without faces hands out its vertices; a mesh is sampled.
// Area-weighted uniform sampling of a triangle mesh: Jittered systematic
// sampling over the cumulative area: sample k lies at area position (k + r_k) * A / N with r_k uniform
// in [0, 1), so every triangle gets its share of the N samples up to one (no clumps, no gaps) and the
// triangles are visited in order, which keeps the state to two counters. Within a triangle the point is
// uniform (the square-root barycentric map of Osada et al. 2002). The random numbers come from
// splitmix64, so the samples depend only on the seed, not on the standard library or on batch sizes.
#include "io/byte_stream.h"
#include "io/mesh.h"

#include "geom/random.h"
#include "io/point_emit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ps {
namespace {

constexpr std::uint64_t kDefaultSamples = 100000;


class MeshSampler final : public PointSource {
 public:
  MeshSampler(Mesh mesh, const MeshSampling& sampling, std::string path)
      : mesh_(std::move(mesh)), rng_(sampling.seed) {
    const std::size_t nv = mesh_.vertices.size(), nt = mesh_.triangles.size();
    for (const auto& t : mesh_.triangles)
      if (t[0] >= nv || t[1] >= nv || t[2] >= nv)
        throw std::invalid_argument("sample_mesh: triangle vertex index out of range");
    if (!mesh_.colors.empty() && mesh_.colors.size() != nv)
      throw std::invalid_argument("sample_mesh: mesh.colors must be empty or hold one colour per vertex");
    if (mesh_.corner_normals.size() != 3 * nt) compute_corner_normals(mesh_, sampling.crease_angle_deg);

    cumulative_.resize(nt + 1, 0.0);
    for (std::size_t i = 0; i < nt; ++i) {
      const auto& t = mesh_.triangles[i];
      double a = 0.5 * glm::length(glm::cross(mesh_.vertices[t[1]] - mesh_.vertices[t[0]],
                                              mesh_.vertices[t[2]] - mesh_.vertices[t[0]]));
      if (!std::isfinite(a)) a = 0.0;  // non-finite vertices: never sampled
      if (a > 0.0) last_ = i;
      cumulative_[i + 1] = cumulative_[i] + a;
    }
    area_ = cumulative_[nt];

    if (sampling.samples > 0) {
      total_ = sampling.samples;
    } else if (sampling.density > 0.0) {
      const double n = std::round(sampling.density * area_);
      if (!(n < 1e15))
        throw InputError(path, 0, 0, "expected a sampling density that gives fewer than 1e15 samples, found " +
                                         std::to_string(n));
      total_ = std::uint64_t(n);
    } else {
      total_ = kDefaultSamples;
    }
    if (total_ > 0 && !(area_ > 0.0))
      throw InputError(path, 0, 0, "expected a mesh with at least one triangle of positive, finite area");
    step_ = total_ > 0 ? area_ / double(total_) : 0.0;

    info_.path = std::move(path);
    const std::string ext = detail::lower_extension(info_.path);
    info_.format = "mesh-" + (ext.empty() ? std::string("unknown") : ext.substr(1));
    info_.declared_count = total_;
    info_.plausible_count = total_;  // samples drawn, not read
    info_.has_normals = true;
    info_.has_colors = !mesh_.colors.empty();
  }

  const SourceInfo& info() const override { return info_; }
  const ReadStats& stats() const override { return stats_; }

  std::size_t read(PointSet& batch, std::size_t max_points) override {
    batch.clear();
    const std::size_t n = std::size_t(std::min<std::uint64_t>(total_ - done_, max_points));
    batch.positions.reserve(n);
    batch.normals.reserve(n);
    if (info_.has_colors) batch.colors.reserve(n);
    for (std::size_t i = 0; i < n; ++i) sample(batch);
    return batch.size();
  }

 private:
  void sample(PointSet& batch) {
    const double at = (double(done_) + rng_.uniform()) * step_;
    ++done_;
    while (tri_ < last_ && cumulative_[tri_ + 1] <= at) ++tri_;
    const auto& t = mesh_.triangles[tri_];
    const double s = std::sqrt(rng_.uniform()), r = rng_.uniform();
    const double w[3] = {1.0 - s, s * (1.0 - r), s * r};
    const glm::dvec3 p = w[0] * mesh_.vertices[t[0]] + w[1] * mesh_.vertices[t[1]] + w[2] * mesh_.vertices[t[2]];
    glm::dvec3 n(0.0);
    for (int k = 0; k < 3; ++k) n += w[k] * glm::dvec3(mesh_.corner_normals[3 * tri_ + std::size_t(k)]);
    if (!(glm::length(n) > 1e-9))  // corner normals cancel out (or are unknown): use the face's own
      n = glm::cross(mesh_.vertices[t[1]] - mesh_.vertices[t[0]], mesh_.vertices[t[2]] - mesh_.vertices[t[0]]);
    glm::u8vec3 c(0);
    if (info_.has_colors) {
      glm::dvec3 sum(0.0);
      for (int k = 0; k < 3; ++k) sum += w[k] * glm::dvec3(mesh_.colors[t[std::size_t(k)]]);
      c = glm::u8vec3(glm::clamp(glm::round(sum), 0.0, 255.0));
    }
    detail::emit_point(batch, stats_, true, info_.has_colors, p, n, c);
  }

  Mesh mesh_;
  std::vector<double> cumulative_;  // cumulative_[i] = area of triangles [0, i)
  double area_ = 0.0;
  double step_ = 0.0;
  std::size_t last_ = 0;  // last triangle with positive area
  std::size_t tri_ = 0;
  std::uint64_t total_ = 0;
  std::uint64_t done_ = 0;
  SplitMix64 rng_;
  SourceInfo info_;
  ReadStats stats_;
};

/// The vertices of a file without faces, in file order, through the same checks as every reader.
class VertexReader final : public PointSource {
 public:
  VertexReader(Mesh mesh, std::string path) : mesh_(std::move(mesh)) {
    const std::size_t nv = mesh_.vertices.size();
    if (!mesh_.colors.empty() && mesh_.colors.size() != nv)
      throw std::invalid_argument("mesh_vertices: mesh.colors must be empty or hold one colour per vertex");
    if (!mesh_.vertex_normals.empty() && mesh_.vertex_normals.size() != nv)
      throw std::invalid_argument("mesh_vertices: mesh.vertex_normals must be empty or hold one normal per vertex");
    info_.path = std::move(path);
    const std::string ext = detail::lower_extension(info_.path);
    info_.format = (ext.empty() ? std::string("unknown") : ext.substr(1)) + "-points";
    info_.declared_count = nv;
    info_.plausible_count = nv;  // already read
    info_.has_normals = !mesh_.vertex_normals.empty();
    info_.has_colors = !mesh_.colors.empty();
  }

  const SourceInfo& info() const override { return info_; }
  const ReadStats& stats() const override { return stats_; }

  std::size_t read(PointSet& batch, std::size_t max_points) override {
    batch.clear();
    const std::size_t end = std::min(mesh_.vertices.size(), next_ + max_points);
    for (; next_ < end; ++next_)
      detail::emit_point(batch, stats_, info_.has_normals, info_.has_colors, mesh_.vertices[next_],
                         info_.has_normals ? glm::dvec3(mesh_.vertex_normals[next_]) : glm::dvec3(0.0),
                         info_.has_colors ? mesh_.colors[next_] : glm::u8vec3(0));
    return batch.size();
  }

 private:
  Mesh mesh_;
  std::size_t next_ = 0;
  SourceInfo info_;
  ReadStats stats_;
};

}  // namespace

std::unique_ptr<PointSource> mesh_vertices(Mesh mesh, std::string path) {
  return std::make_unique<VertexReader>(std::move(mesh), std::move(path));
}

std::unique_ptr<PointSource> sample_mesh(Mesh mesh, const MeshSampling& sampling, std::string path) {
  return std::make_unique<MeshSampler>(std::move(mesh), sampling, std::move(path));
}

}  // namespace ps
