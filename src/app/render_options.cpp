#include "app/render_options.h"

#include "app/cli.h"

#include <cmath>
#include <optional>
#include <tuple>
#include <stdexcept>
#include <vector>

namespace ps::app {

std::pair<int, int> parse_image_size(const std::string& text) {
  const std::string what = "expected WxH with whole numbers in 1..16384, got '" + text + "'";
  std::vector<double> v;
  try {
    v = parse_numbers(text, 'x', 2);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(what);
  }
  if (v[0] < 1 || v[1] < 1 || v[0] > 16384 || v[1] > 16384 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
    throw std::invalid_argument(what);
  return {int(v[0]), int(v[1])};
}

void add_render_options(CLI::App& app, RenderOptions& o) {
  add_value(app, "--size", parse_image_size, [&o](std::pair<int, int> size) {
    std::tie(o.width, o.height) = size;
    o.size_given = true;
  }, "WxH");
  add_value(app, "--view", [](const std::string& t) { return parse_numbers(t, ',', 2); },
            [&o](const std::vector<double>& v) { o.azimuth = v[0], o.elevation = v[1]; }, "AZ,EL");
  add_parsed(app, "--up", o.up, [](const std::string& t) {
    static const std::pair<const char*, glm::dvec3> axes[] = {{"x", {1, 0, 0}},  {"y", {0, 1, 0}},  {"z", {0, 0, 1}},
                                                              {"-x", {-1, 0, 0}}, {"-y", {0, -1, 0}}, {"-z", {0, 0, -1}}};
    for (const auto& [name, axis] : axes)
      if (t == name) return axis;
    throw std::invalid_argument("expected x, y, z, -x, -y or -z, got '" + t + "'");
  }, "AXIS");
  add_parsed(app, "--fov", o.fov, [](const std::string& t) { return parse_number(t, 1.0, 170.0); }, "DEG");
  // Read while parsing, as before: a camera file that cannot be read is bad input (status 1).
  add_value(app, "--camera", [](const std::string& t) { return t; },
            [&o](const std::string& path) { o.camera = render::read_camera_json(path); }, "FILE.json");
  add_value(app, "--background", [](const std::string& t) {
    const std::vector<double> v = parse_numbers(t, ',', 3);
    for (double c : v)
      if (c < 0.0 || c > 1.0) throw std::invalid_argument("components must lie in [0, 1], got '" + t + "'");
    return glm::vec3(float(v[0]), float(v[1]), float(v[2]));
  }, [&o](glm::vec3 c) { o.settings.background = c; }, "R,G,B");
  add_value(app, "--mode", [](const std::string& t) -> std::optional<render::ShadingMode> {
    if (t == "mesh") return std::nullopt;
    try {
      return render::parse_shading_mode(t);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(e.what()) + " or mesh");
    }
  }, [&o](std::optional<render::ShadingMode> m) {
    o.mesh_mode = !m;
    if (m) o.settings.mode = *m;
  }, "M");
  add_number_or_word(app, "--epsilon", o.epsilon, "auto", 0.0, 1e300, true);
  add_value(app, "--samples", [](const std::string& t) { return std::uint64_t(parse_whole(t, 1, 1ll << 40)); },
            [&o](std::uint64_t n) { o.sampling.samples = n, o.samples_given = true; }, "N");
  app.add_flag("--quiet", o.quiet);
  app.add_flag("--cull", o.settings.cull_backfaces);
  add_parsed(app, "--blend-depth", o.settings.visibility_offset,
             [](const std::string& t) { return float(parse_number(t, 0.0, 10.0)); }, "F");
  app.add_flag_callback("--late-depth-test", [&o] { o.settings.early_depth_test = false; });
  add_parsed(app, "--sigma", o.settings.gaussian_sigma,
             [](const std::string& t) { return float(parse_number(t, 0.05, 10.0)); }, "S");
}

render::Camera make_camera(const RenderOptions& o, const Bounds& bounds) {
  if (o.camera) return *o.camera;
  return render::orbit_camera(bounds, o.azimuth, o.elevation, o.up, double(o.width) / double(o.height), o.fov);
}

}  // namespace ps::app
