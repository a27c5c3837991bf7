// AtomicFile: a file is whole or absent (or its previous version), whatever goes wrong while writing it:
// an exception before commit, or a full disk (RLIMIT_FSIZE in a child process stands in for one).
#include "io/atomic_file.h"

#include "test_tmp.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(AtomicFile, CommitReplacesAndAnUncommittedFileLeavesNothing) {
  const std::string path = ps::test::scratch_for_test("out.bin");
  ps::write_file_atomic(path, "first", 5);
  EXPECT_EQ(contents(path), "first");
  {
    ps::AtomicFile f(path);
    f.write("second, never committed");
  }  // as if an exception had left the scope
  EXPECT_EQ(contents(path), "first");
  EXPECT_FALSE(fs::exists(path + ".partial"));
  ps::AtomicFile f(path);
  f.write("third");
  EXPECT_EQ(contents(path), "first") << "visible before commit";
  f.commit();
  EXPECT_EQ(contents(path), "third");
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(AtomicFile, AFullDiskThrowsAndKeepsThePreviousVersion) {
  const std::string path = ps::test::scratch_for_test("full.bin");
  ps::write_file_atomic(path, "previous", 8);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // a file size limit of 64 KiB: writes beyond it fail with EFBIG, as on a full disk
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{64 << 10, 64 << 10};
    setrlimit(RLIMIT_FSIZE, &limit);
    const std::vector<char> big(1 << 20, 'x');
    try {
      ps::write_file_atomic(path, big.data(), big.size());
    } catch (const std::runtime_error& e) {
      _exit(std::string(e.what()).find(path) != std::string::npos ? 0 : 3);
    }
    _exit(2);  // no error: the test fails
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "2: no error for a write past the limit; 3: the error does not name the file";
  EXPECT_EQ(contents(path), "previous");
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(AtomicFile, APipeIsWrittenInPlaceNotReplaced) {
  // A FIFO (as `gen_points -o /dev/stdout | ...` or a named pipe) cannot be renamed over: the bytes go
  // through it and it stays a FIFO. Replacing it would leave a regular file where the pipe was.
  const std::string fifo = ps::test::scratch_for_test("pipe");
  fs::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = ps::test::slurp(fifo); });
  {
    ps::AtomicFile f(fifo);
    f.write("through the pipe");
    f.commit();
  }
  reader.join();
  EXPECT_EQ(got, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_FALSE(fs::exists(fifo + ".partial"));
}

}  // namespace
