// Command-line parsing for the phongsplat commands and the tools, on CLI11. Each command builds one
// CLI::App, configures it with setup_cli (the rules every command shares), registers its options into a
// struct, and parses with parse_cli, which turns whatever CLI11 rejects into a UsageError naming the
// option. The value checks below are stricter than CLI11's own conversions (which read integers in base 0,
// so that 010 is 8, and let NaN through CLI::Range): each reads the whole text or names what it expected.
#pragma once

#include "app/usage_error.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ps::app {

/// Configures `app` the way every command and tool parses:
/// - `-h` / `--help` print `help` (the command's own text) on stdout, and parse_cli returns false;
/// - every option, flags included, may be given once: a repeat is a usage error ("--memory given 2 times");
/// - flags take no value (`--quiet=yes` is an error);
/// - options nobody registered are usage errors naming them ("unknown option --bogus"), and so are
///   positionals when the command registered none (a command that takes some registers a vector and
///   checks how many it got).
void setup_cli(CLI::App& app, std::string help);

/// Parses `args` (without the program and command names) into the options registered on `app`. Returns
/// false when help was asked for (printed on stdout; the caller exits 0); throws UsageError for anything
/// CLI11 or a value check rejects, the message naming the option.
bool parse_cli(CLI::App& app, std::vector<std::string> args);

/// A tool's main around `body`: what it throws is printed on stderr as "TOOL: message" and returns 2 for a
/// UsageError (with the --help hint) and 1 for any other std::exception.
int tool_main(const char* tool, const std::function<int()>& body);

/// True when any of `options` was on the command line.
bool any_given(const std::vector<CLI::Option*>& options);

// ---- value checks: parse functions that read the whole text and throw std::invalid_argument saying what
// they expected (the option's name is added by the CLI::Validator they become).

/// A finite number in [lo, hi].
double parse_number(const std::string& text, double lo, double hi);
/// A whole number in [lo, hi] (decimal digits only, optional sign).
long long parse_whole(const std::string& text, long long lo, long long hi);
/// `count` finite numbers separated by `sep` (e.g. "0,0,0,1"), nothing else.
std::vector<double> parse_numbers(const std::string& text, char sep, std::size_t count);

/// A check for options of type double: a finite number in [lo, hi].
CLI::Validator number_in(double lo, double hi);
/// A transform for integer options: a whole number in [lo, hi], rewritten to plain decimal for CLI11.
CLI::Validator whole_in(long long lo, long long hi);

/// Adds `name` (e.g. "--size") whose value `parse` reads (text -> value; what it throws as
/// std::invalid_argument is a usage error naming the option, before any value is applied) and hands to
/// `apply` when given. `type` names the value in messages (e.g. "WxH").
template <class Parse, class Apply>
CLI::Option* add_value(CLI::App& app, const std::string& name, Parse parse, Apply apply,
                       const std::string& type = "VALUE") {
  CLI::Validator check(
      [parse](std::string& text) -> std::string {
        try {
          (void)parse(text);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      type);
  return app.add_option_function<std::string>(name, [parse, apply](const std::string& text) { apply(parse(text)); })
      ->check(check)
      ->type_name(type);
}

/// add_value storing the parsed value in `target` (which must outlive the parse).
template <class T, class Parse>
CLI::Option* add_parsed(CLI::App& app, const std::string& name, T& target, Parse parse,
                        const std::string& type = "VALUE") {
  return add_value(app, name, parse, [&target](auto&& v) { target = std::forward<decltype(v)>(v); }, type);
}

/// Text (a path, a name) into `target` (nothing when absent).
CLI::Option* add_text(CLI::App& app, const std::string& name, std::optional<std::string>& target,
                      const std::string& type = "FILE");
/// The positionals (INPUT...) into `target`; the command checks how many it got.
CLI::Option* add_positionals(CLI::App& app, std::vector<std::string>& target, const std::string& name = "INPUT");
/// A number in [lo, hi] into `target` (nothing when absent).
CLI::Option* add_number(CLI::App& app, const std::string& name, std::optional<double>& target, double lo, double hi);
/// A whole number in [lo, hi] into `target` (nothing when absent).
CLI::Option* add_whole(CLI::App& app, const std::string& name, std::optional<long long>& target, long long lo,
                       long long hi);
/// A number in [lo, hi] or the word `word` (e.g. `--epsilon 0.01` or `--epsilon auto`, the word saying what
/// leaving the option out does): `target` stays empty when absent or the word. `positive`: lo itself is
/// refused too (a tolerance of 0).
CLI::Option* add_number_or_word(CLI::App& app, const std::string& name, std::optional<double>& target,
                                const std::string& word, double lo, double hi, bool positive = false);

}  // namespace ps::app
