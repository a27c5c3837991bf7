// The LAZ decoder helpers: servers started with posix_spawn (stdin a socket, so a request to a helper that
// died is EPIPE, never SIGPIPE; stdout a pipe of frames; stderr shared with phongsplat, where Node.js
// reports its own crashes), kept in a pool, and reaped with waitpid in every path.
#include "io/laz_process.h"

#include "io/input_error.h"
#include "io/little_endian.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

extern char** environ;

namespace ps::detail {

struct LazHelper {
  pid_t pid = -1;
  int in_fd = -1;   // requests (our end of the helper's stdin socket)
  int out_fd = -1;  // frames (the helper's stdout pipe)
};

namespace {

#ifndef PHONGSPLAT_LAZ_HELPER
#define PHONGSPLAT_LAZ_HELPER ""
#endif

constexpr const char* kInstall =
    "Node.js and the LAZ helper's packages (as root: apt install nodejs npm, then npm ci in tools/laz; "
    "tools/setup.sh does both)";

// Frame kinds (laz-decode.js): records, the end of a good answer, the end of a failed one.
constexpr std::uint32_t kRecords = 0, kEnd = 1, kFailed = 2;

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

void reap(pid_t pid, int* status = nullptr) {
  int s = 0;
  while (::waitpid(pid, &s, 0) < 0 && errno == EINTR) {
  }
  if (status) *status = s;
}

std::atomic<std::size_t> g_alive{0};

// Ends a helper: closing its stdin ends its loop (kill: at once, for one busy with an answer nobody reads).
void end_helper(std::unique_ptr<LazHelper> h, bool kill, int* status = nullptr) {
  if (!h || h->pid <= 0) return;
  if (kill) ::kill(h->pid, SIGKILL);
  if (h->in_fd >= 0) ::close(h->in_fd);
  if (h->out_fd >= 0) ::close(h->out_fd);
  reap(h->pid, status);
  g_alive.fetch_sub(1);
}

std::unique_ptr<LazHelper> spawn_helper(const std::string& path) {
  const std::string node = node_path();
  const std::string helper = helper_path();
  if (node.empty()) throw InputError(path, 0, 0, std::string("LAZ input needs ") + kInstall + ": no node on PATH");
  std::error_code ec;
  if (helper.empty() || !std::filesystem::exists(helper, ec) ||
      !std::filesystem::exists(std::filesystem::path(helper).parent_path() / "node_modules" / "laz-perf", ec))
    throw InputError(path, 0, 0, std::string("LAZ input needs ") + kInstall + ": no helper with its packages at '" +
                                     helper + "' (PHONGSPLAT_LAZ_HELPER overrides)");
  int in[2], out[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in) != 0)
    throw InputError(path, 0, 0, std::string("a socket for the LAZ helper: ") + std::strerror(errno));
  if (::pipe2(out, O_CLOEXEC) != 0) {
    ::close(in[0]), ::close(in[1]);
    throw InputError(path, 0, 0, std::string("a pipe for the LAZ helper: ") + std::strerror(errno));
  }
  ::fcntl(out[0], F_SETPIPE_SZ, 1 << 20);  // room to decode ahead while the reader works (best effort)
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in[1], 0);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setpgroup(&attr, 0);  // its own group: a terminal's Ctrl-C goes to phongsplat only
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::vector<std::string> args = {node, helper, "--serve"};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  auto h = std::make_unique<LazHelper>();
  // phongsplat's environment, less NODE_EXTRA_CA_CERTS: the helper opens no connection, and Node.js
  // loads those certificates at startup (0.17 s of its 0.25 s here).
  std::vector<char*> env;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "NODE_EXTRA_CA_CERTS=", 20) != 0) env.push_back(*e);
  env.push_back(nullptr);
  const int rc = ::posix_spawn(&h->pid, node.c_str(), &actions, &attr, argv.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(in[1]);
  ::close(out[1]);
  h->in_fd = in[0];
  h->out_fd = out[0];
  if (rc != 0) {
    ::close(h->in_fd), ::close(h->out_fd);
    throw InputError(path, 0, 0, std::string("LAZ input needs ") + kInstall + ": cannot start '" + node +
                                     "': " + std::strerror(rc));
  }
  g_alive.fetch_add(1);
  return h;
}

// Idle helpers, at most one per hardware thread (each a Node.js process of some 50 MB).
class Pool {
 public:
  ~Pool() { stop_idle(); }
  std::unique_ptr<LazHelper> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (idle_.empty()) return nullptr;
    auto h = std::move(idle_.back());
    idle_.pop_back();
    return h;
  }
  void give_back(std::unique_ptr<LazHelper> h) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (idle_.size() < std::max(2u, std::thread::hardware_concurrency())) {
        idle_.push_back(std::move(h));
        return;
      }
    }
    end_helper(std::move(h), false);
  }
  void stop_idle() {
    std::vector<std::unique_ptr<LazHelper>> all;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      all.swap(idle_);
    }
    for (auto& h : all) end_helper(std::move(h), false);
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<LazHelper>> idle_;
};

Pool& pool() {
  static Pool p;
  return p;
}

bool send_all(int fd, const std::string& line) {
  std::size_t sent = 0;
  while (sent < line.size()) {
    const ssize_t n = ::send(fd, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n > 0) sent += std::size_t(n);
    else if (n < 0 && errno == EINTR) continue;
    else return false;
  }
  return true;
}

// Up to `n` bytes; fewer only at the end of the pipe.
std::size_t read_full(int fd, char* out, std::size_t n) {
  std::size_t have = 0;
  while (have < n) {
    const ssize_t got = ::read(fd, out + have, n - have);
    if (got > 0) have += std::size_t(got);
    else if (got == 0 || errno != EINTR) break;
  }
  return have;
}

// One request line (laz-decode.js's protocol): points [a, a + b), or a pick of b points a apart.
nlohmann::json request(const std::string& path, bool pick, std::uint64_t a, std::uint64_t b) {
  nlohmann::json j;
  j["file"] = path;
  if (pick) {
    j["pick"] = {a, b};
  } else {
    j["first"] = a;
    j["count"] = b;
  }
  return j;
}

}  // namespace

LazProcess::LazProcess(const std::string& path, Select select, std::uint64_t a, std::uint64_t b)
    : LazProcess(path, request(path, select == Select::pick, a, b).dump() + "\n") {}

LazProcess::LazProcess(const std::string& path, const std::string& request) : path_(path) {
  // An idle helper may have died (killed from outside): its socket then refuses the request, and a new
  // helper takes it.
  for (int attempt = 0; attempt < 2 && !helper_; ++attempt) {
    std::unique_ptr<LazHelper> h = attempt == 0 ? pool().take() : nullptr;
    if (!h) h = spawn_helper(path);
    if (send_all(h->in_fd, request)) helper_ = std::move(h);
    else end_helper(std::move(h), true);
  }
  if (!helper_) throw InputError(path, 0, 0, "a LAZ helper that takes requests (a new one refused too)");
}

LazProcess::~LazProcess() {
  if (!helper_) return;
  if (ended_) pool().give_back(std::move(helper_));
  else end_helper(std::move(helper_), true);
}

bool LazProcess::read(char* out, std::size_t n) {
  std::size_t have = 0;
  while (have < n) {
    if (frame_left_ == 0) {
      if (ended_ || !next_frame()) break;
      continue;
    }
    const std::size_t want = std::min<std::size_t>(n - have, frame_left_);
    const std::size_t got = read_full(helper_->out_fd, out + have, want);
    have += got;
    frame_left_ -= std::uint32_t(got);
    if (got < want) next_frame();  // the pipe ended inside a frame: throws what became of the helper
  }
  if (have == n) return true;
  if (have != 0)
    throw InputError(path_, 0, 0, "whole LAS records from the LAZ helper (it stopped inside one)");
  return false;
}

bool LazProcess::next_frame() {
  char header[8];
  const std::size_t got = frame_left_ == 0 ? read_full(helper_->out_fd, header, 8) : 0;
  if (got < 8) {  // the helper ended without finishing its answer
    int status = 0;
    end_helper(std::move(helper_), false, &status);
    const std::string how = WIFSIGNALED(status) ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                                : "exited with status " + std::to_string(WEXITSTATUS(status));
    throw InputError(path_, 0, 0, "LAZ records from the helper, which " + how + " before finishing its answer");
  }
  const std::uint32_t kind = load_le<std::uint32_t>(header), length = load_le<std::uint32_t>(header + 4);
  if (kind == kRecords) {
    frame_left_ = length;
    return true;
  }
  if (kind == kEnd && length == 0) {
    ended_ = true;
    return false;
  }
  std::string body(kind == kFailed ? std::min<std::uint32_t>(length, 1u << 16) : 0, '\0');
  if (kind != kFailed || length != body.size() || body.empty() || read_full(helper_->out_fd, body.data(), body.size()) != body.size())
    throw InputError(path_, 0, 0, "the LAZ helper's frames (kind " + std::to_string(kind) + ", " +
                                      std::to_string(length) + " bytes: not its protocol)");
  ended_ = true;  // the helper serves again after a failed request
  // "laz-decode: FILE: chunk N (byte offset X): what was expected", then the exit code byte: keep the
  // offset, drop the prefix.
  body.pop_back();
  std::uint64_t offset = 0;
  std::string what = body;
  if (const std::size_t at = body.find("(byte offset "); at != std::string::npos)
    offset = std::strtoull(body.c_str() + at + 13, nullptr, 10);
  if (const std::size_t at = what.find(path_ + ": "); at != std::string::npos) what = what.substr(at + path_.size() + 2);
  throw InputError(path_, offset, 0, "LAZ that decodes: " + what);
}

void laz_decode_into(const std::string& path, const std::string& out, std::uint64_t at, std::uint64_t first,
                     std::uint64_t count) {
  nlohmann::json j = request(path, false, first, count);
  j["out"] = out;
  j["at"] = at;
  LazProcess request(path, j.dump() + "\n");
  char none;
  if (request.read(&none, 1))
    throw InputError(path, 0, 0, "the LAZ helper's protocol (records on stdout for a request that writes a file)");
}

std::size_t laz_helpers_alive() { return g_alive.load(); }

void laz_helpers_stop_idle() { pool().stop_idle(); }

}  // namespace ps::detail
