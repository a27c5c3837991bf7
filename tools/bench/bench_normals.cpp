// Normal estimation throughput (k-NN PCA, crease sharpening, MST orientation) on N sphere samples.
// usage: bench_normals [--samples N]   prints one JSON line.
#include "geom/analytic_surfaces.h"
#include "geom/normal_estimation.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

int main(int argc, char** argv) {
  std::size_t n = 1000000;
  for (int i = 1; i + 1 < argc; i += 2)
    if (!std::strcmp(argv[i], "--samples")) n = std::strtoull(argv[i + 1], nullptr, 10);
  ps::PointSet pts = ps::sample_analytic(ps::AnalyticSurface::sphere, n, 3);
  pts.normals.clear();
  const auto t0 = std::chrono::steady_clock::now();
  const ps::NormalEstimationStats st = ps::estimate_normals(pts, {});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("{\"bench\":\"normals\",\"samples\":%zu,\"estimated\":%llu,\"seconds\":%.3f,\"samples_per_second\":%.0f}\n",
              n, (unsigned long long)st.estimated, s, double(n) / s);
  return 0;
}
