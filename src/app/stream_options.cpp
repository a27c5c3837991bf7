#include "app/stream_options.h"

#include <charconv>
#include <cmath>

namespace ps::app {
namespace {

std::uint64_t with_suffix(const std::string& name, const std::string& text, double base, const char* what) {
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
    throw UsageError("--" + name + ": expected " + what + ", got '" + text + "'");
  return std::uint64_t(v * mult);
}

}  // namespace

std::uint64_t parse_byte_size(const std::string& name, const std::string& text) {
  return with_suffix(name, text, 1024.0, "a size like 64M or 1G (K, M, G, T: powers of 1024)");
}

std::uint64_t parse_count(const std::string& name, const std::string& text) {
  return with_suffix(name, text, 1000.0, "a count like 500k or 4M (k, M, G: powers of 1000)");
}

stream::StreamConfig parse_stream_options(Args& args, bool* given) {
  stream::StreamConfig c;
  bool any = false;
  if (const auto v = args.number("sse", 1e-6, 1e9)) c.sse_px = *v, any = true;
  if (const auto v = args.value("budget-splats")) c.budgets.splats = parse_count("budget-splats", *v), any = true;
  if (const auto v = args.value("budget-gpu")) c.budgets.gpu_bytes = parse_byte_size("budget-gpu", *v), any = true;
  if (const auto v = args.value("budget-upload"))
    c.budgets.upload_bytes = parse_byte_size("budget-upload", *v), any = true;
  if (const auto v = args.value("budget-cache"))
    c.budgets.cache_bytes = parse_byte_size("budget-cache", *v), any = true;
  if (args.flag("deterministic")) c.deterministic = true, any = true;
  if (const auto v = args.integer("threads", 1, 64)) c.threads = int(*v), any = true;
  if (const auto v = args.integer("fade", 0, 1000)) c.fade_frames = int(*v), any = true;
  if (given) *given = any;
  return c;
}

}  // namespace ps::app
