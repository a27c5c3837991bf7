#include "app/cli.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace ps::app {
namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string range_text(double lo, double hi) {
  if (hi >= 1e300) return ">= " + number_text(lo);
  return "in [" + number_text(lo) + ", " + number_text(hi) + "]";
}

std::string whole_range_text(long long lo, long long hi) {
  return "in " + std::to_string(lo) + ".." + std::to_string(hi);
}

/// The message for a ParseError, in the words of the old parser where CLI11's are vague.
std::string message(const CLI::App& app, const CLI::ParseError& e) {
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    std::string out;
    for (const std::string& a : app.remaining()) {
      if (!out.empty()) out += "; ";
      out += a.size() > 1 && a[0] == '-' ? "unknown option " + a : "unexpected argument '" + a + "'";
    }
    if (!out.empty()) return out;
  }
  const std::string what = e.what();
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    for (const CLI::Option* o : app.get_options())
      if (o->count() > 1 && o->get_multi_option_policy() == CLI::MultiOptionPolicy::Throw)
        return o->get_name() + " given " + std::to_string(o->count()) + " times";
    // "NAME was given a disallowed flag override" (NAME without dashes) and "NAME: 1 required TYPE missing"
    if (const auto at = what.find(" was given a disallowed flag override"); at != std::string::npos)
      return (what.rfind("-", 0) == 0 ? "" : "--") + what.substr(0, at) + " takes no value";
    if (const auto colon = what.find(": "); colon != std::string::npos && what.find(" missing", colon) != std::string::npos)
      return what.substr(0, colon) + " needs a value";
  }
  return what;
}

}  // namespace

void setup_cli(CLI::App& app, std::string help) {
  app.set_help_flag("-h,--help", "this text");
  app.formatter_fn([help = std::move(help)](const CLI::App*, std::string, CLI::AppFormatMode) { return help; });
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::Throw)->disable_flag_override();
  app.allow_extras(false);
}

bool parse_cli(CLI::App& app, std::vector<std::string> args) {
  // Help first, whatever else is on the line (as before: `phongsplat fit --bogus --help` shows the help).
  for (const std::string& a : args) {
    if (a == "--") break;
    if (a == "-h" || a == "--help") {
      std::fputs(app.help().c_str(), stdout);
      return false;
    }
  }
  // Every option once, flags too (CLI11 makes flags take the last; option_defaults() covers the rest).
  for (CLI::Option* o : app.get_options())
    if (o != app.get_help_ptr()) o->multi_option_policy(CLI::MultiOptionPolicy::Throw);
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return false;
  } catch (const CLI::ParseError& e) {
    throw UsageError(message(app, e));
  }
  return true;
}

int tool_main(const char* tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s (see %s --help)\n", tool, e.what(), tool);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return 1;
  }
}

bool any_given(const std::vector<CLI::Option*>& options) {
  return std::any_of(options.begin(), options.end(), [](const CLI::Option* o) { return o->count() > 0; });
}

double parse_number(const std::string& text, double lo, double hi) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    throw std::invalid_argument("expected a number " + range_text(lo, hi) + ", got '" + text + "'");
  if (v < lo || v > hi) throw std::invalid_argument(text + " is outside the range: expected a number " + range_text(lo, hi));
  return v;
}

long long parse_whole(const std::string& text, long long lo, long long hi) {
  long long v = 0;
  const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
  const auto [end, ec] = std::from_chars(begin, text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size())
    throw std::invalid_argument("expected a whole number " + whole_range_text(lo, hi) + ", got '" + text + "'");
  if (v < lo || v > hi)
    throw std::invalid_argument(text + " is outside the range: expected a whole number " + whole_range_text(lo, hi));
  return v;
}

std::vector<double> parse_numbers(const std::string& text, char sep, std::size_t count) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(sep, start), text.size());
    double v = 0.0;
    const auto [p, ec] = std::from_chars(text.data() + start, text.data() + end, v);
    if (ec != std::errc() || p != text.data() + end || !std::isfinite(v)) {
      out.clear();
      break;
    }
    out.push_back(v);
    start = end + 1;
  }
  if (out.size() != count) {
    std::string form;
    for (std::size_t i = 0; i < count; ++i) form += (i ? std::string(1, sep) : "") + "N";
    throw std::invalid_argument("expected " + std::to_string(count) + " numbers as " + form + ", got '" + text + "'");
  }
  return out;
}

CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        try {
          (void)parse_number(text, lo, hi);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      "NUMBER");
}

CLI::Validator whole_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        try {
          text = std::to_string(parse_whole(text, lo, hi));  // plain decimal: CLI11 would read 010 as octal
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      "INT");
}

CLI::Option* add_text(CLI::App& app, const std::string& name, std::optional<std::string>& target,
                      const std::string& type) {
  return add_parsed(app, name, target, [](const std::string& t) { return t; }, type);
}

CLI::Option* add_positionals(CLI::App& app, std::vector<std::string>& target, const std::string& name) {
  return app.add_option(name, target);
}

CLI::Option* add_number(CLI::App& app, const std::string& name, std::optional<double>& target, double lo, double hi) {
  return add_parsed<std::optional<double>>(
      app, name, target, [lo, hi](const std::string& t) { return std::optional<double>(parse_number(t, lo, hi)); },
      "NUMBER");
}

CLI::Option* add_whole(CLI::App& app, const std::string& name, std::optional<long long>& target, long long lo,
                       long long hi) {
  return add_parsed<std::optional<long long>>(
      app, name, target, [lo, hi](const std::string& t) { return std::optional<long long>(parse_whole(t, lo, hi)); },
      "INT");
}

CLI::Option* add_number_or_word(CLI::App& app, const std::string& name, std::optional<double>& target,
                                const std::string& word, double lo, double hi, bool positive) {
  return add_parsed<std::optional<double>>(
      app, name, target,
      [word, lo, hi, positive](const std::string& t) -> std::optional<double> {
        if (t == word) return std::nullopt;
        try {
          const double v = parse_number(t, lo, hi);
          if (positive && v <= lo)
            throw std::invalid_argument(t + " is outside the range: expected a number > " + number_text(lo) +
                                        (hi < 1e300 ? " and <= " + number_text(hi) : std::string()));
          return v;
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(std::string(e.what()) + " (or " + word + ")");
        }
      },
      "NUMBER|" + word);
}

}  // namespace ps::app
