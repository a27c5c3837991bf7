// Reading an LOD store (docs/FORMAT.md, "Store"): metadata, the hierarchy validated on open (a damaged
// node is reported, never followed), node payloads with CRC-32 checks through pread on kept-open files.
#include "io/store_reader.h"

#include "io/input_error.h"
#include "io/json_io.h"
#include "splat/compact_splat.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

namespace ps {
namespace {

constexpr int kUnopened = -2;

std::uint64_t payload_bytes(const NodeRecord& node) {
  return std::uint64_t(node.splat_count) * kCompactSplatBytes;
}

// "<path>: node L3-1-2-3, offset 4096, 320 bytes: " + what.
std::string payload_message(const NodeRecord& node, const std::string& path, const std::string& what) {
  return path + ": node " + node.key.name() + ", offset " + std::to_string(node.offset) + ", " +
         std::to_string(payload_bytes(node)) + " bytes: " + what;
}

// Reads the node's payload from `fd` into `out` and checks its CRC-32.
PayloadStatus read_payload(int fd, const NodeRecord& node, std::uint8_t* out) {
  const std::uint64_t bytes = payload_bytes(node);
  if (node.offset > std::uint64_t(std::numeric_limits<off_t>::max()) - bytes) return PayloadStatus::short_read;
  std::uint64_t done = 0;
  while (done < bytes) {
    const ssize_t got = ::pread(fd, out + done, std::size_t(bytes - done), off_t(node.offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return PayloadStatus::short_read;
    done += std::uint64_t(got);
  }
  return crc32(out, std::size_t(bytes)) == node.checksum ? PayloadStatus::ok : PayloadStatus::checksum_mismatch;
}

// What went wrong, for messages.
std::string problem(PayloadStatus status) {
  switch (status) {
    case PayloadStatus::ok:
      return "read, CRC-32 verified";
    case PayloadStatus::missing_file:
      return "the payload file is missing or cannot be opened";
    case PayloadStatus::short_read:
      return "the file ends before the payload does (or a read failed)";
    case PayloadStatus::checksum_mismatch:
      return "the CRC-32 of the bytes differs from the one recorded (payload corrupt)";
  }
  return "unknown payload status";
}

bool finite_non_negative(float v) {
  return std::isfinite(v) && v >= 0.0f;
}

}  // namespace

Store::Store(std::string dir, StoreOpen mode) : dir_(std::move(dir)), meta_path_(dir_ + "/meta.json") {
  if (!std::filesystem::exists(meta_path_))
    throw InputError(dir_, 0, 0, "a phongsplat store directory with meta.json (built by `phongsplat build`)");
  meta_ = std::make_shared<const nlohmann::json>(read_json_file(meta_path_));
  const JsonField meta = this->meta();
  if (meta["format"].string() != "phongsplat-store") meta["format"].fail("\"phongsplat-store\"");
  if (meta["format_version"].whole(0, std::numeric_limits<std::uint32_t>::max()) != kStoreFormatVersion)
    meta["format_version"].fail(std::to_string(kStoreFormatVersion) + " (the store format this phongsplat reads)");
  const JsonField cube = meta["cube"];
  const std::vector<double> origin = cube["origin"].numbers(3);
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(origin[std::size_t(i)])) cube["origin"][std::size_t(i)].fail("a finite number");
    cube_.origin[i] = origin[std::size_t(i)];
  }
  cube_.size = cube["size"].number();
  if (!(cube_.size > 0.0) || !std::isfinite(cube_.size)) cube["size"].fail("a finite number > 0");
  // The number of chunk payload files chunks/0.bin .. chunks/<c-1>.bin; 1 + c files must fit a u32.
  payload_files_ = std::uint32_t(meta["counts"]["chunks"].whole(0, std::numeric_limits<std::uint32_t>::max() - 1)) + 1;
  const std::string hierarchy_path = dir_ + "/hierarchy.bin";
  nodes_ = read_hierarchy(hierarchy_path, cube_);
  // Every chunk file holds at least one node: a larger count is damage, and would size per-file tables.
  if (payload_files_ - 1 > nodes_.size())
    meta["counts"]["chunks"].fail("at most the hierarchy's " + std::to_string(nodes_.size()) +
                                  " nodes (every chunk file holds one)");
  validate(hierarchy_path, mode);
  locate_payloads();
}

FileDigest Store::occupancy_digest() const {
  const JsonField occupancy = meta()["occupancy"];
  FileDigest d;
  d.bytes = occupancy["bytes"].whole(0, std::numeric_limits<std::uint64_t>::max());
  d.crc32 = std::uint32_t(occupancy["crc32"].whole(0, std::numeric_limits<std::uint32_t>::max()));
  return d;
}

void Store::validate(const std::string& path, StoreOpen mode) {
  auto fail = [&](std::size_t i, const std::string& expected) {
    const InputError e(path, kHierarchyHeaderBytes + i * kNodeRecordBytes, 0,
                       "node " + nodes_[i].key.name() + ": " + expected + " (the hierarchy is damaged)");
    if (mode == StoreOpen::strict) throw e;
    structural_.emplace_back(i, e.what());
    damage_.emplace(i, e.what());  // keeps the node's first problem
  };
  for (std::size_t i = 1; i < nodes_.size(); ++i)
    if (!(nodes_[i - 1].key < nodes_[i].key))
      fail(i, "a key after " + nodes_[i - 1].key.name() + " in strictly increasing (level, Morton) order");
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const NodeRecord& n = nodes_[i];
    if (n.key.level > 0 && find(n.key.parent()) < 0)
      fail(i, "a record for its parent " + n.key.parent().name() + " (only the level-0 root has none)");
    for (int o = 0; o < 8; ++o) {
      const bool bit = n.child_mask >> o & 1;
      const bool present = find(n.key.child(o)) >= 0;
      if (bit && !present)
        fail(i, "a record for child " + n.key.child(o).name() + " (child_mask bit " + std::to_string(o) + " is set)");
      if (!bit && present)
        fail(i, "child_mask bit " + std::to_string(o) + " set (child " + n.key.child(o).name() + " has a record)");
    }
    if (!finite_non_negative(n.geometric_error))
      fail(i, "a finite geometric error >= 0 (found " + std::to_string(n.geometric_error) + ")");
    if (!finite_non_negative(n.spacing)) fail(i, "a finite spacing >= 0 (found " + std::to_string(n.spacing) + ")");
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(n.bounds.min[k]) || !std::isfinite(n.bounds.max[k]) || n.bounds.min[k] > n.bounds.max[k])
        fail(i, "finite bounds with min <= max on every axis (axis " + std::to_string(k) + ": " +
                    std::to_string(n.bounds.min[k]) + " .. " + std::to_string(n.bounds.max[k]) + ")");
    std::uint64_t sum = 0;
    for (std::uint32_t c : n.octant_count) sum += c;
    if (sum != n.splat_count)
      fail(i, "octant counts summing to the splat count " + std::to_string(n.splat_count) + " (they sum to " +
                  std::to_string(sum) + ")");
    for (int o = 0; o < 8; ++o)
      if (!n.is_leaf() && !(n.child_mask >> o & 1) && n.octant_count[std::size_t(o)] != 0)
        fail(i, "no splats in octant " + std::to_string(o) + ", which has no child (found " +
                    std::to_string(n.octant_count[std::size_t(o)]) + ")");
    if (n.file >= payload_files_)
      fail(i, "a payload file index below " + std::to_string(payload_files_) + " (1 + the chunks of meta.json; found " +
                  std::to_string(n.file) + ")");
  }
}

void Store::locate_payloads() {
  constexpr std::uint64_t kMissing = std::numeric_limits<std::uint64_t>::max();
  // Only the files some record points into: counts.chunks is read from meta.json, the work stays bounded
  // by the records.
  std::map<std::uint32_t, std::uint64_t> sizes;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const NodeRecord& n = nodes_[i];
    const std::uint64_t bytes = payload_bytes(n);
    if (bytes == 0 || damage_.count(i)) continue;  // nothing to read, or already damaged (StoreOpen::collect)
    auto [at, added] = sizes.try_emplace(n.file, kMissing);
    if (added) {
      std::error_code ec;
      const std::uint64_t size = std::filesystem::file_size(payload_path(n.file), ec);
      at->second = ec ? kMissing : size;
    }
    const std::uint64_t size = at->second;
    if (size == kMissing)
      damage_[i] = payload_message(n, payload_path(n.file), "the payload file is missing");
    else if (n.offset > size || bytes > size - n.offset)
      damage_[i] = payload_message(n, payload_path(n.file),
                                   "the payload runs past the end of the file (" + std::to_string(size) + " bytes)");
  }
}

const std::string& Store::damage(std::size_t node_index) const {
  static const std::string none;
  const auto it = damage_.find(node_index);
  return it == damage_.end() ? none : it->second;
}

long Store::find(const NodeKey& key) const {
  const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), key,
                                   [](const NodeRecord& r, const NodeKey& k) { return r.key < k; });
  return it != nodes_.end() && it->key == key ? long(it - nodes_.begin()) : -1;
}

std::string Store::payload_path(std::uint32_t file) const {
  return dir_ + "/chunks/" + (file == 0 ? std::string("top") : std::to_string(file - 1)) + ".bin";
}

std::vector<Splat> Store::read_splats(const NodeRecord& node, std::vector<std::uint8_t>* octants) const {
  const std::string path = payload_path(node.file);
  const std::uint64_t size = payload_bytes(node);
  std::vector<std::uint8_t> bytes;
  PayloadStatus status = PayloadStatus::ok;
  if (size > 0) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    if (fd < 0) {
      status = PayloadStatus::missing_file;
    } else if (::fstat(fd, &st) != 0 || node.offset > std::uint64_t(st.st_size) ||
               size > std::uint64_t(st.st_size) - node.offset) {
      status = PayloadStatus::short_read;  // checked before allocating: the count is the record's word
    } else {
      bytes.resize(std::size_t(size));
      status = read_payload(fd, node, bytes.data());
    }
    if (fd >= 0) ::close(fd);
  } else if (node.checksum != crc32(nullptr, 0)) {
    status = PayloadStatus::checksum_mismatch;
  }
  if (status != PayloadStatus::ok)
    throw InputError(path, node.offset, 0,
                     "the " + std::to_string(size) + " payload bytes of node " + node.key.name() +
                         " with the CRC-32 recorded for them; " + problem(status));
  const Bounds box = cube_.box(node.key);
  const NodeFrame frame{box.min, box.max};
  std::vector<Splat> out(node.splat_count);
  if (octants) octants->resize(node.splat_count);
  for (std::size_t i = 0; i < out.size(); ++i) {
    CompactSplat c;
    std::copy_n(bytes.data() + i * sizeof c.bytes, sizeof c.bytes, c.bytes);
    std::uint8_t oct = 0;
    out[i] = decode_splat(c, frame, &oct);
    if (octants) (*octants)[i] = oct;
  }
  return out;
}

int Store::depth() const {
  int d = 0;
  for (const NodeRecord& n : nodes_) d = std::max(d, int(n.key.level));
  return d;
}

std::vector<const NodeRecord*> Store::cut(int level) const {
  std::vector<const NodeRecord*> out;
  for (const NodeRecord& n : nodes_)
    if (level < 0 ? n.is_leaf() : (n.key.level == level || (n.is_leaf() && n.key.level < level))) out.push_back(&n);
  return out;
}

std::vector<Splat> Store::read_cut(int level, double* geometric_error) const {
  std::vector<Splat> out;
  double error = 0.0;
  for (const NodeRecord* n : cut(level)) {
    const std::vector<Splat> s = read_splats(*n);
    out.insert(out.end(), s.begin(), s.end());
    error = std::max(error, double(n->geometric_error));
  }
  if (geometric_error) *geometric_error = error;
  return out;
}

std::string describe(PayloadStatus status, const NodeRecord& node, const std::string& path) {
  return payload_message(node, path, problem(status));
}

PayloadFiles::PayloadFiles(const Store& store) : store_(store), fds_(new std::atomic<int>[store.payload_file_count()]) {
  for (std::uint32_t f = 0; f < store.payload_file_count(); ++f) fds_[f].store(kUnopened, std::memory_order_relaxed);
}

PayloadFiles::~PayloadFiles() {
  for (std::uint32_t f = 0; f < store_.payload_file_count(); ++f) {
    const int fd = fds_[f].load(std::memory_order_relaxed);
    if (fd >= 0) ::close(fd);
  }
}

int PayloadFiles::descriptor(std::uint32_t file) const {
  if (file >= store_.payload_file_count()) return -1;
  int fd = fds_[file].load(std::memory_order_acquire);
  if (fd != kUnopened) return fd;
  std::lock_guard<std::mutex> lock(open_mutex_);
  fd = fds_[file].load(std::memory_order_relaxed);
  if (fd == kUnopened) {
    fd = ::open(store_.payload_path(file).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) fd = -1;
    fds_[file].store(fd, std::memory_order_release);
  }
  return fd;
}

PayloadStatus PayloadFiles::read(const NodeRecord& node, std::uint8_t* out) const {
  if (node.splat_count == 0)
    return node.checksum == crc32(nullptr, 0) ? PayloadStatus::ok : PayloadStatus::checksum_mismatch;
  const int fd = descriptor(node.file);
  return fd < 0 ? PayloadStatus::missing_file : read_payload(fd, node, out);
}

}  // namespace ps
