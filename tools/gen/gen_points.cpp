// gen_points: writes N samples with normals of a procedural surface (geom/procedural.h) or of a mesh
// (io/mesh.h, area-weighted) to a binary little-endian PLY. Samples are drawn in batches of kBatch and
// packed into a 1 MiB buffer, so memory stays a few MB whatever N; the file is written as OUT.partial and
// renamed into place. Prints one JSON line on stdout. Exit status: 0 success, 1 I/O or bad input,
// 2 usage error.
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
#include <string_view>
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

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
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

double parse_real(const std::string& name, std::string_view s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    throw UsageError("--" + name + ": expected a finite number, found '" + std::string(s) + "'");
  return v;
}

std::uint64_t parse_count(const std::string& s) {
  static const std::map<char, double> kSuffix = {{'k', 1e3}, {'K', 1e3}, {'M', 1e6}, {'G', 1e9}};
  std::string_view digits = s;
  double scale = 1.0;
  if (!s.empty() && kSuffix.count(s.back())) scale = kSuffix.at(s.back()), digits.remove_suffix(1);
  const double v = parse_real("count", digits) * scale;
  if (!(v >= 1.0 && v <= 1e12) || v != std::floor(v))
    throw UsageError("--count: expected a whole number from 1 to 1e12, found '" + s + "'");
  return std::uint64_t(v);
}

Options parse(const std::vector<std::string>& args) {
  Options o;
  std::map<std::string, std::string> values;
  const std::vector<std::string> valued = {"surface", "count", "output", "seed", "noise", "offset"};
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i], value;
    bool has_value = false;
    if (a == "-o") a = "--output";
    if (a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "'");
    a = a.substr(2);
    if (const auto eq = a.find('='); eq != std::string::npos) value = a.substr(eq + 1), a.resize(eq), has_value = true;
    const bool wants = std::find(valued.begin(), valued.end(), a) != valued.end();
    if (!wants && a != "colors" && a != "double" && a != "no-normals") throw UsageError("unknown option --" + a);
    if (values.count(a)) throw UsageError("--" + a + " given twice");
    if (wants && !has_value) {
      if (i + 1 >= args.size()) throw UsageError("--" + a + " needs a value");
      value = args[++i];
    } else if (!wants && has_value) {
      throw UsageError("--" + a + " takes no value");
    }
    values[a] = value;
  }
  for (const char* required : {"surface", "count", "output"})
    if (!values.count(required)) throw UsageError(std::string("--") + required + " is required");
  o.surface = values["surface"];
  static const std::vector<std::string> kSurfaces = {"sphere", "torus", "terrain", "city"};
  if (std::find(kSurfaces.begin(), kSurfaces.end(), o.surface) == kSurfaces.end() &&
      !(o.surface.rfind("mesh:", 0) == 0 && o.surface.size() > 5))
    throw UsageError("--surface: expected city, torus, sphere, terrain or mesh:PATH, found '" + o.surface + "'");
  o.count = parse_count(values["count"]);
  o.output = values["output"];
  if (o.output.empty()) throw UsageError("--output: expected a file name");
  if (values.count("seed")) {
    const std::string& s = values["seed"];
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), o.seed);
    if (ec != std::errc() || end != s.data() + s.size())
      throw UsageError("--seed: expected an unsigned 64-bit integer, found '" + s + "'");
  }
  if (values.count("noise")) {
    o.noise = parse_real("noise", values["noise"]);
    if (o.noise < 0.0) throw UsageError("--noise: expected a standard deviation >= 0");
  }
  if (values.count("offset")) {
    const std::string& s = values["offset"];
    const auto c1 = s.find(','), c2 = c1 == std::string::npos ? c1 : s.find(',', c1 + 1);
    if (c2 == std::string::npos || s.find(',', c2 + 1) != std::string::npos)
      throw UsageError("--offset: expected X,Y,Z, found '" + s + "'");
    const std::string_view v(s);
    o.offset = {parse_real("offset", v.substr(0, c1)), parse_real("offset", v.substr(c1 + 1, c2 - c1 - 1)),
                parse_real("offset", v.substr(c2 + 1))};
  }
  o.colors = values.count("colors") > 0;
  o.doubles = values.count("double") > 0;
  o.normals = values.count("no-normals") == 0;
  return o;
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
  const std::vector<std::string> args(argv + 1, argv + argc);
  for (const std::string& a : args)
    if (a == "--help" || a == "-h") return std::fputs(kUsage, stdout), 0;
  try {
    return run(parse(args));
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
