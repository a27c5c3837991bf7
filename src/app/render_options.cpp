#include "app/render_options.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace ps::app {
namespace {

std::vector<double> numbers(const std::string& name, const std::string& text, char sep, std::size_t count) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(sep, start), text.size());
    double v = 0.0;
    const auto [p, ec] = std::from_chars(text.data() + start, text.data() + end, v);
    if (ec != std::errc() || p != text.data() + end || !std::isfinite(v))
      throw UsageError("--" + name + ": cannot read '" + text + "'");
    out.push_back(v);
    start = end + 1;
  }
  if (out.size() != count) throw UsageError("--" + name + ": expected " + std::to_string(count) + " values, got '" + text + "'");
  return out;
}

}  // namespace

RenderOptions parse_render_options(Args& args) {
  RenderOptions o;
  if (const auto size = args.value("size")) {
    const auto v = numbers("size", *size, 'x', 2);
    if (v[0] < 1 || v[1] < 1 || v[0] > 16384 || v[1] > 16384 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
      throw UsageError("--size: expected WxH with whole numbers in 1..16384, got '" + *size + "'");
    o.width = int(v[0]), o.height = int(v[1]);
    o.size_given = true;
  }
  if (const auto view = args.value("view")) {
    const auto v = numbers("view", *view, ',', 2);
    o.azimuth = v[0], o.elevation = v[1];
  }
  if (const auto up = args.value("up")) {
    static const std::pair<const char*, glm::dvec3> axes[] = {{"x", {1, 0, 0}},  {"y", {0, 1, 0}},  {"z", {0, 0, 1}},
                                                              {"-x", {-1, 0, 0}}, {"-y", {0, -1, 0}}, {"-z", {0, 0, -1}}};
    bool found = false;
    for (const auto& [name, axis] : axes)
      if (*up == name) o.up = axis, found = true;
    if (!found) throw UsageError("--up: expected x, y, z, -x, -y or -z, got '" + *up + "'");
  }
  o.fov = args.number("fov", 1.0, 170.0).value_or(o.fov);
  if (const auto cam = args.value("camera")) o.camera = render::read_camera_json(*cam);
  if (const auto bg = args.value("background")) {
    const auto v = numbers("background", *bg, ',', 3);
    for (double c : v)
      if (c < 0.0 || c > 1.0) throw UsageError("--background: components must lie in [0, 1]");
    o.settings.background = glm::vec3(float(v[0]), float(v[1]), float(v[2]));
  }
  const std::string mode = args.value_or("mode", "phong");
  o.mesh_mode = mode == "mesh";
  if (!o.mesh_mode) {
    try {
      o.settings.mode = render::parse_shading_mode(mode);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--mode: ") + e.what() + " or mesh");
    }
  }
  o.epsilon = args.number_or_word("epsilon", "auto", 0.0, 1e300);
  const auto samples = args.integer("samples", 1, 1ll << 40);
  o.samples_given = samples.has_value();
  o.sampling.samples = std::uint64_t(samples.value_or(100000));
  o.quiet = args.flag("quiet");
  o.settings.cull_backfaces = args.flag("cull");
  o.settings.visibility_offset = float(args.number("blend-depth", 0.0, 10.0).value_or(o.settings.visibility_offset));
  o.settings.early_depth_test = !args.flag("late-depth-test");
  o.settings.gaussian_sigma = float(args.number("sigma", 0.05, 10.0).value_or(o.settings.gaussian_sigma));
  return o;
}

render::Camera make_camera(const RenderOptions& o, const Bounds& bounds) {
  if (o.camera) return *o.camera;
  return render::orbit_camera(bounds, o.azimuth, o.elevation, o.up, double(o.width) / double(o.height), o.fov);
}

}  // namespace ps::app
