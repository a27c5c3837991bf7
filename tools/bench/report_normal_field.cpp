// Prints, for samples of analytic surfaces with exact normals, the RMS angle between the sample normals
// and (a) the fitted linear normal fields (Eq. 2-4), (b) constant normals per splat, on the same clusters.
// usage: report_normal_field [--samples N] [--cluster K]   one JSON line per surface.
#include "geom/analytic_surfaces.h"
#include "splat/field_quality.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>

int main(int argc, char** argv) {
  std::size_t samples = 20000, cluster = 64;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--samples")) samples = std::strtoull(argv[i + 1], nullptr, 10);
    else if (!std::strcmp(argv[i], "--cluster")) cluster = std::strtoull(argv[i + 1], nullptr, 10);
  }
  const std::pair<ps::AnalyticSurface, const char*> surfaces[] = {
      {ps::AnalyticSurface::sphere, "sphere"}, {ps::AnalyticSurface::cylinder, "cylinder"},
      {ps::AnalyticSurface::saddle, "saddle"}, {ps::AnalyticSurface::torus, "torus"}};
  const double deg = 180.0 / std::numbers::pi;
  for (const auto& [surface, name] : surfaces) {
    const ps::FieldErrors e = ps::knn_cluster_field_errors(ps::sample_analytic(surface, samples, 11), cluster, 97);
    std::printf("{\"report\":\"normal_field\",\"surface\":\"%s\",\"samples\":%zu,\"cluster\":%zu,\"clusters\":%zu,"
                "\"rms_deg_linear\":%.5f,\"rms_deg_constant\":%.5f,\"ratio\":%.2f}\n",
                name, samples, cluster, e.clusters, e.linear * deg, e.constant * deg, e.constant / e.linear);
  }
  return 0;
}
