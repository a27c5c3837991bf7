#include "io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace ps {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path_, ec);
  if (fs::is_directory(st)) throw std::runtime_error("cannot write " + path_ + ": it is a directory");
  direct_ = fs::exists(st) && !fs::is_regular_file(st);  // /dev/null, a pipe: written in place, no rename
  partial_ = direct_ ? path_ : path_ + ".partial";
  file_ = std::fopen(partial_.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot create " + partial_ + ": " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (!file_) return;
  std::fclose(file_);
  if (!direct_) std::remove(partial_.c_str());
}

void AtomicFile::fail(const std::string& what) {
  const std::string why = std::strerror(errno);
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!direct_) std::remove(partial_.c_str());
  throw std::runtime_error("cannot " + what + " " + path_ + ": " + why);
}

void AtomicFile::write(const void* data, std::size_t bytes) {
  if (!file_) throw std::logic_error("AtomicFile::write after commit: " + path_);
  if (bytes > 0 && std::fwrite(data, 1, bytes, file_) != bytes) fail("write");
}

void AtomicFile::commit() {
  if (!file_) throw std::logic_error("AtomicFile::commit twice: " + path_);
  if (direct_) {
    const bool ok = std::fflush(file_) == 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok || !closed) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
    return;
  }
  if (std::fflush(file_) != 0 || ::fsync(fileno(file_)) != 0) fail("write");
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0 || std::rename(partial_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(partial_.c_str());
    throw std::runtime_error("cannot write " + path_ + ": " + why);
  }
  const std::string folder = std::filesystem::path(path_).parent_path().string();
  sync_path(folder.empty() ? "." : folder);
}

void write_file_atomic(const std::string& path, const void* data, std::size_t bytes) {
  AtomicFile f(path);
  f.write(data, bytes);
  f.commit();
}

void sync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const std::string why = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot flush " + path + " to disk: " + why);
  }
  ::close(fd);
}

}  // namespace ps
