// Internal to src/io: a buffered, forward-mostly view of a file that every reader builds on. It keeps one
// buffer (1 MiB by default) and never the whole file, tracks the absolute byte offset and, for text,
// the line number, so that every InputError can say exactly where the input went wrong.
#pragma once

#include "io/input_error.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace ps::detail {

class ByteStream {
 public:
  static constexpr std::size_t kDefaultBuffer = std::size_t(1) << 20;
  /// Longest text line next_line() accepts before it throws (protects against binary garbage).
  static constexpr std::size_t kMaxLine = std::size_t(64) << 20;

  /// Opens `path` for reading; throws InputError with the strerror text when that fails.
  explicit ByteStream(std::string path, std::size_t buffer_size = kDefaultBuffer);
  ~ByteStream();
  ByteStream(const ByteStream&) = delete;
  ByteStream& operator=(const ByteStream&) = delete;
  ByteStream(ByteStream&& other) noexcept;
  ByteStream& operator=(ByteStream&&) = delete;

  const std::string& path() const { return path_; }
  /// Absolute offset of the next unread byte.
  std::uint64_t offset() const { return base_ + pos_; }
  /// Size of the file in bytes, as seen when it was opened.
  std::uint64_t file_size() const { return file_size_; }

  /// Makes `n` bytes available contiguously at the read position without consuming them.
  /// Returns nullptr when the file ends first (available() then tells how many bytes are left).
  const char* peek(std::size_t n) {
    if (end_ - pos_ >= n) return buf_.data() + pos_;
    return fill(n);
  }
  /// Like peek(), but consumes the bytes when they are there.
  const char* take(std::size_t n) {
    const char* p = peek(n);
    if (p) pos_ += n;
    return p;
  }
  /// Bytes buffered after the read position (all of the rest of the file once peek() failed).
  std::size_t available() const { return end_ - pos_; }
  /// Bytes of the file after the read position (by the size seen when it was opened).
  std::uint64_t bytes_left() const { return file_size_ > offset() ? file_size_ - offset() : 0; }
  /// Skips `n` bytes; returns false (positioned at the end of the file) when fewer are left.
  bool skip(std::uint64_t n);
  /// Moves the read position to `offset`, where line number `line` starts (for text readers).
  void seek(std::uint64_t offset, std::uint64_t line = 1);
  /// Reads `n` bytes at `offset` into `out` without disturbing the read position; false if the file
  /// ends first (any offset and size, however large, is safe).
  bool read_at(std::uint64_t offset, char* out, std::size_t n);

  /// Text: returns the next line without its terminator ("\n" or "\r\n"); false at the end of the file.
  /// The view is valid until the next call on this stream.
  bool next_line(std::string_view& line);
  /// 1-based number of the line next_line() returned last (0 before the first).
  std::uint64_t line() const { return line_; }
  /// Byte offset where that line starts.
  std::uint64_t line_offset() const { return line_offset_; }

  /// Throws InputError at the current offset (and, for text, line).
  [[noreturn]] void fail(const std::string& expected) const;
  [[noreturn]] void fail_at(std::uint64_t offset, std::uint64_t line, const std::string& expected) const;

 private:
  const char* fill(std::size_t n);
  void compact();
  void refill();

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t file_size_ = 0;
  std::vector<char> buf_;
  std::size_t pos_ = 0;        // read position in buf_
  std::size_t end_ = 0;        // end of valid data in buf_
  std::uint64_t base_ = 0;     // file offset of buf_[0]
  bool eof_ = false;
  std::uint64_t line_ = 0;
  std::uint64_t line_offset_ = 0;
};

/// The extension of `path` ("/a/b.PLY" -> ".ply"), lower-cased; empty when there is none.
std::string lower_extension(const std::string& path);

}  // namespace ps::detail
