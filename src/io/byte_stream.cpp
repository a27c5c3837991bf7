// Buffered file access for the readers (see byte_stream.h). Plain C stdio with its own buffering turned
// off, so each refill is one read of up to the buffer size straight into our buffer.
#include "io/byte_stream.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <filesystem>
#include <system_error>

namespace ps::detail {

ByteStream::ByteStream(std::string path, std::size_t buffer_size) : path_(std::move(path)) {
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec)) throw InputError(path_, 0, 0, "cannot open: is a directory");
  file_ = std::fopen(path_.c_str(), "rb");
  if (!file_) {
    const int err = errno;
    throw InputError(path_, 0, 0, std::string("cannot open: ") + std::strerror(err));
  }
  std::setvbuf(file_, nullptr, _IONBF, 0);
  const auto size = std::filesystem::file_size(path_, ec);
  file_size_ = ec ? 0 : std::uint64_t(size);
  // Small files get a buffer of their size (plus room to see the end), large ones `buffer_size`.
  const std::uint64_t want = std::min<std::uint64_t>(std::max<std::size_t>(buffer_size, 64), file_size_ + 64);
  buf_.resize(std::size_t(std::max<std::uint64_t>(want, 4096)));
}

ByteStream::~ByteStream() {
  if (file_) std::fclose(file_);
}

ByteStream::ByteStream(ByteStream&& other) noexcept
    : path_(std::move(other.path_)), file_(other.file_), file_size_(other.file_size_),
      buf_(std::move(other.buf_)), pos_(other.pos_), end_(other.end_), base_(other.base_),
      eof_(other.eof_), line_(other.line_), line_offset_(other.line_offset_) {
  other.file_ = nullptr;
  other.pos_ = other.end_ = 0;
}

void ByteStream::fail(const std::string& expected) const { throw InputError(path_, offset(), line_, expected); }

void ByteStream::fail_at(std::uint64_t offset, std::uint64_t line, const std::string& expected) const {
  throw InputError(path_, offset, line, expected);
}

// Reads more bytes after end_ (the caller made room).
void ByteStream::refill() {
  if (eof_) return;
  const std::size_t got = std::fread(buf_.data() + end_, 1, buf_.size() - end_, file_);
  if (got == 0) {
    if (std::ferror(file_)) {
      const int err = errno;
      fail(std::string("read error: ") + std::strerror(err));
    }
    eof_ = true;
  }
  end_ += got;
}

// Moves the unread tail to the front of the buffer.
void ByteStream::compact() {
  if (pos_ == 0) return;
  std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
  end_ -= pos_;
  base_ += pos_;
  pos_ = 0;
}

const char* ByteStream::fill(std::size_t n) {
  compact();
  if (n > buf_.size()) buf_.resize(n);
  while (end_ < n && !eof_) refill();
  return end_ >= n ? buf_.data() : nullptr;
}

bool ByteStream::skip(std::uint64_t n) {
  if (n <= end_ - pos_) {
    pos_ += std::size_t(n);
    return true;
  }
  if (offset() > file_size_ || n > file_size_ - offset()) {  // short: land at the end
    seek(file_size_);
    return false;
  }
  seek(offset() + n);
  return true;
}

void ByteStream::seek(std::uint64_t offset, std::uint64_t line) {
  if (offset >= base_ && offset <= base_ + end_) {
    pos_ = std::size_t(offset - base_);
  } else {
    if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0) {
      const int err = errno;
      fail(std::string("cannot seek: ") + std::strerror(err));
    }
    std::clearerr(file_);
    base_ = offset;
    pos_ = end_ = 0;
    eof_ = false;
  }
  line_ = line ? line - 1 : 0;
  line_offset_ = offset;
}

bool ByteStream::read_at(std::uint64_t offset, char* out, std::size_t n) {
  // Written so that nothing wraps: `offset` may come from a header field (up to 2^64 - 1).
  if (offset >= base_ && offset - base_ <= end_ && n <= end_ - (offset - base_)) {
    std::memcpy(out, buf_.data() + (offset - base_), n);
    return true;
  }
  if (offset > file_size_ || n > file_size_ - offset) return false;  // past the end (and beyond long's range)
  const long back = static_cast<long>(base_ + end_);  // where the file position is now
  bool ok = std::fseek(file_, static_cast<long>(offset), SEEK_SET) == 0 && std::fread(out, 1, n, file_) == n;
  std::clearerr(file_);
  if (std::fseek(file_, back, SEEK_SET) != 0) {
    const int err = errno;
    fail(std::string("cannot seek: ") + std::strerror(err));
  }
  return ok;
}

bool ByteStream::next_line(std::string_view& line) {
  std::size_t scanned = 0;  // bytes after pos_ known to hold no line break
  for (;;) {
    const char* start = buf_.data() + pos_;
    const std::size_t have = end_ - pos_;
    const void* nl = scanned < have ? std::memchr(start + scanned, '\n', have - scanned) : nullptr;
    if (nl || (eof_ && have > 0)) {
      std::size_t len = nl ? std::size_t(static_cast<const char*>(nl) - start) : have;
      line_offset_ = offset();
      ++line_;
      pos_ += nl ? len + 1 : len;
      if (len > 0 && start[len - 1] == '\r') --len;
      line = std::string_view(start, len);
      return true;
    }
    if (eof_) return false;
    scanned = have;
    if (have >= kMaxLine) {
      line_offset_ = offset();
      ++line_;
      fail("expected a line break within " + std::to_string(kMaxLine >> 20) + " MiB (is this a text file?)");
    }
    compact();
    if (end_ == buf_.size()) buf_.resize(std::min(buf_.size() * 2, kMaxLine + 1));
    refill();
  }
}

std::string lower_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot);
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

}  // namespace ps::detail
