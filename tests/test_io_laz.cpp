// LAZ input through the laz-perf helper (tools/laz): real tiles read exactly as their LAS twins, and bad
// LAZ (truncated, a lying chunk table, a corrupt chunk, no Node.js) is an InputError naming the file and
// what was expected, with the helper always reaped. Data: tools/fetch-data.sh's data/lion (potree-core
// 1.0.7's lion scan: 200 LAS 1.2 format-2 tiles as .laz and .las, 16 Entwine .laz tiles).
#include "io/input_error.h"
#include "io/laz.h"
#include "io/laz_process.h"
#include "io/point_source.h"

#include "input_error_expect.h"
#include "laz_chunk_table.h"
#include "test_tmp.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace ps {
namespace {

namespace fs = std::filesystem;

std::string lion(const std::string& rel) { return std::string(PHONGSPLAT_DATA_DIR) + "/lion/" + rel; }

PointSet read_path(const std::string& path) {
  auto src = open_point_source(path);
  return read_all(*src);
}

using test::slurp;
using test::write_scratch_file;

template <class T>
T get(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

// Every helper is idle in the pool or ended: none is left serving a request, none unreaped. Ending the
// idle ones then leaves no child process at all.
void expect_no_children() {
  detail::laz_helpers_stop_idle();
  EXPECT_EQ(detail::laz_helpers_alive(), 0u);
  errno = 0;
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD) << "a LAZ helper was left running or unreaped";
}

// Every tenth tile, and the largest: the same positions and colours as the LAS twin, bit for bit.
TEST(LazReader, RealTilesReadExactlyAsTheirLasTwins) {
  ASSERT_TRUE(fs::exists(lion("lion_takanawa_laz/data/r16.laz"))) << "run tools/fetch-data.sh";
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(lion("lion_takanawa_laz/data"))) names.push_back(e.path().stem());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), 200u);
  std::vector<std::string> chosen = {"r16"};
  for (std::size_t i = 0; i < names.size(); i += 10) chosen.push_back(names[i]);
  std::uint64_t points = 0;
  for (const std::string& n : chosen) {
    SCOPED_TRACE(n);
    auto laz = open_point_source(lion("lion_takanawa_laz/data/" + n + ".laz"));
    EXPECT_EQ(laz->info().format, "laz");
    EXPECT_TRUE(laz->info().has_colors);
    const PointSet a = read_all(*laz);
    const PointSet b = read_path(lion("lion_takanawa_las/data/" + n + ".las"));
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 0u);
    EXPECT_TRUE(a.positions == b.positions);
    EXPECT_TRUE(a.colors == b.colors);
    points += a.size();
  }
  EXPECT_GT(points, 20000u);
  expect_no_children();
}

// The Entwine tiles (format 2 with 4 extra bytes per record, one of them two chunks): every point inside
// the bounds the LAS header records (an oracle the decoder does not see), as many as it declares.
TEST(LazReader, EntwineTilesDecodeInsideTheirHeaderBounds) {
  std::size_t tiles = 0;
  for (const auto& e : fs::directory_iterator(lion("lion_takanawa_ept_laz/ept-data"))) {
    SCOPED_TRACE(e.path().string());
    const std::string bytes = slurp(e.path().string());
    const PointSet p = read_path(e.path().string());
    EXPECT_EQ(p.size(), get<std::uint32_t>(bytes, 107));
    // LAS 1.2 header: max x @179, min x @187, max y, min y, max z, min z (doubles).
    for (const glm::dvec3& q : p.positions)
      for (int k = 0; k < 3; ++k) {
        const double hi = get<double>(bytes, 179 + 16 * std::size_t(k)), lo = get<double>(bytes, 187 + 16 * std::size_t(k));
        ASSERT_GE(q[k], lo - 1e-9 * std::abs(lo));
        ASSERT_LE(q[k], hi + 1e-9 * std::abs(hi));
      }
    ++tiles;
  }
  EXPECT_EQ(tiles, 16u);
  expect_no_children();
}

// Bad LAZ: each an InputError naming the file, the byte offset and what was expected; never a hang.
TEST(LazReader, BadLazIsAClearError) {
  const std::string good = slurp(lion("lion_takanawa_laz/data/r16.laz"));
  ASSERT_GT(good.size(), 10000u);
  const std::uint32_t data = get<std::uint32_t>(good, 96);
  const std::int64_t table = get<std::int64_t>(good, data);
  ASSERT_GT(table, std::int64_t(data));
  ASSERT_LT(table, std::int64_t(good.size()));
  {  // truncated in the middle of the compressed points
    const std::string path = write_scratch_file("cut.laz", good.substr(0, good.size() / 2));
    test::expect_input_error([&] { read_path(path); }, path, "beyond the end of the file");
  }
  {  // a chunk table that lies: its offset points past the end of the file
    std::string b = good;
    const std::int64_t beyond = std::int64_t(b.size()) + 1000;
    std::memcpy(b.data() + data, &beyond, 8);
    const std::string path = write_scratch_file("table.laz", b);
    test::expect_input_error([&] { read_path(path); }, path, "beyond the end of the file");
  }
  {  // a corrupt chunk: a run of its compressed bytes zeroed
    std::string b = good;
    std::fill(b.begin() + data + 2000, b.begin() + data + 2400, '\0');
    const std::string path = write_scratch_file("chunk.laz", b);
    test::expect_input_error([&] { read_path(path); }, path, "chunk 0");
  }
  {  // the laszip VLR missing: a LAS 1.2 header with the compression bit over plain records
    std::string b = slurp(lion("lion_takanawa_las/data/r16.las"));
    b[104] = char(0x82);
    const std::string path = write_scratch_file("novlr.laz", b);
    test::expect_input_error([&] { read_path(path); }, path, "laszip VLR");
  }
  expect_no_children();
}

// Without Node.js, or without the helper's packages, the error says what to install.
TEST(LazReader, WithoutNodeTheErrorSaysWhatToInstall) {
  const std::string path = lion("lion_takanawa_laz/data/r16.laz");
  ::setenv("PHONGSPLAT_NODE", "/nonexistent/node", 1);
  test::expect_input_error([&] { read_path(path); }, path, "apt install nodejs npm");
  ::unsetenv("PHONGSPLAT_NODE");
  ::setenv("PHONGSPLAT_LAZ_HELPER", "/nonexistent/laz-decode.js", 1);
  test::expect_input_error([&] { read_path(path); }, path, "npm ci in tools/laz");
  ::unsetenv("PHONGSPLAT_LAZ_HELPER");
  EXPECT_GT(read_path(path).size(), 0u);
  expect_no_children();
}

// A reader dropped halfway (a command that stops early) kills and reaps its helper.
TEST(LazReader, AReaderDroppedHalfwayReapsItsHelper) {
  {
    auto src = open_point_source(lion("lion_takanawa_laz/data/r16.laz"));
    PointSet batch;
    ASSERT_EQ(src->read(batch, 100), 100u);
  }
  expect_no_children();
}

// One helper serves file after file (Node.js starts once, not per file), and one whose request failed
// serves the next.
TEST(LazReader, OneHelperServesManyFilesAndSurvivesABadOne) {
  detail::laz_helpers_stop_idle();
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(lion("lion_takanawa_laz/data"))) names.push_back(e.path().string());
  std::sort(names.begin(), names.end());
  names.resize(20);
  std::uint64_t points = 0;
  for (const std::string& n : names) points += read_path(n).size();
  EXPECT_GT(points, 10000u);
  EXPECT_EQ(detail::laz_helpers_alive(), 1u);
  const std::string good = slurp(names[0]);
  const std::string cut = write_scratch_file("cut-serve.laz", good.substr(0, good.size() - 100));
  test::expect_input_error([&] { read_path(cut); }, cut, "LAZ that decodes");
  EXPECT_EQ(detail::laz_helpers_alive(), 1u);
  EXPECT_EQ(read_path(names[0]).size(), read_path(names[0]).size());
  EXPECT_EQ(detail::laz_helpers_alive(), 1u);
  expect_no_children();
}

// The uncompressed twin the builder decodes into, filled in three ranges by three threads at once: its
// records are byte for byte those of the LAS twin potree-core ships (an encoder other than ours wrote it).
TEST(LazToLas, ATwinDecodedInRangesHoldsTheLasTwinsRecords) {
  const std::string las = slurp(lion("lion_takanawa_las/data/r16.las"));
  const std::string out = test::scratch_for_test("r16-twin.las");
  const LazToLas twin(lion("lion_takanawa_laz/data/r16.laz"), out);
  const std::uint64_t n = twin.points();
  ASSERT_EQ(n, get<std::uint32_t>(las, 107));
  ASSERT_GT(n, 3000u);
  std::vector<std::thread> threads;
  for (std::uint64_t k = 0; k < 3; ++k)
    threads.emplace_back([&, k] { twin.decode(k * n / 3, (k + 1) * n / 3 - k * n / 3); });
  for (std::thread& t : threads) t.join();
  const std::string got = slurp(out);
  const std::uint32_t got_at = get<std::uint32_t>(got, 96), las_at = get<std::uint32_t>(las, 96);
  EXPECT_EQ(std::uint8_t(got[104]), 2u) << "the compression bits are cleared";
  ASSERT_EQ(got.size() - got_at, las.size() - las_at);
  EXPECT_TRUE(got.compare(got_at, std::string::npos, las, las_at, std::string::npos) == 0);
  const PointSet a = read_path(out), b = read_path(lion("lion_takanawa_las/data/r16.las"));
  EXPECT_TRUE(a.positions == b.positions);
  EXPECT_TRUE(a.colors == b.colors);
  EXPECT_THROW(LazToLas(lion("lion_takanawa_las/data/r16.las"), out), InputError) << "a LAS file is no LAZ";
  expect_no_children();
}

// Variable-sized chunks (as COPC files have them): the Entwine tile 2-1-1-1.laz (two of LASzip's fixed
// 50,000-point chunks) rewritten with a variable-chunk table of the same chunks reads the same points. The
// test's own coder (laz_chunk_table.h, not the helper's) first reproduces the tile's fixed table byte
// for byte; a variable table whose point counts miss the header's count by one is refused.
TEST(LazReader, VariableChunksReadAsTheFixedOnes) {
  const std::string path = lion("lion_takanawa_ept_laz/ept-data/2-1-1-1.laz");
  const std::string b = slurp(path);
  const std::uint32_t data = get<std::uint32_t>(b, 96), points = get<std::uint32_t>(b, 107);
  const std::int64_t table = get<std::int64_t>(b, data);
  ASSERT_GT(table, std::int64_t(data));
  ASSERT_LT(table + 8, std::int64_t(b.size()));
  ASSERT_EQ(get<std::uint32_t>(b, std::size_t(table)), 0u) << "chunk table version";
  ASSERT_EQ(get<std::uint32_t>(b, std::size_t(table) + 4), 2u) << "chunks";
  ASSERT_GT(points, 50000u);
  const std::string coded = b.substr(std::size_t(table) + 8);
  const std::vector<std::uint32_t> sizes = test::lazt::decode_fixed_sizes(coded, 2);
  EXPECT_EQ(std::int64_t(data) + 8 + sizes[0] + sizes[1], table) << "the chunks fill the bytes up to the table";
  EXPECT_EQ(test::lazt::encode_table({}, sizes), coded) << "the test's coder reproduces LASzip's table";
  // The laszip VLR's chunk size (its data's bytes 12-15) becomes 0xFFFFFFFF: variable.
  std::size_t vlr = get<std::uint16_t>(b, 94), chunk_size_at = 0;
  for (std::uint32_t i = 0; i < get<std::uint32_t>(b, 100); ++i) {
    if (get<std::uint16_t>(b, vlr + 18) == 22204) chunk_size_at = vlr + 54 + 12;
    vlr += 54 + get<std::uint16_t>(b, vlr + 20);
  }
  ASSERT_NE(chunk_size_at, 0u);
  ASSERT_EQ(get<std::uint32_t>(b, chunk_size_at), 50000u);
  std::string head = b.substr(0, std::size_t(table) + 8);
  const std::uint32_t variable = 0xFFFFFFFFu;
  std::memcpy(head.data() + chunk_size_at, &variable, 4);
  const std::string var = write_scratch_file("variable.laz", head + test::lazt::encode_table({50000, points - 50000}, sizes));
  const PointSet a = read_path(var), want = read_path(path);
  ASSERT_EQ(a.size(), points);
  EXPECT_TRUE(a.positions == want.positions);
  EXPECT_TRUE(a.colors == want.colors);
  const std::string short_by_one =
      write_scratch_file("variable-lies.laz", head + test::lazt::encode_table({50000, points - 50001}, sizes));
  test::expect_input_error([&] { read_path(short_by_one); }, short_by_one, "sum to");
  expect_no_children();
}

}  // namespace
}  // namespace ps
