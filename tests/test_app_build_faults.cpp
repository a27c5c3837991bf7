// Faults during `phongsplat build`: Ctrl-C, a full disk, an input that changes or disappears between the
// builder's passes. Each is a clear error (or a clean stop), never a store that opens, and the build
// afterwards (--resume where the work could be kept) makes the same bytes as one that met no fault.
#include "geom/analytic_surfaces.h"
#include "io/input_error.h"
#include "io/store_reader.h"
#include "preprocess/build_store.h"

#include "test_tmp.h"
#include "xyz_fixture.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace ps {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) { return test::scratch("build_faults_" + name); }

int run(const std::string& args) {
  return test::run_command(std::string(PHONGSPLAT_BINARY) + " " + args, "build_faults").status;
}

using test::count_files;
std::map<std::string, std::string> files_of(const std::string& dir) { return test::store_files(dir); }

std::vector<std::string> partial_files(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.path().extension() == ".partial") out.push_back(e.path().string());
  return out;
}

const std::string& input() {
  static const std::string path = [] {
    const std::string p = tmp("sphere.xyz");
    test::write_xyz(p, sample_analytic(AnalyticSurface::sphere, 120000, 5));
    return p;
  }();
  return path;
}

const std::string kArgs = " --memory 16M --epsilon 2e-3 --threads 2 --quiet";

const std::map<std::string, std::string>& reference() {
  static const std::map<std::string, std::string> files = [] {
    const std::string store = tmp("reference.store");
    EXPECT_EQ(run("build " + input() + " -o " + store + kArgs + " --force"), 0);
    return files_of(store);
  }();
  return files;
}

struct Exit {
  bool exited = false;  ///< false: ended by a signal
  int status = -1;      ///< exit status, or the signal's number
  std::string err;
};

// Runs the phongsplat command line `args` in a child; `prepare` runs in the child before exec (limits).
// Sends `sig` once `reached()` holds (never, when `sig` is 0). `reached_out` says whether it did.
Exit run_child(const std::string& args, const std::function<void()>& prepare, int sig,
               const std::function<bool()>& reached, bool* reached_out = nullptr) {
  const std::string err_path = test::scratch("build_faults_child_stderr.txt");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (prepare) prepare();
    const std::string cmd = "exec " + std::string(PHONGSPLAT_BINARY) + " " + args + " >/dev/null 2>" + err_path;
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  int status = 0;
  bool hit = false;
  if (sig) {
    while (!(hit = reached())) {
      if (waitpid(pid, &status, WNOHANG) == pid) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (hit) kill(pid, sig);
  }
  if (!sig || hit) waitpid(pid, &status, 0);
  if (reached_out) *reached_out = hit;
  Exit e;
  e.exited = WIFEXITED(status);
  e.status = e.exited ? WEXITSTATUS(status) : WTERMSIG(status);
  e.err = test::slurp(err_path);
  return e;
}

TEST(BuildFaults, CtrlCStopsCleanlyAndResumeFinishesIdentically) {
  const auto& expected = reference();
  const std::string store = tmp("sigint.store"), work = store + ".building";
  // SIGINT at three moments recognised by what the build has written (no timing): while distributing,
  // with some chunks done, and with most done.
  const std::vector<std::pair<const char*, std::function<bool()>>> moments = {
      {"distributing", [&] { return count_files(work + "/points", ".raw") > 0; }},
      {"some chunks done", [&] { return count_files(work + "/chunks", ".nodes") >= 3; }},
      {"most chunks done", [&] { return count_files(work + "/chunks", ".nodes") >= 8; }},
  };
  int stopped = 0;
  for (const auto& [name, reached] : moments) {
    fs::remove_all(store);
    fs::remove_all(work);
    bool hit = false;
    const Exit e = run_child("build " + input() + " -o " + store + kArgs, {}, SIGINT, reached, &hit);
    if (!hit || (e.exited && e.status == 0)) continue;  // finished before that moment: nothing to check
    ++stopped;
    EXPECT_TRUE(e.exited) << "SIGINT killed the build instead of stopping it (" << name << ")";
    EXPECT_EQ(e.status, 128 + SIGINT) << name << ": " << e.err;
    EXPECT_NE(e.err.find("interrupted"), std::string::npos) << e.err;
    EXPECT_NE(e.err.find("--resume"), std::string::npos) << "the message says how to go on: " << e.err;
    EXPECT_FALSE(fs::exists(store)) << "an interrupted build left a store (" << name << ")";
    EXPECT_THROW(Store s(store), InputError);
    EXPECT_EQ(partial_files(work), std::vector<std::string>{}) << "half-written files left (" << name << ")";
    ASSERT_EQ(run("build " + input() + " -o " + store + kArgs + " --resume"), 0) << name;
    EXPECT_TRUE(files_of(store) == expected) << "the resumed store differs from the uninterrupted one (" << name << ")";
    EXPECT_EQ(run("verify " + store + " --quiet"), 0) << name;
  }
  std::cout << stopped << " of " << moments.size() << " builds were stopped mid-way\n";
  EXPECT_GE(stopped, 2);
}

TEST(BuildFaults, AFullDiskIsAClearErrorAndResumeFinishesIdentically) {
  const auto& expected = reference();
  std::uint64_t largest = 0, total = 0;
  for (const auto& [name, bytes] : expected) largest = std::max<std::uint64_t>(largest, bytes.size()), total += bytes.size();
  // Files may grow to a third of the largest store file: the build cannot finish, wherever it fails.
  const rlim_t limit = rlim_t(largest / 3);
  const std::string store = tmp("full.store"), work = store + ".building";
  fs::remove_all(store);
  fs::remove_all(work);
  const Exit e = run_child("build " + input() + " -o " + store + kArgs, [&] {
    std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit then fails with EFBIG instead of killing
    const rlimit r{limit, limit};
    setrlimit(RLIMIT_FSIZE, &r);
  }, 0, {});
  ASSERT_TRUE(e.exited) << "killed by signal " << e.status;
  EXPECT_EQ(e.status, 1) << e.err;
  EXPECT_NE(e.err.find("File too large"), std::string::npos) << "the system's reason is given: " << e.err;
  EXPECT_NE(e.err.find(work), std::string::npos) << "the file that could not be written is named: " << e.err;
  EXPECT_FALSE(fs::exists(store));
  EXPECT_THROW(Store s(store), InputError);
  EXPECT_EQ(partial_files(work), std::vector<std::string>{});
  ASSERT_EQ(run("build " + input() + " -o " + store + kArgs + " --resume"), 0);
  EXPECT_TRUE(files_of(store) == expected) << "the store built after the full disk differs";
  std::cout << "file size limit " << limit << " bytes (largest store file " << largest << ", store " << total
            << " bytes): " << e.err;
}

// An input that shrinks or goes away between the builder's passes (scan, count, distribute each read it).
void expect_changed_input_is_an_error(const std::string& phase_to_hit, const std::function<void(const std::string&)>& fault,
                                      const std::string& expected_words) {
  const std::string copy = tmp("changing_" + phase_to_hit + ".xyz"), store = tmp("changing_" + phase_to_hit + ".store");
  fs::copy_file(input(), copy, fs::copy_options::overwrite_existing);
  fs::remove_all(store);
  fs::remove_all(store + ".building");
  BuildOptions o;
  o.inputs = {copy};
  o.output = store;
  o.memory_bytes = 16ull << 20;
  o.threads = 2;
  o.epsilon = 2e-3;
  BuildProgress p;
  bool done = false;
  p.update = [&](const std::string& phase, std::uint64_t, std::uint64_t) {
    if (phase == phase_to_hit && !done) done = true, fault(copy);
  };
  try {
    build_store(o, p);
    ADD_FAILURE() << "a build whose input changed during the " << phase_to_hit << " pass succeeded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), copy) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected_words), std::string::npos) << e.what();
  }
  EXPECT_TRUE(done);
  EXPECT_FALSE(fs::exists(store));
  EXPECT_THROW(Store s(store), InputError);
  // Restored, the same build (resumed: nothing of the changed input was kept) makes the reference store.
  fs::copy_file(input(), copy, fs::copy_options::overwrite_existing);
  o.resume = true;
  build_store(o, {});
  EXPECT_TRUE(files_of(store) == reference()) << "after the input was restored";
}

TEST(BuildFaults, AnInputCutShortWhileDistributingIsAnError) {
  expect_changed_input_is_an_error("distribute", [](const std::string& path) {
    // Cut at a line's end, as a rewrite in progress leaves it, and past what the reader has buffered by
    // its first batch (a cut inside a line it then reads is the reader's own "expected 6 numbers" error).
    const std::string text = test::slurp(path);
    fs::resize_file(path, text.rfind('\n', text.size() * 3 / 4) + 1);
  }, "changed or became unreadable during the build");
}

TEST(BuildFaults, AnInputDeletedAfterTheScanIsAnError) {
  expect_changed_input_is_an_error("count", [](const std::string& path) { fs::remove(path); }, "");
}

TEST(BuildFaults, AnInputGrownAfterTheScanIsAnError) {
  expect_changed_input_is_an_error("count", [](const std::string& path) {
    std::ofstream(path, std::ios::app) << "0.5 0.5 0.5 0 0 1\n";  // a well-formed sample more
  }, "changed or became unreadable during the build");
}

}  // namespace
}  // namespace ps
