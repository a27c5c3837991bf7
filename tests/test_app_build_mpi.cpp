// `phongsplat build --mpi` under Open MPI's mpirun: 1, 2 and 3 ranks build the single-process store byte
// for byte (every file but meta.json), and a rank killed in the middle of the chunks fails the job without
// a store, after which `--resume` (without MPI) finishes it identically. Input: 80 of the lion scan's LAS
// tiles (tools/fetch-data.sh), which the ranks share; --memory 16M makes dozens of chunks.
#include "preprocess/build_ranks.h"
#include "preprocess/store_verify.h"

#include "test_tmp.h"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace ps {
namespace {

namespace fs = std::filesystem;

const std::string kBin = PHONGSPLAT_BINARY;
const std::string kOptions = " --memory 16M --threads 1 --quiet";

std::string tmp(const std::string& name) { return test::scratch("mpi_" + name); }

// A folder of 80 of the tiles (links): about 120k points, several dozen chunks, files for every rank.
std::string input() {
  static const std::string dir = [] {
    const std::string d = tmp("tiles"), from = std::string(PHONGSPLAT_DATA_DIR) + "/lion/lion_takanawa_las/data";
    fs::remove_all(d);
    fs::create_directories(d);
    std::vector<fs::path> tiles;
    for (const auto& e : fs::directory_iterator(from)) tiles.push_back(e.path());
    std::sort(tiles.begin(), tiles.end());
    for (std::size_t i = 0; i < tiles.size() && i < 80; ++i) fs::create_symlink(tiles[i], d + "/" + tiles[i].filename().string());
    return d;
  }();
  return dir;
}

// mpirun as root (CI runs as root: Open MPI refuses without these), more ranks than cores allowed.
std::string mpirun(int ranks) {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -np " + std::to_string(ranks) +
         " --oversubscribe ";
}

const std::map<std::string, std::string>& reference() {
  static const std::map<std::string, std::string> files = [] {
    const std::string store = tmp("single.store");
    fs::remove_all(store);
    const test::CommandResult r = test::run_command(kBin + " build " + input() + " -o " + store + kOptions, "single");
    EXPECT_EQ(r.status, 0) << r.err;
    return test::store_files(store);
  }();
  return files;
}

// The processes whose parent is `parent` (from /proc: no procps needed).
std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const std::size_t close = line.rfind(')');  // pid (comm) state ppid ...
    if (close == std::string::npos) continue;
    char state = 0;
    long ppid = 0;
    if (std::sscanf(line.c_str() + close + 1, " %c %ld", &state, &ppid) == 2 && ppid == parent)
      out.push_back(pid_t(std::stol(name)));
  }
  return out;
}

TEST(BuildMpi, OneTwoAndThreeRanksBuildTheSingleProcessStore) {
  if (!mpi_available()) GTEST_SKIP() << "this phongsplat was built without MPI (libopenmpi-dev)";
  ASSERT_TRUE(fs::exists(std::string(PHONGSPLAT_DATA_DIR) + "/lion/lion_takanawa_las/data")) << "run tools/fetch-data.sh";
  const auto& expected = reference();
  ASSERT_GT(expected.size(), 50u);
  for (const int ranks : {1, 2, 3}) {
    SCOPED_TRACE(std::to_string(ranks) + " ranks");
    const std::string store = tmp(std::to_string(ranks) + "ranks.store");
    fs::remove_all(store);
    const test::CommandResult r = test::run_command(
        mpirun(ranks) + kBin + " build " + input() + " -o " + store + kOptions + " --mpi", "ranks");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(test::store_files(store) == expected) << "the store differs from the single-process one";
    EXPECT_TRUE(verify_store(store).ok());
    EXPECT_FALSE(fs::exists(store + ".building"));
  }
}

TEST(BuildMpi, ARankKilledMidBuildFailsTheJobAndResumeFinishesIt) {
  if (!mpi_available()) GTEST_SKIP() << "this phongsplat was built without MPI (libopenmpi-dev)";
  const auto& expected = reference();
  const std::string store = tmp("killed.store"), work = store + ".building", err = tmp("killed_stderr.txt");
  fs::remove_all(store);
  fs::remove_all(work);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = "exec env " + mpirun(2) + kBin + " build " + input() + " -o " + store + kOptions +
                            " --mpi >/dev/null 2>" + err;
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  // The moment: some chunks done (their .nodes files written), by what the build has written, not by time.
  int status = 0;
  bool killed = false;
  while (!killed) {
    if (waitpid(pid, &status, WNOHANG) == pid) break;
    if (test::count_files(work + "/chunks", ".nodes") >= 3) {
      const std::vector<pid_t> ranks = children_of(pid);  // mpirun starts its local ranks itself
      ASSERT_EQ(ranks.size(), 2u) << "mpirun's ranks";
      kill(ranks.back(), SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(killed) << "the build ended before a rank could be killed: " << test::slurp(err);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << "mpirun's status " << status;
  EXPECT_FALSE(fs::exists(store)) << "a failed job left something that opens as a store";
  EXPECT_TRUE(fs::exists(work + "/plan.json")) << "the phases before the chunks were complete";
  // --resume without MPI finishes from the chunks already written.
  const test::CommandResult r =
      test::run_command(kBin + " build " + input() + " -o " + store + " --memory 16M --threads 1 --resume", "resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"resumed\":true"), std::string::npos) << r.out;
  EXPECT_TRUE(test::store_files(store) == expected) << "the resumed store differs from the single-process one";
}

}  // namespace
}  // namespace ps
