// Minimal command-line parsing for the phongsplat subcommands: `--name value`, `--name=value`, flags,
// positionals, and an error for anything not asked for.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ps::app {

/// A usage error: main prints it with the subcommand's --help hint and exits with status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  Args(std::vector<std::string> argv);

  /// True when `--name` was given as a flag.
  bool flag(const std::string& name);
  /// True when `--help` or `-h` was given.
  bool help();
  /// The value of `--name VALUE` / `--name=VALUE`, or nothing.
  std::optional<std::string> value(const std::string& name, const std::string& alias = "");
  std::string value_or(const std::string& name, const std::string& fallback, const std::string& alias = "");
  /// Parsed numbers; UsageError when the value is not a number in [lo, hi].
  std::optional<double> number(const std::string& name, double lo, double hi, const std::string& alias = "");
  std::optional<long long> integer(const std::string& name, long long lo, long long hi);
  /// A number in [lo, hi] or the word `word` (e.g. `--epsilon 0.01` or `--epsilon auto`, the word saying
  /// what leaving the option out does): nothing when absent or the word; UsageError for anything else.
  std::optional<double> number_or_word(const std::string& name, const std::string& word, double lo, double hi);
  /// The remaining non-option arguments; throws UsageError for options nobody asked for.
  std::vector<std::string> finish();

 private:
  std::vector<std::string> argv_;
  std::vector<bool> used_;
};

}  // namespace ps::app
