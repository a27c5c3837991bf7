#include "app/args.h"

#include <charconv>
#include <cmath>

namespace ps::app {

Args::Args(std::vector<std::string> argv) : argv_(std::move(argv)), used_(argv_.size(), false) {}

bool Args::flag(const std::string& name) {
  bool found = false;
  for (std::size_t i = 0; i < argv_.size(); ++i)
    if (!used_[i] && argv_[i] == "--" + name) used_[i] = true, found = true;
  return found;
}

bool Args::help() {
  bool found = flag("help");
  for (std::size_t i = 0; i < argv_.size(); ++i)
    if (!used_[i] && argv_[i] == "-h") used_[i] = true, found = true;
  return found;
}

std::optional<std::string> Args::value(const std::string& name, const std::string& alias) {
  std::optional<std::string> out;
  const std::string key = "--" + name;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (used_[i]) continue;
    const std::string& a = argv_[i];
    if (a == key || (!alias.empty() && a == alias)) {
      if (i + 1 >= argv_.size()) throw UsageError(a + " needs a value");
      used_[i] = used_[i + 1] = true;
      out = argv_[++i];
    } else if (a.rfind(key + "=", 0) == 0) {
      used_[i] = true;
      out = a.substr(key.size() + 1);
    }
  }
  return out;
}

std::string Args::value_or(const std::string& name, const std::string& fallback, const std::string& alias) {
  return value(name, alias).value_or(fallback);
}

namespace {

double parse_number(const std::string& name, const std::string& v, double lo, double hi, const std::string& expected) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || end != v.data() + v.size() || !std::isfinite(x))
    throw UsageError("--" + name + ": expected " + expected + ", got '" + v + "'");
  if (x < lo || x > hi)
    throw UsageError("--" + name + ": " + v + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

}  // namespace

std::optional<double> Args::number(const std::string& name, double lo, double hi, const std::string& alias) {
  const auto v = value(name, alias);
  if (!v) return std::nullopt;
  return parse_number(name, *v, lo, hi, "a number");
}

std::optional<double> Args::number_or_word(const std::string& name, const std::string& word, double lo, double hi) {
  const auto v = value(name);
  if (!v || *v == word) return std::nullopt;
  return parse_number(name, *v, lo, hi, "a number or " + word);
}

std::optional<long long> Args::integer(const std::string& name, long long lo, long long hi) {
  const auto v = value(name);
  if (!v) return std::nullopt;
  long long x = 0;
  const auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || end != v->data() + v->size())
    throw UsageError("--" + name + ": expected a whole number, got '" + *v + "'");
  if (x < lo || x > hi)
    throw UsageError("--" + name + ": " + *v + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

std::vector<std::string> Args::finish() {
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (used_[i]) continue;
    if (argv_[i].size() > 1 && argv_[i][0] == '-') throw UsageError("unknown option " + argv_[i]);
    rest.push_back(argv_[i]);
  }
  return rest;
}

}  // namespace ps::app
