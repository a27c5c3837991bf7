// Point readers (PLY ascii / binary LE / binary BE, XYZ/PWN, LAS) through open_point_source: exact
// values from fixtures written here, batching, statistics, rejection of malformed files, real data.
#include "input_error_expect.h"
#include "io/input_error.h"
#include "io/point_source.h"
#include "las_fixture.h"
#include "test_tmp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace {

using ps::InputError;
using ps::PointSet;

// ---- fixture helpers ----------------------------------------------------------------------------

using ps::test::scratch_for_test;
using ps::test::write_scratch_file;

using ps::test::las_bytes;
using ps::test::LasPoint;
using ps::test::LasSpec;
using ps::test::put;

enum class Fmt { Ascii, LE, BE };

struct Prop {
  std::string type, name;
  std::string count_type = {};  // non-empty: a list of `type`
};
struct Elem {
  std::string name;
  std::vector<Prop> props;
  std::vector<std::vector<double>> rows;  // property values in order; a list is its count, then its items
  std::optional<std::uint64_t> declared = {};
};

void put_value(std::string& out, Fmt f, const std::string& t, double v) {
  if (f == Fmt::Ascii) {
    char buf[40];
    if (t == "float" || t == "float32" || t == "double" || t == "float64")
      std::snprintf(buf, sizeof buf, "%.17g ", v);
    else
      std::snprintf(buf, sizeof buf, "%lld ", static_cast<long long>(v));
    out += buf;
    return;
  }
  const bool be = f == Fmt::BE;
  if (t == "char" || t == "int8") put(out, static_cast<std::int8_t>(v), be);
  else if (t == "uchar" || t == "uint8") put(out, static_cast<std::uint8_t>(v), be);
  else if (t == "short" || t == "int16") put(out, static_cast<std::int16_t>(v), be);
  else if (t == "ushort" || t == "uint16") put(out, static_cast<std::uint16_t>(v), be);
  else if (t == "int" || t == "int32") put(out, static_cast<std::int32_t>(v), be);
  else if (t == "uint" || t == "uint32") put(out, static_cast<std::uint32_t>(v), be);
  else if (t == "float" || t == "float32") put(out, static_cast<float>(v), be);
  else if (t == "double" || t == "float64") put(out, v, be);
  else ADD_FAILURE() << "fixture uses unknown type " << t;
}

std::string ply_bytes(Fmt f, const std::vector<Elem>& elems) {
  std::string s = "ply\nformat ";
  s += f == Fmt::Ascii ? "ascii" : f == Fmt::LE ? "binary_little_endian" : "binary_big_endian";
  s += " 1.0\ncomment written by test_io_readers\nobj_info nothing to see\n";
  for (const auto& e : elems) {
    s += "element " + e.name + " " + std::to_string(e.declared.value_or(e.rows.size())) + "\n";
    for (const auto& p : e.props)
      s += p.count_type.empty() ? "property " + p.type + " " + p.name + "\n"
                                : "property list " + p.count_type + " " + p.type + " " + p.name + "\n";
  }
  s += "end_header\n";
  for (const auto& e : elems)
    for (const auto& row : e.rows) {
      std::size_t i = 0;
      for (const auto& p : e.props) {
        if (p.count_type.empty()) {
          put_value(s, f, p.type, row.at(i++));
          continue;
        }
        const auto n = std::size_t(row.at(i));
        put_value(s, f, p.count_type, row.at(i++));
        for (std::size_t k = 0; k < n; ++k) put_value(s, f, p.type, row.at(i++));
      }
      if (f == Fmt::Ascii) s += "\n";
    }
  return s;
}

const char* ext_name(Fmt f) { return f == Fmt::Ascii ? "ascii.ply" : f == Fmt::LE ? "le.ply" : "be.ply"; }

PointSet read_path(const std::string& path) {
  auto src = ps::open_point_source(path);
  return ps::read_all(*src);
}

using ps::test::expect_input_error;

void expect_read_error(const std::string& path, const std::string& needle) {
  expect_input_error([&] { read_path(path); }, path, needle);
}

// The real datasets are required: a missing file fails the test (it is not skipped).
::testing::AssertionResult have_data(const std::string& path) {
  if (std::filesystem::exists(path)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "missing test data " << path << ": run tools/fetch-data.sh to download it";
}

std::string data_file(const std::string& rel) { return std::string(PHONGSPLAT_DATA_DIR) + rel; }

// ---- PLY ----------------------------------------------------------------------------------------

// Vertex element with shuffled properties, mixed types, a list and an int label; elements before
// (with a list) and after it.
std::vector<Elem> shuffled_fixture() {
  Elem camera{"camera", {{"float", "fx"}, {"int", "ids", "uchar"}}, {{1.5, 2, 7, 8}, {2.5, 0}}};
  Elem vertex{"vertex",
              {{"uchar", "green"},
               {"double", "z"},
               {"float", "extra", "uchar"},
               {"float", "nx"},
               {"float", "y"},
               {"uchar", "red"},
               {"int", "label"},
               {"float", "nz"},
               {"double", "x"},
               {"float", "ny"},
               {"uchar", "blue"}},
              {}};
  //             green z       extra          nx    y      red  label nz   x                     ny   blue
  vertex.rows = {{10, 0.125, 2, 1.0, 2.0, 0.0, -1.5, 255, 7, 2.0, 1.0 / 3.0, 0.0, 0},
                 {20, -1e6, 0, 3.0, 12.25, 1, -2, 0.0, 123456.789012345678, 4.0, 5},
                 {30, 3.0, 1, 9.0, 0.0, 3.0, 0, 0, 0.0, 0.0, 0.0, 255}};
  Elem edge{"edge", {{"int", "vertex1"}, {"int", "vertex2"}}, {{0, 1}, {1, 2}}};
  return {camera, vertex, edge};
}

class PlyFormats : public ::testing::TestWithParam<Fmt> {};

TEST_P(PlyFormats, ShuffledMixedPropertiesReadExactly) {
  const std::string path = write_scratch_file(ext_name(GetParam()), ply_bytes(GetParam(), shuffled_fixture()));
  auto src = ps::open_point_source(path);
  EXPECT_EQ(src->info().format, GetParam() == Fmt::Ascii ? "ply-ascii" : GetParam() == Fmt::LE ? "ply-binary-le"
                                                                                                 : "ply-binary-be");
  EXPECT_EQ(src->info().declared_count, 3u);
  EXPECT_TRUE(src->info().has_normals);
  EXPECT_TRUE(src->info().has_colors);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 3u);
  ASSERT_EQ(p.normals.size(), 3u);
  ASSERT_EQ(p.colors.size(), 3u);
  EXPECT_EQ(p.positions[0], glm::dvec3(1.0 / 3.0, double(-1.5f), 0.125));
  EXPECT_EQ(p.positions[1], glm::dvec3(123456.789012345678, double(12.25f), -1e6));
  EXPECT_EQ(p.positions[2], glm::dvec3(0.0, double(3.0f), 3.0));
  EXPECT_EQ(p.normals[0], glm::vec3(0, 0, 1));  // (0, 0, 2) normalized
  EXPECT_EQ(p.normals[1], glm::vec3(float(0.6), float(0.8), 0));
  EXPECT_EQ(p.normals[2], glm::vec3(0));  // zero-length: unknown
  EXPECT_EQ(p.colors[0], glm::u8vec3(255, 10, 0));
  EXPECT_EQ(p.colors[1], glm::u8vec3(1, 20, 5));
  EXPECT_EQ(p.colors[2], glm::u8vec3(0, 30, 255));
  const ps::ReadStats& st = src->stats();
  EXPECT_EQ(st.records, 3u);
  EXPECT_EQ(st.accepted, 3u);
  EXPECT_EQ(st.skipped_nonfinite, 0u);
  EXPECT_EQ(st.normals_invalid, 1u);
}


TEST_P(PlyFormats, EveryTypeAndAliasDecodes) {
  Elem v{"vertex",
         {{"char", "x"}, {"ushort", "y"}, {"int", "z"}, {"int16", "nx"}, {"uint32", "ny"}, {"float64", "nz"},
          {"float", "red"}, {"float32", "green"}, {"double", "blue"}, {"int8", "a"}, {"uint8", "b"},
          {"short", "c"}, {"uint16", "d"}, {"int32", "e"}, {"uint", "f"}},
         {{-128, 65535, -2147483648.0, 0, 0, 5, 0.0, 1.0, 0.5, -1, 255, -32768, 65535, 42, 4294967295.0},
          {127, 0, 2147483647, -7, 0, 0, 2.0, -1.0, 0.2, 0, 0, 0, 0, 0, 0}}};
  const std::string path = write_scratch_file(ext_name(GetParam()), ply_bytes(GetParam(), {v}));
  auto src = ps::open_point_source(path);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.positions[0], glm::dvec3(-128, 65535, -2147483648.0));
  EXPECT_EQ(p.positions[1], glm::dvec3(127, 0, 2147483647));
  EXPECT_EQ(p.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(p.normals[1], glm::vec3(-1, 0, 0));
  EXPECT_EQ(p.colors[0], glm::u8vec3(0, 255, 128));  // float colours in [0, 1] scaled, 0.5 rounds up
  EXPECT_EQ(p.colors[1], glm::u8vec3(255, 0, 51));   // clamped
}

TEST_P(PlyFormats, BatchesOfThreeOverTenPoints) {
  Elem v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {}};
  for (int i = 0; i < 10; ++i) v.rows.push_back({double(i), 2.0 * i, -i * 0.5});
  const std::string path = write_scratch_file(ext_name(GetParam()), ply_bytes(GetParam(), {v}));
  auto src = ps::open_point_source(path);
  EXPECT_FALSE(src->info().has_normals);
  EXPECT_FALSE(src->info().has_colors);
  PointSet batch;
  std::vector<std::size_t> sizes;
  std::vector<double> xs;
  for (int k = 0; k < 5; ++k) {
    sizes.push_back(src->read(batch, 3));
    EXPECT_EQ(batch.size(), sizes.back());
    EXPECT_TRUE(batch.normals.empty());
    for (const auto& q : batch.positions) xs.push_back(q.x);
  }
  EXPECT_EQ(sizes, (std::vector<std::size_t>{3, 3, 3, 1, 0}));
  EXPECT_EQ(xs, (std::vector<double>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(src->stats().records, 10u);
  EXPECT_EQ(src->stats().accepted, 10u);
}

TEST_P(PlyFormats, NonFiniteCoordinatesSkippedAndBadNormalsCounted) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  Elem v{"vertex",
         {{"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", "nx"}, {"float", "ny"}, {"float", "nz"}},
         {{0, 0, 0, 0, 0, 1},
          {nan, 0, 0, 0, 0, 1},
          {1, inf, 0, 0, 0, 1},
          {2, 0, -inf, 0, 0, 1},
          {3, 0, 0, nan, 0, 1},
          {4, 0, 0, 0, 0, 0},
          {5, 0, 0, inf, 0, 0},
          {6, 0, 0, 1e-30, 0, 0}}};
  std::string bytes = ply_bytes(GetParam(), {v});
  if (GetParam() == Fmt::Ascii) {  // snprintf spells them "nan"/"inf"; also try other spellings
    for (auto [from, to] : {std::pair{"-nan", "NaN"}, std::pair{" inf", " +inf"}}) {
      const auto at = bytes.find(from);
      if (at != std::string::npos) bytes.replace(at, std::strlen(from), to);
    }
  }
  const std::string path = write_scratch_file(ext_name(GetParam()), bytes);
  auto src = ps::open_point_source(path);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p.positions[1].x, 3.0);
  EXPECT_EQ(p.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(p.normals[1], glm::vec3(0));
  EXPECT_EQ(p.normals[2], glm::vec3(0));
  EXPECT_EQ(p.normals[3], glm::vec3(0));
  EXPECT_EQ(p.normals[4], glm::vec3(1, 0, 0));  // tiny but non-zero: normalized
  EXPECT_EQ(src->stats().records, 8u);
  EXPECT_EQ(src->stats().accepted, 5u);
  EXPECT_EQ(src->stats().skipped_nonfinite, 3u);
  EXPECT_EQ(src->stats().normals_invalid, 3u);
}

TEST_P(PlyFormats, MoreDataThanDeclaredIsIgnored) {
  Elem v{"vertex", {{"double", "x"}, {"double", "y"}, {"double", "z"}}, {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, 2};
  const std::string path = write_scratch_file(ext_name(GetParam()), ply_bytes(GetParam(), {v}) + "trailing garbage\n");
  const PointSet p = read_path(path);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.positions[1], glm::dvec3(4, 5, 6));
}

TEST_P(PlyFormats, FewerVerticesThanDeclaredIsAnError) {
  Elem v{"vertex", {{"double", "x"}, {"double", "y"}, {"double", "z"}}, {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, 5};
  std::string bytes = ply_bytes(GetParam(), {v});
  if (GetParam() != Fmt::Ascii) bytes.resize(bytes.size() - 5);  // cut into the third record
  const std::string path = write_scratch_file(ext_name(GetParam()), bytes);
  const InputError e = expect_input_error([&] { read_path(path); }, path,
                                          GetParam() == Fmt::Ascii ? "file ends after 3 of 5 vertices"
                                                                   : "file ends after 2 of 5 vertices");
  EXPECT_EQ(e.offset(), bytes.size());
  if (GetParam() == Fmt::Ascii) {
    EXPECT_EQ(e.line(), 9u + 3u + 1u);  // the first missing line
  }
}

TEST_P(PlyFormats, TruncatedElementBeforeVerticesIsAnError) {
  Elem cam{"camera", {{"float", "f"}, {"int", "ids", "uint"}}, {{1, 3, 1, 2, 3}}, 4};
  Elem v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {}, 3};
  const std::string path = write_scratch_file(ext_name(GetParam()), ply_bytes(GetParam(), {cam, v}));
  expect_input_error([&] { read_path(path); }, path, "file ends after 1 of 4 cameras");
}

TEST_P(PlyFormats, TruncatedListInVertexIsAnError) {
  Elem v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}, {"int", "l", "uchar"}}, {{1, 2, 3, 2, 5, 6}}};
  std::string bytes = ply_bytes(GetParam(), {v});
  bytes.resize(bytes.size() - (GetParam() == Fmt::Ascii ? 3 : 2));
  const std::string path = write_scratch_file(ext_name(GetParam()), bytes);
  expect_input_error([&] { read_path(path); }, path, GetParam() == Fmt::Ascii ? "list item 2 of 2" : "file ends after 0 of 1 vertices");
}

TEST_P(PlyFormats, FaceElementMakesItAMeshUnlessEmpty) {
  Elem v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
  Elem f{"face", {{"int", "vertex_indices", "uchar"}}, {}};
  const std::string cloud =
      write_scratch_file(std::string("cloud.") + ext_name(GetParam()), ply_bytes(GetParam(), {v, f}));
  auto a = ps::open_point_source(cloud);
  EXPECT_EQ(ps::read_all(*a).size(), 3u);  // "element face 0": still a point cloud
  f.rows = {{3, 0, 1, 2}};
  const std::string mesh =
      write_scratch_file(std::string("mesh.") + ext_name(GetParam()), ply_bytes(GetParam(), {v, f}));
  ps::MeshSampling sampling;
  sampling.samples = 50;
  auto b = ps::open_point_source(mesh, sampling);
  EXPECT_EQ(b->info().format, "mesh-ply");
  const PointSet s = ps::read_all(*b);
  ASSERT_EQ(s.size(), 50u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s.positions[i].z, 0.0);
    EXPECT_LE(s.positions[i].x + s.positions[i].y, 1.0 + 1e-12);
    EXPECT_EQ(s.normals[i], glm::vec3(0, 0, 1));
  }
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PlyFormats, ::testing::Values(Fmt::Ascii, Fmt::LE, Fmt::BE));

TEST(PlyReader, AsciiCrLfAndBlankLines) {
  const std::string path = write_scratch_file("crlf.ply",
                                              "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty float x\r\n"
                                              "property float y\r\nproperty float z\r\nend_header\r\n1 2 3\r\n\r\n"
                                              "  +4.5\t-5e-1 6  \r\n");
  const PointSet p = read_path(path);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.positions[1], glm::dvec3(4.5, -0.5, 6));
}

TEST(PlyReader, UppercaseExtensionAndAlternativeNames) {
  const std::string path =
      write_scratch_file("alt.PLY",
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                         "property float z\nproperty float normal_x\nproperty float normal_y\n"
                         "property float normal_z\nproperty uchar diffuse_red\nproperty uchar "
                         "diffuse_green\nproperty uchar diffuse_blue\nproperty uchar alpha\n"
                         "end_header\n1 2 3 0 1 0 9 8 7 6\n");
  const PointSet p = read_path(path);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.normals[0], glm::vec3(0, 1, 0));
  EXPECT_EQ(p.colors[0], glm::u8vec3(9, 8, 7));
}

TEST_P(PlyFormats, ElementsWithoutPropertiesCostNothing) {
  Elem junk{"junk", {}, {}, std::uint64_t(1) << 50};  // a lying count must not mean 2^50 iterations
  Elem v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {{1, 2, 3}}};
  const PointSet p = read_path(write_scratch_file(ext_name(GetParam()), ply_bytes(GetParam(), {junk, v})));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.positions[0], glm::dvec3(1, 2, 3));
}

struct BadPly {
  const char* name;
  std::string text;
  const char* needle;
};

TEST(PlyReader, MalformedHeadersAreRejected) {
  const std::string xyz = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
  const std::vector<BadPly> cases = {
      {"magic", "plx\nformat ascii 1.0\n" + xyz + "end_header\n1 2 3\n", "expected 'ply'"},
      {"empty", "", "expected 'ply'"},
      {"noend", "ply\nformat ascii 1.0\n" + xyz, "expected 'end_header'"},
      {"format", "ply\nformat ebcdic 1.0\n" + xyz + "end_header\n", "ascii, binary_little_endian"},
      {"noformat", "ply\n" + xyz + "end_header\n1 2 3\n", "expected a 'format' line"},
      {"type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty flaot x\nend_header\n", "'flaot'"},
      {"keyword", "ply\nformat ascii 1.0\n" + xyz + "propertee int q\nend_header\n", "'propertee'"},
      {"count", "ply\nformat ascii 1.0\nelement vertex many\nend_header\n", "element <name> <count>"},
      {"listcount", "ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int x\nend_header\n",
       "integer list count type"},
      {"orphan", "ply\nformat ascii 1.0\nproperty float x\nend_header\n", "before 'property'"},
      {"novertex", "ply\nformat ascii 1.0\nelement point 1\nproperty float x\nend_header\n1\n", "element 'vertex'"},
      {"noz", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
       "property 'z'"},
      {"listx", "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\n"
                "property float z\nend_header\n1 1 2 3\n", "scalar"},
      {"halfnormal", "ply\nformat ascii 1.0\n" + xyz + "property float nx\nproperty float ny\nend_header\n1 2 3 0 1\n",
       "nx, ny, nz"},
      {"token", "ply\nformat ascii 1.0\n" + xyz + "end_header\n1 two 3\n", "found 'two'"},
      {"short", "ply\nformat ascii 1.0\n" + xyz + "end_header\n1 2\n", "property 'z' of vertex 0, found end of line"},
      {"glued", "ply\nformat ascii 1.0\n" + xyz + "end_header\n1 2.5.5 3\n", "'2.5.5'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = write_scratch_file(std::string(c.name) + ".ply", c.text);
    expect_read_error(path, c.needle);
  }
}

TEST(PlyReader, ErrorNamesLineAndByteOfBadToken) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  const std::string path = write_scratch_file("bad.ply", head + "1 2 3\n4 5 6\n7 8 x9\n");
  const InputError e = expect_input_error([&] { read_path(path); }, path, "'x9'");
  EXPECT_EQ(e.line(), 10u);
  EXPECT_EQ(e.offset(), head.size() + 12 + 4);
}

// ---- XYZ / PWN ----------------------------------------------------------------------------------

TEST(XyzReader, ThreeColumns) {
  const std::string path = write_scratch_file("a.xyz", "# comment\n\n1 2 3\n  -4.5e2\t+5 .25  \n\n# end\n7 8 9");
  auto src = ps::open_point_source(path);
  EXPECT_EQ(src->info().format, "xyz");
  EXPECT_FALSE(src->info().has_normals);
  EXPECT_EQ(src->info().declared_count, 0u);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.positions[1], glm::dvec3(-450, 5, 0.25));
  EXPECT_EQ(p.positions[2], glm::dvec3(7, 8, 9));
  EXPECT_TRUE(p.normals.empty());
}

TEST(XyzReader, SixColumnsPwnAndXyzn) {
  for (const char* ext : {"b.pwn", "b.xyzn", "b.PWN"}) {  // (in .xyz, whole numbers 0-255 there are colours)
    SCOPED_TRACE(ext);
    const std::string path =
        write_scratch_file(ext, "0.1 0.2 0.3 0 0 2\r\n1 1 1 3 4 0 extra columns\r\n2 2 2 0 0 0\r\n");
    auto src = ps::open_point_source(path);
    EXPECT_TRUE(src->info().has_normals);
    const PointSet p = ps::read_all(*src);
    ASSERT_EQ(p.size(), 3u);
    EXPECT_EQ(p.positions[0], glm::dvec3(0.1, 0.2, 0.3));
    EXPECT_EQ(p.normals[0], glm::vec3(0, 0, 1));
    EXPECT_EQ(p.normals[1], glm::vec3(float(0.6), float(0.8), 0));
    EXPECT_EQ(p.normals[2], glm::vec3(0));
    EXPECT_EQ(src->stats().normals_invalid, 1u);
  }
}

TEST(XyzReader, FirstDataLineDecidesColumns) {
  const PointSet four = read_path(write_scratch_file("four.xyz", "1 2 3 4\n5 6 7\n"));
  ASSERT_EQ(four.size(), 2u);
  EXPECT_TRUE(four.normals.empty());
  const PointSet seven = read_path(write_scratch_file("seven.xyz", "1 2 3 0 1 0 99\n5 6 7 1 0 0\n"));
  ASSERT_EQ(seven.size(), 2u);
  EXPECT_EQ(seven.normals[1], glm::vec3(1, 0, 0));
  const PointSet none = read_path(write_scratch_file("empty.xyz", "# nothing here\n\n"));
  EXPECT_TRUE(none.empty());
}

TEST(XyzReader, BatchesOfThreeOverTenPoints) {
  std::string text;
  for (int i = 0; i < 10; ++i) text += std::to_string(i) + " 0 0\n";
  auto src = ps::open_point_source(write_scratch_file("ten.xyz", text));
  PointSet batch;
  std::vector<std::size_t> sizes;
  for (int k = 0; k < 5; ++k) sizes.push_back(src->read(batch, 3));
  EXPECT_EQ(sizes, (std::vector<std::size_t>{3, 3, 3, 1, 0}));
}

TEST(XyzReader, NonFiniteSkipped) {
  auto src =
      ps::open_point_source(write_scratch_file("nan.xyz", "1 2 3\nnan 2 3\n1 inf 3\n1 2 -INF\n1e999 0 0\n4 5 6\n"));
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.positions[1], glm::dvec3(4, 5, 6));
  EXPECT_EQ(src->stats().skipped_nonfinite, 4u);
  EXPECT_EQ(src->stats().records, 6u);
}

TEST(XyzReader, FewerColumnsLaterIsAnErrorWithLine) {
  const std::string path = write_scratch_file("short.pwn", "1 2 3 0 0 1\n# c\n4 5 6 0 1 0\n7 8 9 1\n");
  const InputError e = expect_input_error([&] { read_path(path); }, path, "expected 6 numbers, found 4");
  EXPECT_EQ(e.line(), 4u);
  EXPECT_EQ(e.offset(), 28u + 7u);  // end of "7 8 9 1"
  EXPECT_NE(std::string(e.what()).find(":4"), std::string::npos);
}

TEST(XyzReader, MalformedRejected) {
  const std::vector<BadPly> cases = {
      {"word", "x y w\n1 2 3\n", "header line naming the x, y and z columns; found 'x y w'"},
      {"twoheaders", "x y z\nx y z\n1 2 3\n", "expected a number, found 'x'"},
      {"halfnormal", "x,y,z,nx,ny\n1,2,3,0,1\n", "all three normal columns"},
      {"halfcolour", "x y z red\n1 2 3 4\n", "all three colour columns"},
      {"two", "1 2\n", "expected at least 3 numbers"},
      {"commatwo", "1,2\n", "expected at least 3 numbers"},
      {"emptyfield", "1,,3\n", "expected a number, found an empty field"},
      {"emptylater", "1,2,3\n1,,3\n", "expected a number, found an empty field"},
      {"lonecrlater", "1 2 3\n4 5 6\n7 8 9\r10 11 12\r", "lone '\\r'"},
      {"decimalcommatab", "1,5\t2,5\t3,5\n", "decimal commas are not read"},
      {"shortnamed", "x y z scalar field nx ny nz\n1 2 3 4 0 0 1\n", "expected 8 columns (as the header line names them), found 7"},
      {"mixedcolours", "x,y,z,r,gf,b\n1,2,3,4,5,6\n", "colour columns of one kind"},
      {"shortcsv", "1,2,3\n4,5\n", "expected 3 numbers, found 2"},
      {"decimalcomma", "1,5;2,5;3,5\n", "decimal commas are not read"},
      {"bomtwice", "\xEF\xBB\xBF" "1 2 3\n\xEF\xBB\xBF" "4 5 6\n", "expected a number"},
      {"later", "1 2 3\n4 five 6\n", "found 'five'"},
      {"binary", std::string("\x01\x02\x00\x7f garbage", 12), "expected a number"},
      {"cr", "1 2 3\r4 5 6\r", "lone '\\r'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    expect_read_error(write_scratch_file(std::string(c.name) + ".xyz", c.text), c.needle);
  }
}

TEST(XyzReader, CommasSemicolonsAndAByteOrderMark) {
  const PointSet comma = read_path(write_scratch_file("c.csv", "\xEF\xBB\xBF" "1,2,3\n4 , 5 ,6\n-7,+8,9.5,extra\n"));
  ASSERT_EQ(comma.size(), 3u);
  EXPECT_EQ(comma.positions[0], glm::dvec3(1, 2, 3));
  EXPECT_EQ(comma.positions[1], glm::dvec3(4, 5, 6));
  EXPECT_EQ(comma.positions[2], glm::dvec3(-7, 8, 9.5));
  const PointSet semi = read_path(write_scratch_file("s.xyz", "1;2;3;0;0;1\n4;5;6;0;0.6;0.8\n"));
  ASSERT_EQ(semi.size(), 2u);
  EXPECT_EQ(semi.positions[1], glm::dvec3(4, 5, 6));
  ASSERT_EQ(semi.normals.size(), 2u);
  EXPECT_EQ(semi.normals[0], glm::vec3(0, 0, 1));
  EXPECT_NEAR(semi.normals[1].z, 0.8f, 1e-6f);
  const PointSet remark = read_path(write_scratch_file("r.xyz", "1 2 3 # first, of two\n4 5 6\n"));
  ASSERT_EQ(remark.size(), 2u);
  EXPECT_EQ(remark.positions[0], glm::dvec3(1, 2, 3));
  const PointSet bom = read_path(write_scratch_file("b.xyz", "\xEF\xBB\xBF# made by an editor\n1 2 3\n"));
  ASSERT_EQ(bom.size(), 1u);
}

TEST(XyzReader, AHeaderLineNamesTheColumns) {
  // CloudCompare's order: colours before normals; a scalar field between; names in any case.
  const std::string text = "//X,Y,Z,R,G,B,Intensity,Nx,Ny,Nz\n1,2,3,255,128,0,0.5,0,0,2\n4,5,6,0,0,300,7,3,0,4\n";
  auto src = ps::open_point_source(write_scratch_file("cc.txt.csv", text));
  EXPECT_TRUE(src->info().has_normals);
  EXPECT_TRUE(src->info().has_colors);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.positions[1], glm::dvec3(4, 5, 6));
  EXPECT_EQ(p.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(p.normals[1], glm::vec3(float(0.6), 0, float(0.8)));
  EXPECT_EQ(p.colors[0], glm::u8vec3(255, 128, 0));
  EXPECT_EQ(p.colors[1], glm::u8vec3(0, 0, 255));  // clamped
  // Columns in another order, blanks between them, no normals.
  const PointSet zyx = read_path(write_scratch_file("zyx.xyz", "z y x\n3 2 1\n"));
  ASSERT_EQ(zyx.size(), 1u);
  EXPECT_EQ(zyx.positions[0], glm::dvec3(1, 2, 3));
  EXPECT_TRUE(zyx.normals.empty());
  // Surveyors' names.
  const PointSet enh = read_path(write_scratch_file("enh.csv", "Easting;Northing;Elevation;Class\n500000.5;4100000.25;12;2\n"));
  ASSERT_EQ(enh.size(), 1u);
  EXPECT_EQ(enh.positions[0], glm::dvec3(500000.5, 4100000.25, 12));
  // A count line after the header; a first record of "nan" is a record (skipped), not a header.
  const PointSet counted = read_path(write_scratch_file("counted.xyz", "x y z\n2\n1 2 3\n4 5 6\n"));
  EXPECT_EQ(counted.size(), 2u);
  const PointSet nan_first = read_path(write_scratch_file("nanfirst.xyz", "nan 2 3\n4 5 6\n"));
  ASSERT_EQ(nan_first.size(), 1u);
  EXPECT_EQ(nan_first.positions[0], glm::dvec3(4, 5, 6));
  // A header with six columns names no normals: the last three are not taken for them.
  auto six = ps::open_point_source(write_scratch_file("six.xyz", "x y z time u v\n1 2 3 4 5 6\n"));
  EXPECT_FALSE(six->info().has_normals);
  EXPECT_EQ(ps::read_all(*six).size(), 1u);
}

TEST(XyzReader, WholeNumbers0To255AfterThePositionAreColoursInXyzFiles) {
  // CloudCompare's header-less "x y z r g b [nx ny nz]": whole numbers 0-255, some above 1, on every line.
  const std::string rgbn = "1 2 3 200 100 50 0 0 1\n4 5 6 0 255 1 0.6 0.8 0\n";
  auto nine = ps::open_point_source(write_scratch_file("rgbn.xyz", rgbn));
  EXPECT_TRUE(nine->info().has_colors);
  EXPECT_TRUE(nine->info().has_normals);
  const PointSet p = ps::read_all(*nine);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.colors[0], glm::u8vec3(200, 100, 50));
  EXPECT_EQ(p.normals[1], glm::vec3(float(0.6), float(0.8), 0));
  const PointSet six = read_path(write_scratch_file("rgb.xyz", "1 2 3 200 100 50\n4 5 6 0 255 1\n"));
  EXPECT_TRUE(six.normals.empty());
  ASSERT_EQ(six.colors.size(), 2u);
  EXPECT_EQ(six.colors[1], glm::u8vec3(0, 255, 1));
  // Unit normals, or whole numbers none above 1, are normals; so is anything in .pwn (normals by name).
  const PointSet unit = read_path(write_scratch_file("n.xyz", "1 2 3 0 0 1\n4 5 6 0 -1 0\n"));
  ASSERT_EQ(unit.normals.size(), 2u);
  EXPECT_TRUE(unit.colors.empty());
  EXPECT_EQ(unit.normals[1], glm::vec3(0, -1, 0));
  const PointSet fraction = read_path(write_scratch_file("f.xyz", "1 2 3 200 100 50\n4 5 6 0.6 0.8 0\n"));
  EXPECT_EQ(fraction.normals.size(), 2u);
  const PointSet pwn = read_path(write_scratch_file("c.pwn", "1 2 3 200 100 50\n"));
  ASSERT_EQ(pwn.normals.size(), 1u);
  EXPECT_TRUE(pwn.colors.empty());
}

TEST(XyzReader, HeadersInCommentsUnitsAndTextInSkippedColumns) {
  // "# x y z r g b": a comment that names x, y and z is the header.
  const PointSet hash = read_path(write_scratch_file("h.xyz", "# a scan\n# X Y Z R G B\n1 2 3 10 20 30\n"));
  ASSERT_EQ(hash.colors.size(), 1u);
  EXPECT_EQ(hash.colors[0], glm::u8vec3(10, 20, 30));
  EXPECT_TRUE(hash.normals.empty());
  // Units, blanks and '_' in names; CloudCompare's float colours; text in columns that are not read.
  const std::string csv = "Name,\"X (m)\",Y [m],Z (m),Normal X,normal_y,NORMAL Z,Rf,Gf,Bf,Code\n"
                          "PT1,1.5,2.5,3.5,0,0,3,1.0,0.5,0,GND\nwall,4,5,6,0,2,0,0,0,0.2,ROOF\n";
  auto src = ps::open_point_source(write_scratch_file("units.csv", csv));
  EXPECT_TRUE(src->info().has_normals);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.positions[0], glm::dvec3(1.5, 2.5, 3.5));
  EXPECT_EQ(p.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(p.colors[0], glm::u8vec3(255, 128, 0));
  EXPECT_EQ(p.colors[1], glm::u8vec3(0, 0, 51));
  // r g b in [0, 1], some not whole, read as 0-1; whole 0 and 1 alone stay 0-255.
  const PointSet unit = read_path(write_scratch_file("unit.xyz", "x y z r g b\n1 2 3 1 0.5 0\n4 5 6 0 0 0.2\n"));
  ASSERT_EQ(unit.colors.size(), 2u);
  EXPECT_EQ(unit.colors[0], glm::u8vec3(255, 128, 0));
  const PointSet bytes = read_path(write_scratch_file("bytes.xyz", "x y z r g b\n1 2 3 1 0 0\n4 5 6 0 1 0.5\n9 9 9 200 0 0\n"));
  ASSERT_EQ(bytes.colors.size(), 3u);
  EXPECT_EQ(bytes.colors[0], glm::u8vec3(1, 0, 0));
  EXPECT_EQ(bytes.colors[2], glm::u8vec3(200, 0, 0));
}

TEST(XyzReader, LeicaPtsCountLineAndColumns) {
  // PTS: a point count, then x y z intensity r g b (7), or x y z r g b (6), or x y z intensity (4).
  const PointSet seven = read_path(write_scratch_file("a.pts", "2\n1 2 3 -1200 10 20 30\n4 5 6 0 40 50 60\n"));
  ASSERT_EQ(seven.size(), 2u);
  EXPECT_TRUE(seven.normals.empty());
  EXPECT_EQ(seven.positions[1], glm::dvec3(4, 5, 6));
  EXPECT_EQ(seven.colors[1], glm::u8vec3(40, 50, 60));
  const PointSet six = read_path(write_scratch_file("b.PTS", "1\n1 2 3 7 8 9\n"));
  ASSERT_EQ(six.colors.size(), 1u);
  EXPECT_EQ(six.colors[0], glm::u8vec3(7, 8, 9));
  const PointSet four = read_path(write_scratch_file("c.pts", "1 2 3 99\n"));
  ASSERT_EQ(four.size(), 1u);
  EXPECT_TRUE(four.colors.empty());
  EXPECT_TRUE(four.normals.empty());
  // A file of several scans holds a count line before each.
  const PointSet scans = read_path(write_scratch_file("e.pts", "2\n1 2 3 5\n4 5 6 5\n1\n7 8 9 5\n"));
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_EQ(scans.positions[2], glm::dvec3(7, 8, 9));
  // The same six numbers in an .xyz file are a position and a normal, and a count line is skipped there too.
  const PointSet xyz = read_path(write_scratch_file("d.xyz", "1\n1 2 3 0 0 0.5\n"));
  ASSERT_EQ(xyz.normals.size(), 1u);
  EXPECT_EQ(xyz.normals[0], glm::vec3(0, 0, 1));
}

// ---- LAS ----------------------------------------------------------------------------------------

TEST(LasReader, Las12Format0) {
  LasSpec spec;
  spec.scale = {0.001, 0.01, 0.5};
  spec.offset = {548875.201, 4176972.964, -10.0};
  spec.vlr_bytes = 54;
  const std::vector<LasPoint> pts = {{1000, -2000, 3}, {2147483647, 0, -2147483647 - 1}, {0, 1, 2}};
  auto src = ps::open_point_source(write_scratch_file("f0.las", las_bytes(spec, pts)));
  EXPECT_EQ(src->info().format, "las");
  EXPECT_EQ(src->info().declared_count, 3u);
  EXPECT_FALSE(src->info().has_normals);
  EXPECT_FALSE(src->info().has_colors);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(p.positions[i].x, double(pts[i].x) * 0.001 + 548875.201);
    EXPECT_EQ(p.positions[i].y, double(pts[i].y) * 0.01 + 4176972.964);
    EXPECT_EQ(p.positions[i].z, double(pts[i].z) * 0.5 - 10.0);
  }
  EXPECT_TRUE(p.normals.empty());
}

TEST(LasReader, Las12Format3SixteenBitColoursAndLongRecords) {
  LasSpec spec;
  spec.format = 3;
  spec.record_length = 34 + 6;  // extra bytes per record
  const std::vector<LasPoint> pts = {{1, 2, 3, 65535, 256, 0}, {4, 5, 6, 1000, 65280, 255}};
  auto src = ps::open_point_source(write_scratch_file("f3.las", las_bytes(spec, pts)));
  EXPECT_TRUE(src->info().has_colors);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.positions[1], glm::dvec3(4 * 0.01, 5 * 0.01, 6 * 0.01));
  EXPECT_EQ(p.colors[0], glm::u8vec3(255, 1, 0));
  EXPECT_EQ(p.colors[1], glm::u8vec3(3, 255, 0));
}

TEST(LasReader, Las14Format7EightBitColoursAnd64BitCount) {
  LasSpec spec;
  spec.minor = 4;
  spec.format = 7;
  spec.record_length = 36;
  spec.scale = {0.25, 0.125, 1e-7};
  spec.offset = {1e6, -2e6, 0.5};
  spec.vlr_bytes = 100;
  std::vector<LasPoint> pts;
  for (int i = 0; i < 10; ++i)
    pts.push_back({i * 1000, -i, i * 7, std::uint16_t(i * 20), std::uint16_t(255 - i), std::uint16_t(i)});
  auto src = ps::open_point_source(write_scratch_file("f7.las", las_bytes(spec, pts)));
  EXPECT_EQ(src->info().declared_count, 10u);
  EXPECT_TRUE(src->info().has_colors);
  PointSet batch;
  std::vector<std::size_t> sizes;
  PointSet all;
  for (int k = 0; k < 5; ++k) {
    sizes.push_back(src->read(batch, 3));
    all.append(batch);
  }
  EXPECT_EQ(sizes, (std::vector<std::size_t>{3, 3, 3, 1, 0}));
  ASSERT_EQ(all.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(all.positions[i], glm::dvec3(pts[i].x * 0.25 + 1e6, pts[i].y * 0.125 - 2e6, pts[i].z * 1e-7 + 0.5));
    EXPECT_EQ(all.colors[i], glm::u8vec3(pts[i].r, pts[i].g, pts[i].b));  // 8-bit values kept as they are
  }
}

TEST(LasReader, MalformedRejected) {
  LasSpec spec;
  const std::vector<LasPoint> pts = {{1, 2, 3}, {4, 5, 6}};
  {
    LasSpec laz = spec;
    laz.format = 0x83;
    laz.record_length = 34;
    // The compression bit over plain records: no laszip VLR, so no LAZ the helper can decode.
    expect_read_error(write_scratch_file("laz.las", las_bytes(laz, pts)), "laszip VLR");
  }
  // The header decides, not the name: plain records in a .laz read as LAS.
  EXPECT_EQ(read_path(write_scratch_file("plain.laz", las_bytes(spec, pts))).size(), 2u);
  {
    std::string b = las_bytes(spec, pts);
    b[0] = 'X';
    expect_read_error(write_scratch_file("magic.las", b), "'LASF'");
  }
  expect_read_error(write_scratch_file("tiny.las", "LASF\x01\x02"), "LAS public header");
  {
    LasSpec s = spec;
    s.count = 5;
    const std::string b = las_bytes(s, pts);
    const InputError e = expect_input_error([&] { read_path(write_scratch_file("short.las", b)); },
                                            scratch_for_test("short.las"), "file ends after 2 of 5 points");
    EXPECT_EQ(e.offset(), b.size());
  }
  {
    LasSpec s = spec;
    s.format = 3;
    s.record_length = 30;
    expect_read_error(write_scratch_file("reclen.las", las_bytes(s, pts)), "record length of at least 34");
  }
  {
    LasSpec s = spec;
    s.format = 11;
    s.record_length = 40;
    expect_read_error(write_scratch_file("fmt.las", las_bytes(s, pts)), "format 0 to 10");
  }
  {
    LasSpec s = spec;
    s.scale = {0.01, 0.0, 0.01};
    expect_read_error(write_scratch_file("scale.las", las_bytes(s, pts)), "scale");
  }
  {
    std::string b = las_bytes(spec, pts);
    b[25] = 9;
    expect_read_error(write_scratch_file("version.las", b), "version 1.0 to 1.4");
  }
}

// Formats with RGB whose writers never filled it (every channel 0) are read as if they had none; one
// coloured record among the probed ones keeps the colours, zeros included.
TEST(LasReader, UnfilledColoursAreNoColours) {
  LasSpec spec;
  spec.format = 2;
  spec.record_length = 26;
  std::vector<LasPoint> pts;
  for (int i = 0; i < 50; ++i) pts.push_back({i, 2 * i, 3 * i});
  auto src = ps::open_point_source(write_scratch_file("unfilled.las", las_bytes(spec, pts)));
  EXPECT_FALSE(src->info().has_colors);
  PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 50u);
  EXPECT_TRUE(p.colors.empty());
  EXPECT_EQ(p.positions[49], glm::dvec3(49 * 0.01, 98 * 0.01, 147 * 0.01));

  pts[20].b = 7;  // one blue channel: 8-bit colours, every other record black
  src = ps::open_point_source(write_scratch_file("one_coloured.las", las_bytes(spec, pts)));
  EXPECT_TRUE(src->info().has_colors);
  p = ps::read_all(*src);
  ASSERT_EQ(p.colors.size(), 50u);
  EXPECT_EQ(p.colors[20], glm::u8vec3(0, 0, 7));
  EXPECT_EQ(p.colors[21], glm::u8vec3(0, 0, 0));
}

// A LAS 1.4 header may declare up to 2^64 - 1 points. The colour-depth probe computed record offsets
// from that count unchecked: with this count and record length the second probe's offset wrapped to
// 2 bytes before the stream's buffer (read there, the bytes "LA" of the signature, 0x414c > 255, made
// the probe call the colours 16-bit and scale 10, 20, 30 down to 0). The file holds one record.
TEST(LasReader, HugeDeclaredCountReadsOnlyWhatTheFileHolds) {
  LasSpec s;
  s.minor = 4;
  s.format = 2;
  s.record_length = 5209;
  s.count = 14505253162970689536ull;  // 4096 * step + 0, step * 5209 = 2^64 - 397
  const std::string path = write_scratch_file("huge_count.las", las_bytes(s, {{1, 2, 3, 10, 20, 30}}));
  auto src = ps::open_point_source(path);
  EXPECT_EQ(src->info().declared_count, 14505253162970689536ull);
  EXPECT_EQ(src->info().plausible_count, 1u);
  PointSet batch;
  ASSERT_EQ(src->read(batch, 1), 1u);
  EXPECT_EQ(batch.colors[0], glm::u8vec3(10, 20, 30));  // 8-bit colours, as the one record shows
  expect_input_error([&] { src->read(batch, 10); }, path, "file ends after 1 of 14505253162970689536 points");
}

// An integer colour property whose ASCII value is "nan" or "inf": std::clamp passes NaN through and its
// cast to uint8 is undefined. Such a value is not an integer: a clear error at its column.
TEST(PlyReader, NonFiniteIntegerValueRejected) {
  for (const char* bad : {"nan", "inf", "-inf"}) {
    const std::string text = std::string("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n") +
                             "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n" +
                             "end_header\n0 0 0 1 2 3\n1 1 1 " + bad + " 2 3\n";
    const std::string path = write_scratch_file("nan_color.ply", text);
    const InputError e = expect_input_error([&] { read_path(path); }, path,
                                            "expected an integer for property 'red' of vertex 1, found a non-finite number");
    EXPECT_EQ(e.line(), 12u);
    EXPECT_EQ(e.offset(), text.rfind(bad));
  }
}

// A header promising 2^40 vertices with two in the file: the count a caller may reserve for is two
// (it was min(count, 2^24): 650 MB reserved for a 200-byte file), and reading reports the truncation.
TEST(PlyReader, LyingCountIsNotTrustedForMemory) {
  for (Fmt f : {Fmt::LE, Fmt::Ascii}) {
    Elem v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {{1, 2, 3}, {4, 5, 6}}, 1ull << 40};
    const std::string path = write_scratch_file(ext_name(f), ply_bytes(f, {v}));
    auto src = ps::open_point_source(path);
    EXPECT_EQ(src->info().declared_count, 1ull << 40);
    // Binary: 12 bytes per record, 24 bytes of data. ASCII: at least 2 bytes per value (a digit and a
    // separator), and the data is "1 2 3 \n4 5 6 \n": 14 bytes, room for 14 / 6 = 2 records.
    EXPECT_EQ(src->info().plausible_count, 2u);
    expect_input_error([&] { ps::read_all(*src); }, path, "file ends after 2 of 1099511627776 vertices");
  }
}

// ---- dispatch -----------------------------------------------------------------------------------

TEST(OpenPointSource, UnknownExtensionAndMissingFile) {
  const std::string path = write_scratch_file("points.txt", "1,2,3\n");
  expect_input_error([&] { ps::open_point_source(path); }, path, "unknown input format");
  const std::string none = scratch_for_test("does_not_exist.ply");
  expect_input_error([&] { ps::open_point_source(none); }, none, "No such file or directory");
  const std::string dir = scratch_for_test("a_directory.xyz");
  std::filesystem::create_directories(dir);
  expect_input_error([&] { read_path(dir); }, dir, "directory");
}

// ---- real data (tools/fetch-data.sh) ------------------------------------------------------------

TEST(RealData, BuildingPlyAsciiWithNormals) {
  const std::string path = data_file("/cgal/data/points_3/building.ply");
  ASSERT_TRUE(have_data(path));
  auto src = ps::open_point_source(path);
  EXPECT_EQ(src->info().format, "ply-ascii");
  EXPECT_TRUE(src->info().has_normals);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 100000u);
  EXPECT_EQ(p.positions[0], glm::dvec3(8.19821f, -21.7553f, 7.88123f));
  EXPECT_EQ(p.positions.back(), glm::dvec3(-5.53341f, 20.6638f, 10.8803f));
  EXPECT_EQ(p.normals[0], glm::vec3(0, 0, 1));
  for (const auto& n : p.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  EXPECT_EQ(src->stats().normals_invalid, 0u);
}

TEST(RealData, B9TrainingBinaryDoubleAndColours) {
  const std::string path = data_file("/cgal/data/points_3/b9_training.ply");
  ASSERT_TRUE(have_data(path));
  auto src = ps::open_point_source(path);
  EXPECT_EQ(src->info().format, "ply-binary-le");
  EXPECT_FALSE(src->info().has_normals);
  EXPECT_TRUE(src->info().has_colors);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 22300u);
  EXPECT_EQ(p.positions[0], glm::dvec3(596732.4375, 243629.125, 76.761650085449219));
  EXPECT_EQ(p.positions.back(), glm::dvec3(596697.8125, 243629.640625, 88.838973999023438));
}

TEST(RealData, FandiskOffSampled) {
  const std::string path = data_file("/cgal/data/meshes/fandisk.off");
  ASSERT_TRUE(have_data(path));
  ps::MeshSampling sampling;
  sampling.samples = 20000;
  auto src = ps::open_point_source(path, sampling);
  EXPECT_EQ(src->info().format, "mesh-off");
  const PointSet p = ps::read_all(*src);
  EXPECT_EQ(p.size(), 20000u);
  for (const auto& n : p.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
}

TEST(RealData, UrbanLas12Format3) {
  const std::string path = data_file("/cgal/examples/Point_set_processing_3/data/urban.las");
  ASSERT_TRUE(have_data(path));
  auto src = ps::open_point_source(path);
  EXPECT_EQ(src->info().declared_count, 13511u);
  // Point format 3, but the RGB of all 13,511 records is 0 (counted with a script reading the records at
  // offset 28): read without colours, not as a black scan.
  EXPECT_FALSE(src->info().has_colors);
  const PointSet p = ps::read_all(*src);
  ASSERT_EQ(p.size(), 13511u);
  EXPECT_NEAR(p.positions[0].x, 548966.43899999699, 1e-9);
  EXPECT_NEAR(p.positions[0].y, 4177000.097999962, 1e-9);
  EXPECT_NEAR(p.positions[0].z, 189.728999978958, 1e-9);
  EXPECT_NEAR(p.positions.back().x, 548877.4859999842, 1e-9);
  EXPECT_NEAR(p.positions.back().z, 193.15699998011999, 1e-9);
}

}  // namespace
