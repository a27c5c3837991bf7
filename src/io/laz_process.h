// Internal to src/io: the LAZ decoder helper (tools/laz/laz-decode.js, laz-perf on Node.js) as a child
// process whose stdout is a pipe of uncompressed LAS point records. The LAS reader keeps its own header
// parsing and validation; the helper only turns compressed chunks into records (its protocol is at the top
// of laz-decode.js).
//
// Where things are found: the helper at $PHONGSPLAT_LAZ_HELPER, else the tools/laz/laz-decode.js of the
// source tree this binary was built from; Node.js as $PHONGSPLAT_NODE, else `node` or `nodejs` on PATH.
// Without them, opening a LAZ file is an InputError that says what to install.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>

namespace ps::detail {

class LazProcess {
 public:
  /// What the helper writes: the records of points [a, a + b) (range), or of points i * a for i < b (pick).
  enum class Select { range, pick };
  /// Spawns the helper for `path` (in its own process group, so a Ctrl-C meant for phongsplat reaches it
  /// only through this object). Throws InputError naming `path` when Node.js or the helper cannot be
  /// found or started.
  LazProcess(const std::string& path, Select select, std::uint64_t a, std::uint64_t b);
  /// Kills the helper if it is still running, and always reaps it.
  ~LazProcess();
  LazProcess(const LazProcess&) = delete;
  LazProcess& operator=(const LazProcess&) = delete;

  /// Reads exactly `n` bytes of records into `out`. Returns false at a clean end of the records (the
  /// helper exited 0 and fewer than `n` bytes came); throws InputError with the helper's message (file,
  /// chunk, byte offset) when it failed, or when the records stop early.
  bool read(char* out, std::size_t n);

 private:
  void finish();  // closes the pipe, reaps the helper, throws InputError unless it exited 0

  std::string path_;
  pid_t pid_ = -1;
  int out_fd_ = -1;  // the helper's stdout
  int err_fd_ = -1;  // the helper's stderr (one line on failure)
  bool finished_ = false;
};

}  // namespace ps::detail
