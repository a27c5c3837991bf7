// Files that are written whole or not at all: every file phongsplat writes (stores, splat PLYs, images,
// statistics, generated inputs) goes through here.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

namespace ps {

/// Bytes go to `path`.partial; commit() flushes them to the device (fsync), renames the file to `path`
/// and syncs its folder, so that after a crash or power loss `path` is absent (or its previous version)
/// or whole, never half-written. Destroyed without commit() (an exception on the way), the partial file
/// is removed. Errors, a full disk included, throw std::runtime_error naming the file and the reason.
/// A `path` that exists and is not a regular file (/dev/null, a pipe) is written in place: it cannot be
/// replaced by a rename, and a reader at its other end sees the bytes as they come.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t bytes);
  void write(const std::string& text) { write(text.data(), text.size()); }
  void commit();
  /// Where the bytes go until commit(): `path`.partial, or `path` itself for a device or pipe.
  const std::string& partial_path() const { return partial_; }

 private:
  [[noreturn]] void fail(const std::string& what);

  std::string path_, partial_;
  std::FILE* file_ = nullptr;
  bool direct_ = false;
};

/// AtomicFile for bytes already in memory.
void write_file_atomic(const std::string& path, const void* data, std::size_t bytes);
/// fsync of one file or folder; throws std::runtime_error with the path when it fails.
void sync_path(const std::string& path);

}  // namespace ps
