// The command line of every phongsplat command (app/cli.h on CLI11): usage errors exit 2 with
// "phongsplat CMD: MESSAGE (see phongsplat CMD --help)" naming the option, before any file is read or
// written; --help prints on stdout and exits 0. Each known bug of the hand-written parser has a test here
// that failed on it: `export --level 2x` read as 2, --key / --cube with trailing garbage, `build --chunk`
// dropping stray arguments, a repeated option silently taking the last value.
#include "geom/analytic_surfaces.h"

#include "test_tmp.h"
#include "xyz_fixture.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace ps {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;

std::string tmp(const std::string& name) { return test::scratch("app_options_" + name); }

CommandResult ps_run(const std::string& args) {
  return test::run_command(std::string(PHONGSPLAT_BINARY) + " " + args, "app_options");
}

/// A usage error of `cmd`: status 2, one line on stderr in main's format that contains every `words`.
void expect_usage_error(const std::string& cmd, const std::string& args, const std::vector<std::string>& words) {
  const CommandResult r = ps_run(cmd + " " + args);
  EXPECT_EQ(r.status, 2) << cmd << " " << args << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("phongsplat " + cmd + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("(see phongsplat " + cmd + " --help)"), std::string::npos) << r.err;
  for (const std::string& w : words) EXPECT_NE(r.err.find(w), std::string::npos) << "'" << w << "' not in: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

/// A small store (one chunk), built once.
const std::string& small_store() {
  static const std::string store = [] {
    const std::string xyz = tmp("sphere.xyz"), dir = tmp("sphere.store");
    test::write_xyz(xyz, sample_analytic(AnalyticSurface::sphere, 20000, 6));
    const CommandResult r = ps_run("build " + xyz + " -o " + dir + " --memory 1G --epsilon 2e-3 --quiet --force");
    EXPECT_EQ(r.status, 0) << r.err;
    return dir;
  }();
  return store;
}

TEST(AppOptions, ExportLevelWithTrailingGarbageIsAUsageError) {
  const std::string out = tmp("level.ply");
  fs::remove(out);
  ASSERT_EQ(ps_run("export " + small_store() + " --level 0 -o " + out).status, 0);  // the store is fine
  fs::remove(out);
  for (const char* level : {"0x", "2x", "1.5", "", "-1", "finest2"}) {
    expect_usage_error("export", small_store() + " --level '" + std::string(level) + "' -o " + out, {"--level"});
    EXPECT_FALSE(fs::exists(out)) << level;
  }
  expect_usage_error("export", small_store() + " --level 99 -o " + out, {"--level", "depths are 0.."});
}

TEST(AppOptions, ChunkKeyAndCubeRejectTrailingGarbage) {
  // RAW does not exist: the old parser read the garbage away and failed opening it (status 1).
  const std::string raw = tmp("missing.raw"), out = tmp("chunk_out");
  const std::string rest = " --epsilon 0.01 -o " + out;
  expect_usage_error("build", "--chunk " + raw + " --key 0,0,0,0junk --cube 0,0,0,1" + rest, {"--key", "0,0,0,0junk"});
  expect_usage_error("build", "--chunk " + raw + " --key 0,0,0,0 --cube 0,0,0,1junk" + rest, {"--cube", "0,0,0,1junk"});
  expect_usage_error("build", "--chunk " + raw + " --key 0,0,0 --cube 0,0,0,1" + rest, {"--key"});
  expect_usage_error("build", "--chunk " + raw + " --key 1,2,0,0 --cube 0,0,0,1" + rest, {"--key", "2^L"});
  expect_usage_error("build", "--chunk " + raw + " --key 0,0,0,0 --cube 0,0,0,0" + rest, {"--cube", "SIZE > 0"});
  expect_usage_error("build", "--chunk " + raw + " --key 0,0,0,0 --cube 0,0,nan,1" + rest, {"--cube"});
  EXPECT_FALSE(fs::exists(out + ".bin"));
}

TEST(AppOptions, ChunkRejectsStrayArgumentsAndBuildOnlyOptions) {
  const std::string raw = tmp("missing.raw"), out = tmp("chunk_out");
  const std::string chunk = "--chunk " + raw + " --key 0,0,0,0 --cube 0,0,0,1 --epsilon 0.01 -o " + out;
  expect_usage_error("build", chunk + " stray", {"stray"});
  expect_usage_error("build", "stray " + chunk, {"stray"});
  expect_usage_error("build", chunk + " --resume", {"--resume", "--chunk"});
  expect_usage_error("build", chunk + " --epsilon 0.02", {"--epsilon", "2 times"});
  // and the chunk's own options outside --chunk
  expect_usage_error("build", "in.xyz -o " + tmp("s.store") + " --key 0,0,0,0", {"--key", "--chunk"});
}

TEST(AppOptions, RepeatedOptionsAreUsageErrors) {
  const std::string missing = tmp("missing.xyz"), store = tmp("never.store");
  expect_usage_error("build", missing + " -o " + store + " --memory 1G --memory 2G", {"--memory", "2 times"});
  expect_usage_error("build", missing + " -o " + store + " --memory=1G --memory 2G", {"--memory", "2 times"});
  expect_usage_error("build", missing + " -o " + store + " -o " + store, {"--output", "2 times"});
  expect_usage_error("build", missing + " -o " + store + " --quiet --quiet", {"--quiet", "2 times"});
  expect_usage_error("fit", missing + " -o x.ply --epsilon 1 --epsilon auto", {"--epsilon", "2 times"});
  expect_usage_error("render", missing + " -o x.png --size 10x10 --size 20x20", {"--size", "2 times"});
  expect_usage_error("render", missing + " -o x.png --sse 1 --sse 2", {"--sse", "2 times"});
  expect_usage_error("verify", missing + " --json --json", {"--json", "2 times"});
  EXPECT_FALSE(fs::exists(store));
}

TEST(AppOptions, UnknownOptionsAndStrayArgumentsAreNamed) {
  const std::string missing = tmp("missing.ply");
  for (const char* cmd : {"fit", "render", "build", "info", "export", "verify", "tradeoff"})
    expect_usage_error(cmd, missing + " -o " + tmp("x") + " --bogus", {"unknown option --bogus"});
  expect_usage_error("fit", missing + " " + missing + " -o x.ply", {"exactly one INPUT, got 2"});
  expect_usage_error("info", missing + " other", {"exactly one STORE"});
  expect_usage_error("fit", missing + " -o x.ply --quiet=yes", {"--quiet takes no value"});
  expect_usage_error("fit", missing + " -o", {"--output needs a value"});
}

TEST(AppOptions, OutOfRangeAndMalformedValuesNameTheOptionAndTheRange) {
  const std::string missing = tmp("missing.ply"), o = " -o " + tmp("x.ply");
  expect_usage_error("fit", missing + o + " --crease-angle 200", {"--crease-angle", "200", "[0, 180]"});
  expect_usage_error("fit", missing + o + " --neighbors 2", {"--neighbors", "3..64"});
  expect_usage_error("fit", missing + o + " --neighbors 8x", {"--neighbors", "8x"});
  expect_usage_error("fit", missing + o + " --epsilon 2x", {"--epsilon", "2x", "auto"});
  expect_usage_error("fit", missing + o + " --epsilon nan", {"--epsilon", "auto"});
  expect_usage_error("fit", missing + o + " --samples 1e3", {"--samples", "whole number"});
  expect_usage_error("render", missing + " -o x.png --fov 0", {"--fov", "[1, 170]"});
  expect_usage_error("render", missing + " -o x.png --size 10x10x", {"--size", "WxH"});
  expect_usage_error("render", missing + " -o x.png --view 30,20junk", {"--view"});
  expect_usage_error("render", missing + " -o x.png --background 1,1,2", {"--background", "[0, 1]"});
  expect_usage_error("render", missing + " -o x.png --budget-gpu 1Q", {"--budget-gpu", "1Q"});
  expect_usage_error("render", missing + " -o x.png --threads 0", {"--threads", "1..64"});
  expect_usage_error("build", missing + " -o s.store --memory 1M", {"--memory", "at least 16M"});
  expect_usage_error("build", missing + " -o s.store --memory 1X", {"--memory", "unit"});
  expect_usage_error("build", missing + " -o s.store --epsilon 0", {"--epsilon", "expected a number > 0"});
  expect_usage_error("fit", missing + o + " --epsilon 0", {"--epsilon", "expected a number > 0 (or auto)"});
  expect_usage_error("render", missing + " -o x.png --epsilon 0", {"--epsilon", "expected a number > 0"});
  expect_usage_error("tradeoff", missing + " -o dir --epsilons 0.1,2", {"--epsilons", "(0, 1)"});
  expect_usage_error("tradeoff", missing + " -o dir --mode flat", {"--modes"});
}

TEST(AppOptions, ValuesThatLookLikeOptionsAndEqualsSignsStillParse) {
  // Through to the input (missing: status 1, bad input), so every option here parsed.
  const std::string missing = tmp("missing.ply");
  for (const std::string& options : {std::string("--up -y --view -45,-10"), std::string("--size=64x48 --mode=flat"),
                                     std::string("--epsilon auto --samples 010")}) {
    const CommandResult r = ps_run("render " + missing + " -o " + tmp("x.png") + " --quiet " + options);
    EXPECT_EQ(r.status, 1) << options << "\n" << r.err;
  }
}

TEST(AppOptions, HelpGoesToStdoutAndExitsZero) {
  for (const char* cmd : {"fit", "render", "build", "info", "export", "view", "verify", "tradeoff"}) {
    for (const std::string& args : {std::string(cmd) + " --help", std::string(cmd) + " -h", "help " + std::string(cmd),
                                    std::string(cmd) + " --bogus --help"}) {
      const CommandResult r = ps_run(args);
      EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
      EXPECT_NE(r.out.find("usage: phongsplat " + std::string(cmd)), std::string::npos) << args << "\n" << r.out;
      EXPECT_TRUE(r.err.empty()) << args << "\n" << r.err;
    }
  }
  const CommandResult top = ps_run("--help");
  EXPECT_EQ(top.status, 0);
  EXPECT_NE(top.out.find("commands:"), std::string::npos);
  EXPECT_EQ(ps_run("").status, 2);
  EXPECT_EQ(ps_run("frobnicate").status, 2);
}

}  // namespace
}  // namespace ps
