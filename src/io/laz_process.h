// Internal to src/io: the LAZ decoder helper (tools/laz/laz-decode.js, laz-perf on Node.js). The LAS
// reader keeps its own header parsing and validation; the helper only turns compressed chunks into
// uncompressed LAS point records (its protocol is at the top of laz-decode.js).
//
// Helpers run as servers (`--serve`): Node.js and its WebAssembly decoder take about 0.3 s to start on a
// small machine, longer than decoding a typical tile, so a process keeps the helpers it started in a
// pool and hands one to each request. A request holds its helper until its answer has been read to the
// end, then gives it back; a request dropped halfway kills its helper (the unread answer would be
// decoded for nothing) and reaps it. Idle helpers wait on their stdin and end when it closes: at this
// process's exit, normal or not.
//
// Where things are found: the helper at $PHONGSPLAT_LAZ_HELPER, else the tools/laz/laz-decode.js of the
// source tree this binary was built from; Node.js as $PHONGSPLAT_NODE, else `node` or `nodejs` on PATH.
// Without them, a LAZ request is an InputError that says what to install.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace ps::detail {

struct LazHelper;  // one running helper process (laz_process.cpp)

class LazProcess {
 public:
  /// What the helper decodes: the records of points [a, a + b) (range), or of points i * a for i < b
  /// (pick).
  enum class Select { range, pick };
  /// Sends the request for `path` to an idle helper, or a new one (in its own process group, so a
  /// Ctrl-C meant for phongsplat reaches it only through this object). Throws InputError naming `path`
  /// when Node.js or the helper cannot be found or started.
  LazProcess(const std::string& path, Select select, std::uint64_t a, std::uint64_t b);
  /// Gives the helper back when the answer was read to its end; otherwise kills and reaps it.
  ~LazProcess();
  LazProcess(const LazProcess&) = delete;
  LazProcess& operator=(const LazProcess&) = delete;

  /// Reads exactly `n` bytes of records into `out`. Returns false at the end of the records when none
  /// of the `n` came; throws InputError with the helper's message (file, chunk, byte offset) when it
  /// failed, when it died, or when the records stop inside the `n` bytes.
  bool read(char* out, std::size_t n);

 private:
  friend void laz_decode_into(const std::string&, const std::string&, std::uint64_t, std::uint64_t, std::uint64_t);
  LazProcess(const std::string& path, const std::string& request);  // one JSON line of laz-decode.js
  bool next_frame();  // reads the next frame header: true for records, false at the end of the answer

  std::string path_;
  std::unique_ptr<LazHelper> helper_;
  std::uint32_t frame_left_ = 0;  // bytes of the current record frame not read yet
  bool ended_ = false;            // the answer's last frame was read: the helper can serve again
};

/// Decodes points [first, first + count) of the LAZ file `path` into the existing file `out`, their
/// records from byte `at` on (the helper writes them; nothing passes through this process). Several
/// threads may call this at once for disjoint ranges of one file. Throws InputError as LazProcess does.
void laz_decode_into(const std::string& path, const std::string& out, std::uint64_t at, std::uint64_t first,
                     std::uint64_t count);

/// The helpers started and not yet ended (idle in the pool or serving a request). For tests.
std::size_t laz_helpers_alive();
/// Ends the idle helpers (closes their stdin, reaps them). For tests; the pool does it at exit.
void laz_helpers_stop_idle();

}  // namespace ps::detail
