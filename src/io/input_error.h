// The typed error every reader throws for untrusted input: which file, where in it, what was expected.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace ps {

/// Thrown by readers when a file cannot be read as what it claims to be. Only `main` prints it.
/// `line` is 1-based for text formats and 0 where lines mean nothing (binary data);
/// `offset` is the byte offset from the start of the file where the problem was found.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::uint64_t offset, std::uint64_t line, const std::string& expected);
  /// A problem with no byte position (the content of a parsed document, where `problem` names the key
  /// path instead): the message is "<file>: <problem>"; offset() and line() are 0.
  InputError(std::string file, const std::string& problem);

  const std::string& file() const { return file_; }
  std::uint64_t offset() const { return offset_; }
  std::uint64_t line() const { return line_; }

 private:
  std::string file_;
  std::uint64_t offset_;
  std::uint64_t line_;
};

}  // namespace ps
