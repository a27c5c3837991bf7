// A small generated store shared by the streaming runtime tests: 200k samples of the procedural terrain
// (1 km^2, heights +-50 m), built with a 16 MiB budget so that it has many chunks and four levels.
#pragma once

#include "geom/procedural.h"
#include "preprocess/build_store.h"
#include "preprocess/store_verify.h"
#include "render/camera.h"
#include "render/stream_renderer.h"
#include "stream/stream_view.h"

#include "test_tmp.h"
#include "camera_walk.h"
#include "xyz_fixture.h"

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace ps::test {

/// `count` samples of a procedural surface written as NAME.xyz and built into the scratch store NAME.store
/// with a 16 MiB budget (many chunks, several levels). Returns the store's path.
inline std::string procedural_store(ProceduralSurface surface, std::uint64_t seed, std::size_t count,
                                    const std::string& name) {
  PointSet pts;
  ProceduralSampler(surface, seed).sample(0, count, pts);
  const std::string xyz = scratch(name + ".xyz");
  write_xyz(xyz, pts);
  BuildOptions o;
  o.inputs = {xyz};
  o.output = scratch(name + ".store");
  o.memory_bytes = 16ull << 20;
  o.threads = 2;
  o.force = true;
  build_store(o);
  const VerifyReport verified = verify_store(o.output);  // every store the tests build passes `verify`
  if (!verified.ok()) ADD_FAILURE() << o.output << ": " << verified.problems.front().what;
  return o.output;
}

inline std::string terrain_store() {
  static const std::string path = procedural_store(ProceduralSurface::terrain, 5, 200000, "stream_terrain");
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

/// A camera path file (docs/FORMAT.md) of one camera per frame.
inline std::string camera_path_file(const std::string& name, const std::vector<render::Camera>& cams) {
  std::ostringstream s;
  s.precision(17);
  s << "{\"fov_y\": 45, \"frames\": [";
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const render::Camera& c = cams[i];
    s << (i ? ",\n" : "\n") << "{\"eye\": [" << c.eye.x << ", " << c.eye.y << ", " << c.eye.z << "], \"target\": ["
      << c.target.x << ", " << c.target.y << ", " << c.target.z << "], \"up\": [" << c.up.x << ", " << c.up.y << ", "
      << c.up.z << "]}";
  }
  s << "]}\n";
  return test::write_scratch_file(name, s.str());
}

/// A camera file of `render --camera`.
inline std::string camera_file(const std::string& name, const render::Camera& c) {
  std::ostringstream s;
  s.precision(17);
  s << "{\"eye\": [" << c.eye.x << ", " << c.eye.y << ", " << c.eye.z << "], \"target\": [" << c.target.x << ", "
    << c.target.y << ", " << c.target.z << "], \"up\": [" << c.up.x << ", " << c.up.y << ", " << c.up.z
    << "], \"fov_y\": " << c.fov_y_deg << "}\n";
  return test::write_scratch_file(name, s.str());
}

/// CSV rows as column -> values.
inline std::map<std::string, std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::vector<std::string> names;
  std::map<std::string, std::vector<std::string>> out;
  for (int row = 0; std::getline(f, line); ++row) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (row == 0)
      names = cells;
    else
      for (std::size_t i = 0; i < cells.size() && i < names.size(); ++i) out[names[i]].push_back(cells[i]);
  }
  return out;
}

}  // namespace ps::test
