// `phongsplat verify STORE`: every checksum and invariant of a store (preprocess/store_verify.h), the
// damaged nodes listed, exit status 1 when anything is wrong.
#include "app/commands.h"
#include "app/progress.h"
#include "preprocess/store_verify.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <mutex>

namespace ps::app {

int cmd_verify(const Arguments& args) {
  CLI::App app("phongsplat verify", "verify");
  setup_cli(app,
            "usage: phongsplat verify STORE [--json] [--quiet]\n"
            "\n"
            "Checks a store without trusting it: meta.json and the hierarchy (order, parents, child masks, finite\n"
            "errors and bounds, octant counts, payload files and extents), every payload's CRC-32 and decoded\n"
            "splats (finite, sorted by octant as the record counts them, ellipses inside the record's bounds), and\n"
            "the occupancy grid (each active voxel names a leaf whose cell holds it). Lists every damaged node.\n"
            "\n"
            "  --json   print the report as one JSON object on stdout\n"
            "  --quiet  no progress on stderr\n"
            "\n"
            "Exit status: 0 intact, 1 damaged or unreadable, 2 usage error.\n");
  bool json = false, quiet = false;
  std::vector<std::string> in;
  app.add_flag("--json", json);
  app.add_flag("--quiet", quiet);
  add_positionals(app, in, "STORE");
  if (!parse_cli(app, args)) return 0;
  if (in.size() != 1) throw UsageError("expected exactly one STORE");
  std::mutex mutex;
  const VerifyReport r = verify_store(in[0], [&](std::size_t done, std::size_t total) {
    if (quiet) return;
    const std::lock_guard<std::mutex> lock(mutex);
    std::fprintf(stderr, "\rverify: %zu / %zu nodes", done, total);
    if (done == total) std::fputc('\n', stderr);
  });
  if (json) {
    nlohmann::ordered_json out;
    out["store"] = r.store;
    out["ok"] = r.ok();
    out["opened"] = r.opened;
    out["nodes"] = r.nodes;
    out["splats"] = r.splats;
    out["payload_bytes"] = r.payload_bytes;
    out["damaged_nodes"] = r.damaged_nodes;
    nlohmann::ordered_json problems = nlohmann::ordered_json::array();
    for (const VerifyProblem& p : r.problems) problems.push_back({{"node", p.node}, {"problem", p.what}});
    out["problems"] = problems;
    std::printf("%s\n", out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  } else {
    for (const VerifyProblem& p : r.problems) std::printf("damaged: %s\n", p.what.c_str());
    std::printf("%s: %zu nodes, %llu splats, %llu payload bytes verified: %s\n", r.store.c_str(), r.nodes,
                (unsigned long long)r.splats, (unsigned long long)r.payload_bytes,
                r.ok() ? "intact" : (std::to_string(r.damaged_nodes.size()) + " damaged nodes, " +
                                     std::to_string(r.problems.size()) + " problems").c_str());
  }
  return r.ok() ? 0 : 1;
}

}  // namespace ps::app
