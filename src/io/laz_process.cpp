// The LAZ decoder helper as a child process: posix_spawn with stdout and stderr on pipes, read with
// read(2) (retrying EINTR), reaped with waitpid in every path (a destructor during an exception included).
#include "io/laz_process.h"

#include "io/input_error.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

extern char** environ;

namespace ps::detail {
namespace {

#ifndef PHONGSPLAT_LAZ_HELPER
#define PHONGSPLAT_LAZ_HELPER ""
#endif

constexpr const char* kInstall =
    "Node.js and the LAZ helper's packages (as root: apt install nodejs npm, then npm ci in tools/laz; "
    "tools/setup.sh does both)";

std::string helper_path() {
  if (const char* env = std::getenv("PHONGSPLAT_LAZ_HELPER"); env && *env) return env;
  return PHONGSPLAT_LAZ_HELPER;
}

// The first of $PHONGSPLAT_NODE, node, nodejs that names an executable (PATH searched).
std::string node_path() {
  if (const char* env = std::getenv("PHONGSPLAT_NODE"); env && *env) return env;
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (const char* name : {"node", "nodejs"}) {
    std::size_t at = 0;
    while (at <= dirs.size()) {
      const std::size_t end = std::min(dirs.find(':', at), dirs.size());
      const std::string candidate = (end > at ? dirs.substr(at, end - at) : std::string(".")) + "/" + name;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
      at = end + 1;
    }
  }
  return {};
}

std::string read_all(int fd) {
  std::string text;
  char buf[4096];
  for (;;) {
    const ssize_t got = ::read(fd, buf, sizeof buf);
    if (got > 0) {
      text.append(buf, std::size_t(got));
      if (text.size() > 65536) break;  // the helper writes one line; never more than this is kept
    } else if (got == 0 || errno != EINTR) {
      break;
    }
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

}  // namespace

LazProcess::LazProcess(const std::string& path, Select select, std::uint64_t a, std::uint64_t b) : path_(path) {
  const std::string node = node_path();
  const std::string helper = helper_path();
  if (node.empty()) throw InputError(path, 0, 0, std::string("LAZ input needs ") + kInstall + ": no node on PATH");
  std::error_code ec;
  if (helper.empty() || !std::filesystem::exists(helper, ec) ||
      !std::filesystem::exists(std::filesystem::path(helper).parent_path() / "node_modules" / "laz-perf", ec))
    throw InputError(path, 0, 0, std::string("LAZ input needs ") + kInstall + ": no helper with its packages at '" +
                                     helper + "' (PHONGSPLAT_LAZ_HELPER overrides)");
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw InputError(path, 0, 0, std::string("a pipe: ") + std::strerror(errno));
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]), ::close(out[1]);
    throw InputError(path, 0, 0, std::string("a pipe: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err[1], 2);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setpgroup(&attr, 0);  // its own group: a terminal's Ctrl-C goes to phongsplat only
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  std::vector<std::string> args = {node, helper, path};
  if (select == Select::pick) args.push_back("--pick");
  args.push_back(std::to_string(a));
  args.push_back(std::to_string(b));
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  const int rc = ::posix_spawn(&pid_, node.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(out[1]);
  ::close(err[1]);
  out_fd_ = out[0];
  err_fd_ = err[0];
  if (rc != 0) {
    pid_ = -1;
    ::close(out_fd_), ::close(err_fd_);
    out_fd_ = err_fd_ = -1;
    throw InputError(path, 0, 0, std::string("LAZ input needs ") + kInstall + ": cannot start '" + node +
                                     "': " + std::strerror(rc));
  }
}

LazProcess::~LazProcess() {
  if (pid_ > 0 && !finished_) ::kill(pid_, SIGKILL);
  if (out_fd_ >= 0) ::close(out_fd_);
  if (err_fd_ >= 0) ::close(err_fd_);
  if (pid_ > 0 && !finished_) {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
}

bool LazProcess::read(char* out, std::size_t n) {
  std::size_t have = 0;
  while (have < n && !finished_) {
    const ssize_t got = ::read(out_fd_, out + have, n - have);
    if (got > 0) {
      have += std::size_t(got);
    } else if (got == 0) {
      finish();  // throws unless the helper exited 0
    } else if (errno != EINTR) {
      throw InputError(path_, 0, 0, std::string("the LAZ helper's records (read: ") + std::strerror(errno) + ")");
    }
  }
  if (have == n) return true;
  if (have != 0)
    throw InputError(path_, 0, 0, "whole LAS records from the LAZ helper (it stopped inside one)");
  return false;
}

void LazProcess::finish() {
  const std::string message = read_all(err_fd_);
  ::close(out_fd_), ::close(err_fd_);
  out_fd_ = err_fd_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  finished_ = true;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  // "laz-decode: FILE: chunk N (byte offset X): what was expected": keep the offset, drop the prefix.
  std::uint64_t offset = 0;
  std::string what = message;
  if (const std::size_t at = message.find("(byte offset "); at != std::string::npos)
    offset = std::strtoull(message.c_str() + at + 13, nullptr, 10);
  if (const std::size_t at = what.find(path_ + ": "); at != std::string::npos) what = what.substr(at + path_.size() + 2);
  if (what.empty())
    what = WIFSIGNALED(status) ? "the LAZ helper was killed by signal " + std::to_string(WTERMSIG(status))
                               : "the LAZ helper failed (exit " + std::to_string(WEXITSTATUS(status)) + ")";
  throw InputError(path_, offset, 0, "LAZ that decodes: " + what);
}

}  // namespace ps::detail
