// The usage error of the commands and tools (app/cli.h parses into it).
#pragma once

#include <stdexcept>

namespace ps::app {

/// A usage error: main (or a tool's main) prints it with the --help hint and exits with status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ps::app
