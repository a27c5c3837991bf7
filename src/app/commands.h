// The phongsplat subcommands. Each takes its arguments (without the program and command names), returns
// the process exit status, and may throw UsageError (status 2) or any std::exception (status 1).
#pragma once

#include "app/args.h"

namespace ps::app {

int cmd_fit(Args& args);
int cmd_render(Args& args);
int cmd_build(Args& args);
int cmd_info(Args& args);
int cmd_export(Args& args);
int cmd_view(Args& args);
int cmd_tradeoff(Args& args);
int cmd_verify(Args& args);

}  // namespace ps::app
