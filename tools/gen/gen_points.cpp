// gen_points: writes N samples with normals of a procedural surface (geom/procedural.h) or of a mesh
// (io/mesh.h, area-weighted) to a binary little-endian PLY. Samples are drawn in batches of kBatch and
// packed into a 1 MiB buffer, so memory stays a few MB whatever N; the file is written as OUT.partial and
// renamed into place. Prints one JSON line on stdout. Exit status: 0 success, 1 I/O or bad input,
// 2 usage error.
#include "app/cli.h"
#include "geom/procedural.h"
#include "io/input_error.h"
#include "io/atomic_file.h"
#include "io/json_io.h"
#include "io/little_endian.h"
#include "io/mesh.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: gen_points --surface city|torus|sphere|terrain|mesh:PATH --count N -o OUT.ply [options]\n"
    "\n"
    "Streams N samples (uniform by area, exact normals) into a binary little-endian PLY, in bounded memory.\n"
    "  --surface S      sphere (unit), torus (1, 0.35), terrain (sine height field over 1 km^2),\n"
    "                   city (1 km^2 urban tile: ground, box buildings), mesh:PATH (.off .obj .ply)\n"
    "  --count N        number of samples, e.g. 1000000, 5e7, 200M (suffixes k M G)\n"
    "  -o, --output OUT the PLY to write (via OUT.partial); a device such as /dev/null is written directly\n"
    "  --seed S         random seed, an unsigned integer (default 1); also picks the city's buildings\n"
    "  --colors         add red green blue (uchar)\n"
    "  --double         write x y z as double instead of float\n"
    "  --noise SIGMA    Gaussian position noise of standard deviation SIGMA along the normal\n"
    "  --offset X,Y,Z   add this to every position (e.g. 6.4e6,0,3e6 for far-from-origin tests)\n"
    "  --no-normals     omit nx ny nz\n"
    "Exit status: 0 success, 1 I/O failure or bad input, 2 usage error.\n";

constexpr std::size_t kBatch = std::size_t(1) << 15;
constexpr std::size_t kBufferBytes = std::size_t(1) << 20;

using ps::app::UsageError;
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string surface, output;
  std::uint64_t count = 0, seed = 1;
  bool colors = false, doubles = false, normals = true;
  double noise = 0.0;
  glm::dvec3 offset{0.0};
};

/// --count: a whole number from 1 to 1e12, with an optional suffix k, K, M, G (powers of 1000).
std::uint64_t parse_count(const std::string& s) {
  static const std::map<char, double> kSuffix = {{'k', 1e3}, {'K', 1e3}, {'M', 1e6}, {'G', 1e9}};
  std::string digits = s;
  double scale = 1.0;
  if (!s.empty() && kSuffix.count(s.back())) scale = kSuffix.at(s.back()), digits.pop_back();
  double v = 0.0;
  try {
    v = ps::app::parse_number(digits, -1e300, 1e300) * scale;
  } catch (const std::invalid_argument&) {
  }
  if (!(v >= 1.0 && v <= 1e12) || v != std::floor(v))
    throw std::invalid_argument("expected a whole number from 1 to 1e12, found '" + s + "'");
  return std::uint64_t(v);
}

/// The options; false when --help was printed.
bool parse(const std::vector<std::string>& args, Options& o) {
  CLI::App app("gen_points", "gen_points");
  ps::app::setup_cli(app, kUsage);
  std::optional<std::string> surface, output;
  std::optional<std::uint64_t> count;
  bool no_normals = false;
  ps::app::add_parsed(app, "--surface", surface, [](const std::string& t) {
    static const std::vector<std::string> kSurfaces = {"sphere", "torus", "terrain", "city"};
    if (std::find(kSurfaces.begin(), kSurfaces.end(), t) == kSurfaces.end() && !(t.rfind("mesh:", 0) == 0 && t.size() > 5))
      throw std::invalid_argument("expected city, torus, sphere, terrain or mesh:PATH, found '" + t + "'");
    return t;
  }, "S");
  ps::app::add_parsed(app, "--count", count, parse_count, "N");
  ps::app::add_parsed(app, "-o,--output", output, [](const std::string& t) {
    if (t.empty()) throw std::invalid_argument("expected a file name");
    return t;
  }, "OUT");
  ps::app::add_parsed(app, "--seed", o.seed, [](const std::string& t) {
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size())
      throw std::invalid_argument("expected an unsigned 64-bit integer, found '" + t + "'");
    return v;
  }, "S");
  app.add_flag("--colors", o.colors);
  app.add_flag("--double", o.doubles);
  ps::app::add_parsed(app, "--noise", o.noise, [](const std::string& t) {
    try {
      return ps::app::parse_number(t, 0.0, 1e300);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument("expected a standard deviation >= 0, found '" + t + "'");
    }
  }, "SIGMA");
  ps::app::add_parsed(app, "--offset", o.offset, [](const std::string& t) {
    const std::vector<double> v = ps::app::parse_numbers(t, ',', 3);
    return glm::dvec3(v[0], v[1], v[2]);
  }, "X,Y,Z");
  app.add_flag("--no-normals", no_normals);
  if (!ps::app::parse_cli(app, args)) return false;
  for (const auto& [name, value] : {std::pair{"--surface", surface.has_value()}, std::pair{"--count", count.has_value()},
                                    std::pair{"--output", output.has_value()}})
    if (!value) throw UsageError(std::string(name) + " is required");
  o.surface = *surface;
  o.count = *count;
  o.output = *output;
  o.normals = !no_normals;
  return true;
}

// The .partial being written, removed by the signal handler so that an interrupted run leaves nothing.
char g_partial[4096];
volatile std::sig_atomic_t g_partial_armed = 0;

extern "C" void remove_partial_and_die(int sig) {
  if (g_partial_armed) unlink(g_partial);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// A binary little-endian PLY vertex file, written through a fixed buffer.
class PlyWriter {
 public:
  PlyWriter(const Options& o, const std::string& comment) : o_(o), file_(o.output) {
    // Ctrl-C removes the partial file (AtomicFile's destructor does the same for an exception).
    const std::string& target = file_.partial_path();
    if (target != o.output && target.size() < sizeof g_partial) {
      std::memcpy(g_partial, target.c_str(), target.size() + 1);
      g_partial_armed = 1;
      for (const int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, remove_partial_and_die);
    }
    std::string h = "ply\nformat binary_little_endian 1.0\ncomment " + comment + "\nelement vertex " +
                    std::to_string(o.count) + "\n";
    const char* type = o.doubles ? "double" : "float";
    for (const char* c : {"x", "y", "z"}) h += std::string("property ") + type + " " + c + "\n";
    if (o.normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
    if (o.colors) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    h += "end_header\n";
    record_ = (o.doubles ? 24 : 12) + (o.normals ? 12 : 0) + (o.colors ? 3 : 0);
    buffer_.resize(kBufferBytes - kBufferBytes % record_);
    put(h.data(), h.size());
  }
  ~PlyWriter() { g_partial_armed = 0; }

  void write(const ps::PointSet& batch) {
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (used_ + record_ > buffer_.size()) flush();
      char* out = buffer_.data() + used_;
      const glm::dvec3 p = batch.positions[i] + o_.offset;
      for (int k = 0; k < 3; ++k) {
        if (o_.doubles) ps::store_le(out, p[k]), out += 8;
        else ps::store_le(out, float(p[k])), out += 4;
      }
      if (o_.normals)
        for (int k = 0; k < 3; ++k) ps::store_le(out, batch.normals[i][k]), out += 4;
      if (o_.colors)
        for (int k = 0; k < 3; ++k) *out++ = char(batch.colors[i][k]);
      used_ += record_;
    }
    points_ += batch.size();
  }

  /// Flushes, closes and renames into place; returns the bytes written.
  std::uint64_t finish() {
    if (points_ != o_.count)
      throw IoError("the source gave " + std::to_string(points_) + " samples instead of " + std::to_string(o_.count));
    flush();
    file_.commit();
    g_partial_armed = 0;
    return bytes_;
  }

 private:
  void put(const char* data, std::size_t n) {
    std::memcpy(buffer_.data() + used_, data, n);
    used_ += n;
  }
  void flush() {
    file_.write(buffer_.data(), used_);
    bytes_ += used_;
    used_ = 0;
  }

  const Options& o_;
  ps::AtomicFile file_;
  std::vector<char> buffer_;
  std::size_t record_ = 0, used_ = 0;
  std::uint64_t points_ = 0, bytes_ = 0;
};

// A self-overwriting progress line on stderr when it is a terminal.
class Progress {
 public:
  explicit Progress(std::uint64_t total) : total_(total), active_(isatty(STDERR_FILENO)) {}
  void update(std::uint64_t done) {
    if (!active_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(200) && done < total_) return;
    last_ = now;
    const double s = std::chrono::duration<double>(now - start_).count(), rate = s > 0 ? double(done) / s : 0.0;
    std::fprintf(stderr, "\rgen_points: %.1f / %.1f M points (%.0f%%), %.1f M/s, ETA %.0f s   ", double(done) * 1e-6,
                 double(total_) * 1e-6, 100.0 * double(done) / double(total_), rate * 1e-6,
                 rate > 0 ? double(total_ - done) / rate : 0.0);
    if (done == total_) std::fputc('\n', stderr);
  }

 private:
  std::uint64_t total_;
  bool active_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};

// Warns when float positions at these coordinates round by more than 1 mm (assuming metres).
void check_float_precision(const Options& o, const ps::Bounds& bounds) {
  if (o.doubles) return;
  double m = 0.0;
  for (int k = 0; k < 3; ++k)
    m = std::max({m, std::abs(bounds.min[k] + o.offset[k]), std::abs(bounds.max[k] + o.offset[k])});
  m += 6.0 * o.noise;
  const double error = m > 0.0 ? std::ldexp(1.0, std::ilogb(m) - 24) : 0.0;  // half a float ulp at m
  if (error > 1e-3)
    std::fprintf(stderr,
                 "gen_points: warning: coordinates reach %.3g, where float positions round by up to %.3g mm; "
                 "use --double\n",
                 m, error * 1e3);
}

int run(const Options& o) {
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<ps::ProceduralSampler> procedural;
  std::unique_ptr<ps::PointSource> mesh_source;
  ps::Bounds bounds;
  if (o.surface.rfind("mesh:", 0) == 0) {
    const std::string path = o.surface.substr(5);
    ps::Mesh mesh = ps::read_mesh(path);
    ps::compute_corner_normals(mesh, 45.0);
    bounds = ps::bounds_of(mesh.vertices);
    ps::MeshSampling sampling;
    sampling.samples = o.count;
    sampling.seed = o.seed;
    mesh_source = ps::sample_mesh(std::move(mesh), sampling, path);
  } else {
    const ps::ProceduralSurface s = o.surface == "sphere"    ? ps::ProceduralSurface::sphere
                                    : o.surface == "torus"   ? ps::ProceduralSurface::torus
                                    : o.surface == "terrain" ? ps::ProceduralSurface::terrain
                                                             : ps::ProceduralSurface::city;
    procedural = std::make_unique<ps::ProceduralSampler>(s, o.seed);
    bounds = procedural->bounds();
  }
  check_float_precision(o, bounds);

  PlyWriter writer(o, "gen_points surface " + o.surface + " seed " + std::to_string(o.seed));
  Progress progress(o.count);
  ps::PointSet batch;
  for (std::uint64_t done = 0; done < o.count;) {
    const std::size_t n = std::size_t(std::min<std::uint64_t>(kBatch, o.count - done));
    if (procedural) {
      procedural->sample(done, n, batch, o.colors);
    } else if (mesh_source->read(batch, n) != n) {
      throw ps::InputError(o.surface.substr(5), 0, 0, "expected a mesh that gives all the requested samples");
    }
    if (o.colors && !batch.has_colors()) {
      batch.colors.resize(batch.size());
      for (std::size_t i = 0; i < batch.size(); ++i) batch.colors[i] = ps::normal_color(batch.normals[i]);
    }
    ps::add_normal_noise(batch, done, o.noise, o.seed);
    writer.write(batch);
    done += n;
    progress.update(done);
  }
  const std::uint64_t bytes = writer.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::ordered_json line;
  line["surface"] = o.surface;
  line["path"] = o.output;
  line["count"] = o.count;
  line["seed"] = o.seed;
  line["bytes"] = bytes;
  line["seconds"] = ps::json_rounded(seconds, 3);  // timings at the resolution they mean something
  line["points_per_s"] = ps::json_significant(seconds > 0 ? double(o.count) / seconds : 0.0, 4);
  std::puts(ps::json_text(line).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    if (!parse(std::vector<std::string>(argv + 1, argv + argc), o)) return 0;
    return run(o);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gen_points: %s (see gen_points --help)\n", e.what());
    return 2;
  } catch (const ps::InputError& e) {
    std::fprintf(stderr, "gen_points: bad input: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gen_points: %s\n", e.what());
    return 1;
  }
}
