#include "io/input_error.h"

namespace ps {
namespace {
std::string format(const std::string& file, std::uint64_t offset, std::uint64_t line,
                   const std::string& expected) {
  std::string where = file;
  if (line) where += ":" + std::to_string(line);
  where += " (byte " + std::to_string(offset) + ")";
  return where + ": " + expected;
}
}  // namespace

InputError::InputError(std::string file, std::uint64_t offset, std::uint64_t line, const std::string& expected)
    : std::runtime_error(format(file, offset, line, expected)), file_(std::move(file)), offset_(offset),
      line_(line) {}

InputError::InputError(std::string file, const std::string& problem)
    : std::runtime_error(file + ": " + problem), file_(std::move(file)), offset_(0), line_(0) {}

}  // namespace ps
