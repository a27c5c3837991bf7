// The phongsplat subcommands. Each takes its arguments (without the program and command names), parses
// them with its own CLI::App (app/cli.h: --help prints the command's text on stdout and returns 0;
// unknown, repeated and malformed options are UsageErrors), returns the process exit status, and may
// throw UsageError (status 2) or any std::exception (status 1).
#pragma once

#include "app/cli.h"

#include <string>
#include <vector>

namespace ps::app {

using Arguments = std::vector<std::string>;

int cmd_fit(const Arguments& args);
int cmd_render(const Arguments& args);
int cmd_build(const Arguments& args);
int cmd_info(const Arguments& args);
int cmd_export(const Arguments& args);
int cmd_view(const Arguments& args);
int cmd_tradeoff(const Arguments& args);
int cmd_verify(const Arguments& args);

}  // namespace ps::app
