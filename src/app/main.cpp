// phongsplat: out-of-core level-of-detail renderer for massive point scans, built on Phong splatting.
// The only place that prints errors and chooses exit codes.
#include "app/commands.h"
#include "io/input_error.h"

#include <cstdio>
#include <exception>
#include <map>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: phongsplat <command> [options]\n"
    "\n"
    "commands:\n"
    "  fit       fit Phong splats to a point set or mesh and write a splat PLY\n"
    "  render    render splats (or a point set / mesh, or a mesh as ground truth) to a PNG, headless\n"
    "  view      the same renderer in a window with an orbit camera (needs a display, e.g. xvfb-run)\n"
    "  build     build an out-of-core LOD store of Phong splats from point sets of any size\n"
    "  info      print a store's levels, nodes, splats and parameters\n"
    "  export    write one level of a store as a splat PLY\n"
    "  verify    check every checksum and invariant of a store, list the damaged nodes\n"
    "  tradeoff  measure image error against splats and frame time for flat, gouraud and phong splats\n"
    "  help      show this text, or `phongsplat help COMMAND` for a command's options\n"
    "\n"
    "Every command takes --help. Exit status: 0 success, 1 failure (bad input, I/O), 2 usage error.\n";

using Command = int (*)(const ps::app::Arguments&);

const std::map<std::string, Command>& commands() {
  static const std::map<std::string, Command> table = {
      {"fit", ps::app::cmd_fit},         {"render", ps::app::cmd_render},     {"build", ps::app::cmd_build},
      {"info", ps::app::cmd_info},       {"export", ps::app::cmd_export},     {"view", ps::app::cmd_view},
      {"tradeoff", ps::app::cmd_tradeoff}, {"verify", ps::app::cmd_verify}};
  return table;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> rest(argv + 1, argv + argc);
  if (rest.empty() || rest[0] == "--help" || rest[0] == "-h" || (rest[0] == "help" && rest.size() == 1)) {
    std::fputs(kUsage, rest.empty() ? stderr : stdout);
    return rest.empty() ? 2 : 0;
  }
  std::string name = rest[0];
  rest.erase(rest.begin());
  if (name == "help") {  // `phongsplat help fit` == `phongsplat fit --help`
    name = rest[0];
    rest = {"--help"};
  }
  const auto it = commands().find(name);
  if (it == commands().end()) {
    std::fprintf(stderr, "phongsplat: unknown command '%s'\n\n%s", name.c_str(), kUsage);
    return 2;
  }
  try {
    return it->second(rest);
  } catch (const ps::app::UsageError& e) {
    std::fprintf(stderr, "phongsplat %s: %s (see phongsplat %s --help)\n", name.c_str(), e.what(), name.c_str());
    return 2;
  } catch (const ps::InputError& e) {
    std::fprintf(stderr, "phongsplat %s: bad input: %s\n", name.c_str(), e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "phongsplat %s: %s\n", name.c_str(), e.what());
    return 1;
  }
}
