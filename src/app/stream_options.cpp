#include "app/stream_options.h"

#include "app/cli.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace ps::app {
namespace {

std::uint64_t with_suffix(const std::string& text, double base, const char* what) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  const std::string unit(p, text.data() + text.size());
  double mult = 1.0;
  if (unit == "k" || unit == "K")
    mult = base;
  else if (unit == "M")
    mult = base * base;
  else if (unit == "G")
    mult = base * base * base;
  else if (unit == "T")
    mult = base * base * base * base;
  if (ec != std::errc() || (!unit.empty() && mult == 1.0) || !(v >= 0.0) || !std::isfinite(v) || v * mult > 9.0e18 ||
      std::floor(v * mult) != v * mult)
    throw std::invalid_argument(std::string("expected ") + what + ", got '" + text + "'");
  return std::uint64_t(v * mult);
}

}  // namespace

std::uint64_t parse_byte_size(const std::string& text) {
  return with_suffix(text, 1024.0, "a size like 64M or 1G (K, M, G, T: powers of 1024)");
}

std::uint64_t parse_count(const std::string& text) {
  return with_suffix(text, 1000.0, "a count like 500k or 4M (k, M, G: powers of 1000)");
}

std::vector<CLI::Option*> add_stream_options(CLI::App& app, stream::StreamConfig& c) {
  auto whole = [](long long lo, long long hi) {
    return [lo, hi](const std::string& t) { return int(parse_whole(t, lo, hi)); };
  };
  return {
      add_parsed<double>(app, "--sse", c.sse_px, [](const std::string& t) { return parse_number(t, 1e-6, 1e9); },
                         "PIXELS"),
      add_parsed<std::uint64_t>(app, "--budget-splats", c.budgets.splats, parse_count, "N"),
      add_parsed<std::uint64_t>(app, "--budget-gpu", c.budgets.gpu_bytes, parse_byte_size, "SIZE"),
      add_parsed<std::uint64_t>(app, "--budget-upload", c.budgets.upload_bytes, parse_byte_size, "SIZE"),
      add_parsed<std::uint64_t>(app, "--budget-cache", c.budgets.cache_bytes, parse_byte_size, "SIZE"),
      app.add_flag("--deterministic", c.deterministic),
      add_parsed<int>(app, "--threads", c.threads, whole(1, 64), "N"),
      add_parsed<int>(app, "--fade", c.fade_frames, whole(0, 1000), "FRAMES"),
  };
}

}  // namespace ps::app
