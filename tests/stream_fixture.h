// A small generated store shared by the streaming runtime tests: 200k samples of the procedural terrain
// (1 km^2, heights +-50 m), built with a 16 MiB budget so that it has many chunks and four levels.
#pragma once

#include "geom/procedural.h"
#include "preprocess/build_store.h"
#include "render/camera.h"
#include "render/stream_renderer.h"
#include "stream/stream_view.h"

#include "test_tmp.h"
#include "xyz_fixture.h"

#include <string>

namespace ps::test {

inline std::string terrain_store() {
  static const std::string path = [] {
    PointSet pts;
    ProceduralSampler(ProceduralSurface::terrain, 5).sample(0, 200000, pts);
    const std::string xyz = scratch("stream_terrain.xyz");
    write_xyz(xyz, pts);
    BuildOptions o;
    o.inputs = {xyz};
    o.output = scratch("stream_terrain.store");
    o.memory_bytes = 16ull << 20;
    o.threads = 2;
    o.force = true;
    build_store(o);
    return o.output;
  }();
  return path;
}

/// A camera over the terrain at `height` metres, at (x, y), looking at (tx, ty, 0).
inline render::Camera terrain_camera(double x, double y, double height, double tx, double ty) {
  render::Camera c;
  c.eye = {x, y, height};
  c.target = {tx, ty, 0.0};
  c.up = {0.0, 0.0, 1.0};
  c.fov_y_deg = 45.0;
  return c;
}

inline stream::StreamView view_of(const render::Camera& c, int width = 320, int height = 240) {
  return render::stream_view_of(c, width, height);
}

/// A low flight across the terrain: `count` cameras from the south-west corner to the north-east one.
inline std::vector<render::Camera> terrain_flight(int count) {
  std::vector<render::Camera> path;
  for (int i = 0; i < count; ++i) {
    const double t = double(i) / double(count - 1);
    const double x = 50.0 + 900.0 * t, y = 100.0 + 700.0 * t;
    path.push_back(terrain_camera(x, y, 120.0 - 60.0 * t, x + 150.0, y + 200.0));
  }
  return path;
}

}  // namespace ps::test
