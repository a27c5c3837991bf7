// Reading an LOD store (docs/FORMAT.md, "Store"): metadata, hierarchy validated on open, node payloads
// with checksums (one at a time for tools, or through kept-open files for the streaming runtime).
#pragma once

#include "io/json_io.h"
#include "io/store_format.h"
#include "splat/splat.h"

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ps {

/// How Store's constructor treats a structurally damaged hierarchy.
enum class StoreOpen {
  strict,   ///< throw InputError for the first problem (every reader but `verify`)
  collect,  ///< open anyway and list every problem (structural_problems(), damage()): for `phongsplat verify`
};

class Store {
 public:
  /// Opens the store directory: reads meta.json and hierarchy.bin and validates the hierarchy
  /// (docs/FORMAT.md, "Validation on open"). Throws InputError when it is not a complete store (an
  /// interrupted build leaves only <name>.building, which never opens) or when the hierarchy is
  /// structurally damaged: the error names hierarchy.bin, the byte offset of the bad record and its node
  /// key. A node whose payload cannot be where its record says (payload file missing, or offset + size
  /// beyond the file's end) does not fail the open: it is recorded (damage()) and must not be read.
  /// Every payload file is stat'ed once, here.
  /// With StoreOpen::collect, structural problems of the records do not throw (meta.json and the
  /// hierarchy file's own frame still do): they are listed, and lookups (find, cut) over an unsorted
  /// hierarchy may then miss nodes.
  explicit Store(std::string dir, StoreOpen mode = StoreOpen::strict);

  const std::string& dir() const { return dir_; }
  /// meta.json as parsed, for checked reads of its members (docs/FORMAT.md lists them): a member that is
  /// missing or mistyped throws InputError naming meta.json and the key. The open checked only the members
  /// it uses (format, format_version, cube, counts.chunks); a hand-made store may lack the others.
  JsonField meta() const { return JsonField(*meta_, meta_path_); }
  const StoreCube& cube() const { return cube_; }
  /// Size and CRC-32 of occupancy.vdb as meta.json records them (`occupancy` {bytes, crc32}), for whoever
  /// reads that file to check it against (SparseIntGrid::read). Throws InputError naming the member when
  /// meta.json lacks it or holds something else (the open does not need it).
  FileDigest occupancy_digest() const;
  /// Sorted by NodeKey; every node but the level-0 root has its parent; bounds absolute (object space).
  const std::vector<NodeRecord>& nodes() const { return nodes_; }
  /// Index of the node with `key`, or -1.
  long find(const NodeKey& key) const;

  /// Number of payload files: 1 (chunks/top.bin) + the chunk count of meta.json. Every record's `file`
  /// is below it.
  std::uint32_t payload_file_count() const { return payload_files_; }
  /// Path of payload file `file`: 0 = <dir>/chunks/top.bin, c + 1 = <dir>/chunks/<c>.bin.
  std::string payload_path(std::uint32_t file) const;

  /// Why node `node_index` (into nodes()) cannot be read, one line naming file, offset and node; empty
  /// when its payload lies inside an existing file (its checksum is only checked when it is read).
  const std::string& damage(std::size_t node_index) const;
  /// Number of nodes with a non-empty damage().
  std::size_t damaged_nodes() const { return damage_.size(); }
  /// StoreOpen::collect only: every structural problem found, (node index, message naming the node), in
  /// record order; the first of each node is also its damage().
  const std::vector<std::pair<std::size_t, std::string>>& structural_problems() const { return structural_; }

  /// Decodes a node's splats (checksum verified; InputError on a missing file, a short read or a
  /// mismatch). `octants` receives each splat's child octant when given.
  std::vector<Splat> read_splats(const NodeRecord& node, std::vector<std::uint8_t>* octants = nullptr) const;

  /// The cut at depth `level`: the nodes at that level plus the leaves above it (each surface region
  /// once). level < 0 means all leaves (the finest level).
  std::vector<const NodeRecord*> cut(int level) const;
  /// The splats of cut(level), decoded in node order (what `export --level` writes); the cut's largest
  /// node geometric error goes to `geometric_error` when given.
  std::vector<Splat> read_cut(int level, double* geometric_error = nullptr) const;
  int depth() const;  ///< deepest level

 private:
  void validate(const std::string& hierarchy_path, StoreOpen mode);
  void locate_payloads();

  std::string dir_;
  std::string meta_path_;
  std::shared_ptr<const nlohmann::json> meta_;  ///< shared: a copied Store's fields refer to the same document
  StoreCube cube_;
  std::vector<NodeRecord> nodes_;
  std::uint32_t payload_files_ = 1;
  std::map<std::size_t, std::string> damage_;  ///< node index -> why its payload cannot be read
  std::vector<std::pair<std::size_t, std::string>> structural_;
};

/// What reading one node's payload found.
enum class PayloadStatus {
  ok,
  missing_file,       ///< the payload file does not exist or cannot be opened (or `file` is out of range)
  short_read,         ///< the file ends before offset + 32 * splat_count, or a read failed
  checksum_mismatch,  ///< the bytes were read but their CRC-32 differs from the record's
};

/// One line for a failed read: "<path>: node L3-1-2-3, offset 4096, 320 bytes: <what was wrong>".
std::string describe(PayloadStatus status, const NodeRecord& node, const std::string& path);

/// The payload files of a store, each opened on first use (O_RDONLY | O_CLOEXEC) and kept open until
/// destruction; a file that failed to open is not tried again. Thread-safe: opening is serialized by a
/// mutex, reads use ::pread on the shared descriptors, so any number of threads may read at once.
/// Keeps a reference to `store`, which must outlive it.
class PayloadFiles {
 public:
  explicit PayloadFiles(const Store& store);
  ~PayloadFiles();
  PayloadFiles(const PayloadFiles&) = delete;
  PayloadFiles& operator=(const PayloadFiles&) = delete;

  /// Reads the node's 32 * splat_count payload bytes into `out` (room for that many bytes, owned by the
  /// caller) and verifies their CRC-32. `out` holds garbage unless the result is ok. A node with no
  /// splats reads nothing (ok when its checksum is that of no bytes, 0).
  PayloadStatus read(const NodeRecord& node, std::uint8_t* out) const;
  const Store& store() const { return store_; }

 private:
  int descriptor(std::uint32_t file) const;  ///< -1 when missing

  const Store& store_;
  mutable std::mutex open_mutex_;
  std::unique_ptr<std::atomic<int>[]> fds_;  ///< per file: kUnopened, -1 (missing) or the descriptor
};

}  // namespace ps
