// Mesh files; polygons are fan-triangulated, concave ones cut into ears (triangulate_concave):
// - OFF (Geomview): "[ST][C][N]OFF" header (optionally followed by the counts on the same line), then
//   "nv nf ne", nv vertex lines "x y z [nx ny nz] [r g b [a]] [s t]" and nf face lines "n i0 .. in-1
//   [colour]"; '#' starts a comment. Colours with a '.' are in [0, 1], otherwise 0-255. The 4D and
//   nD variants and "OFF BINARY" are rejected.
// - OBJ (Wavefront): "v x y z [w] [r g b]" and "f i[/t][/n] ..." with 1-based or negative (relative)
//   indices; every other statement (vn, vt, g, o, s, usemtl, l, ...) is ignored.
// - PLY: the vertex element's x, y, z (and red, green, blue) and the face element's vertex_indices (or
//   vertex_index) list; other elements and properties are skipped.
#include "io/byte_stream.h"
#include "io/mesh.h"
#include "io/ply_format.h"
#include "io/point_emit.h"
#include "io/text_scan.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace ps {
namespace {

using detail::ByteStream;
using detail::LineCursor;

constexpr std::uint64_t kMaxVertices = std::numeric_limits<std::uint32_t>::max();

// Polygons of more than three vertices, fan-triangulated as read (their n - 2 triangles from
// first_triangle on), so that a concave one can be triangulated again once every vertex is known.
struct Polygons {
  std::vector<std::size_t> first_triangle, begin;  // begin: into vertices
  std::vector<std::uint32_t> vertices;
};

void add_polygon(Mesh& mesh, const std::vector<std::uint32_t>& poly, Polygons& polygons) {
  if (poly.size() > 3) {
    polygons.first_triangle.push_back(mesh.triangles.size());
    polygons.begin.push_back(polygons.vertices.size());
    polygons.vertices.insert(polygons.vertices.end(), poly.begin(), poly.end());
  }
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) mesh.triangles.push_back({poly[0], poly[i], poly[i + 1]});
}

// A fan covers a polygon only when it is convex: an L-shaped face became a filled square with a flap.
// Each concave polygon (in the plane of its Newell normal) is cut into ears instead, n - 2 triangles in
// place of the fan's, with the polygon's orientation. One that no ear clipping can take apart (it crosses
// itself) keeps the fan. Convex ones, and so every triangle mesh, are left exactly as read.
void triangulate_concave(Mesh& mesh, const Polygons& polygons) {
  std::vector<glm::dvec2> q;
  std::vector<std::size_t> left;
  std::vector<std::array<std::uint32_t, 3>> ears;
  for (std::size_t p = 0; p < polygons.begin.size(); ++p) {
    const std::size_t b = polygons.begin[p];
    const std::size_t e = p + 1 < polygons.begin.size() ? polygons.begin[p + 1] : polygons.vertices.size();
    const std::size_t n = e - b;
    const std::uint32_t* v = &polygons.vertices[b];
    auto at = [&](std::size_t i) { return mesh.vertices[v[i]]; };
    glm::dvec3 normal(0.0);  // Newell's
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3 a = at(i) - at(0), c = at((i + 1) % n) - at(0);
      normal += glm::cross(a, c);
    }
    const double len = glm::length(normal);
    if (!(len > 0.0) || !std::isfinite(len)) continue;
    normal /= len;
    const glm::dvec3 u = glm::normalize(std::abs(normal.x) < 0.9 ? glm::cross(normal, glm::dvec3(1, 0, 0))
                                                                 : glm::cross(normal, glm::dvec3(0, 1, 0)));
    const glm::dvec3 w = glm::cross(normal, u);
    q.resize(n);
    for (std::size_t i = 0; i < n; ++i) q[i] = {glm::dot(at(i) - at(0), u), glm::dot(at(i) - at(0), w)};
    auto turn = [&](std::size_t a, std::size_t c, std::size_t d) {  // > 0: a, c, d counter-clockwise
      const glm::dvec2 x = q[c] - q[a], y = q[d] - q[a];
      return x.x * y.y - x.y * y.x;
    };
    bool convex = true;
    for (std::size_t i = 0; i < n && convex; ++i) convex = turn(i, (i + 1) % n, (i + 2) % n) >= 0.0;
    if (convex) continue;
    left.resize(n);
    for (std::size_t i = 0; i < n; ++i) left[i] = i;
    ears.clear();
    while (left.size() > 3) {
      const std::size_t m = left.size();
      bool clipped = false;
      for (std::size_t k = 0; k < m && !clipped; ++k) {
        const std::size_t a = left[(k + m - 1) % m], c = left[k], d = left[(k + 1) % m];
        if (!(turn(a, c, d) > 0.0)) continue;  // a reflex (or flat) corner is no ear
        bool empty = true;
        for (std::size_t t = 0; t < m && empty; ++t) {
          const std::size_t o = left[t];
          if (o == a || o == c || o == d) continue;
          empty = !(turn(a, c, o) >= 0.0 && turn(c, d, o) >= 0.0 && turn(d, a, o) >= 0.0);
        }
        if (!empty) continue;
        ears.push_back({v[a], v[c], v[d]});
        left.erase(left.begin() + std::ptrdiff_t(k));
        clipped = true;
      }
      if (!clipped) break;  // it crosses itself: no ear left
    }
    if (left.size() != 3) continue;
    ears.push_back({v[left[0]], v[left[1]], v[left[2]]});
    std::copy(ears.begin(), ears.end(), mesh.triangles.begin() + std::ptrdiff_t(polygons.first_triangle[p]));
  }
}

std::string describe_index(double x) {
  if (x == std::floor(x) && std::abs(x) < 1e18) return std::to_string(std::int64_t(x));
  return std::to_string(x);
}

// ---- OFF ----------------------------------------------------------------------------------------

class OffParser {
 public:
  explicit OffParser(const std::string& path) : in_(path) {}

  Mesh parse() {
    std::string_view line;
    if (!content_line(line)) in_.fail_at(0, 1, "expected an OFF header, found an empty file");
    LineCursor c(line);
    parse_keyword(c);
    if (c.at_end()) {
      if (!content_line(line)) fail_end("the vertex, face and edge counts");
      c = LineCursor(line);
    }
    std::int64_t nv = 0, nf = 0, ne = 0;
    if (!c.integer(nv) || !c.integer(nf) || nv < 0 || nf < 0)
      fail(c, "expected the vertex and face counts, found " + detail::describe_token(c.peek_token()));
    static_cast<void>(c.integer(ne));  // the edge count is optional and unused
    if (std::uint64_t(nv) > kMaxVertices) fail(c, "expected at most 2^32-1 vertices");

    Mesh mesh;
    Polygons polygons;
    // A vertex line holds at least "0 0 0\n": reserve no more than the rest of the file can hold.
    mesh.vertices.reserve(std::size_t(std::min<std::uint64_t>(std::uint64_t(nv), in_.bytes_left() / 6)));
    if (colors_) mesh.colors.reserve(mesh.vertices.capacity());
    if (normals_) mesh.vertex_normals.reserve(mesh.vertices.capacity());
    for (std::int64_t i = 0; i < nv; ++i) {
      if (!content_line(line))
        fail_end("file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices", false);
      c = LineCursor(line);
      glm::dvec3 p, n;
      for (int k = 0; k < 3; ++k) number(c, p[k], "a vertex coordinate");
      if (normals_)
        for (int k = 0; k < 3; ++k) number(c, n[k], "a vertex normal component");
      mesh.vertices.push_back(p);
      if (normals_) mesh.vertex_normals.push_back(detail::unit_or_zero(n));
      if (colors_) mesh.colors.push_back(color(c));
    }
    std::vector<std::uint32_t> poly;
    for (std::int64_t i = 0; i < nf; ++i) {
      if (!content_line(line))
        fail_end("file ends after " + std::to_string(i) + " of " + std::to_string(nf) + " faces", false);
      c = LineCursor(line);
      std::int64_t n = 0;
      const std::string_view count = c.peek_token();
      if (!c.integer(n) || n < 3)
        fail_col(0, "expected a face's vertex count (at least 3), found " + detail::describe_token(count));
      poly.clear();
      for (std::int64_t k = 0; k < n; ++k) {
        std::int64_t idx = 0;
        const std::size_t col = c.column();
        if (!c.integer(idx))
          fail(c, "expected " + std::to_string(n) + " vertex indices, found " + detail::describe_token(c.peek_token()));
        if (idx < 0 || idx >= nv)
          fail_col(col, "vertex index " + std::to_string(idx) + " out of range (" + std::to_string(nv) + " vertices)");
        poly.push_back(std::uint32_t(idx));
      }
      add_polygon(mesh, poly, polygons);
    }
    triangulate_concave(mesh, polygons);
    return mesh;
  }

 private:
  // The next line that holds anything but blanks and a comment; the comment is cut off.
  bool content_line(std::string_view& line) {
    while (in_.next_line(line)) {
      const auto hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
      if (!LineCursor(line).at_end()) return true;
    }
    return false;
  }

  void parse_keyword(LineCursor& c) {
    const std::string_view key = c.token();
    std::string_view prefix = key;
    if (key.size() < 3 || key.substr(key.size() - 3) != "OFF")
      fail_col(0, "expected an OFF header ('OFF', 'COFF', 'NOFF', ...), found " + detail::describe_token(key));
    prefix.remove_suffix(3);
    if (prefix.substr(0, 2) == "ST") prefix.remove_prefix(2);
    if (!prefix.empty() && prefix.front() == 'C') colors_ = true, prefix.remove_prefix(1);
    if (!prefix.empty() && prefix.front() == 'N') normals_ = true, prefix.remove_prefix(1);
    if (!prefix.empty())
      fail_col(0, "expected an OFF header ('OFF', 'COFF', 'NOFF', ...), found " + detail::describe_token(key) +
                      " (4D and nD OFF are not supported)");
    if (c.peek_token() == "BINARY") fail(c, "binary OFF is not supported");
  }

  void number(LineCursor& c, double& v, const char* what) {
    if (!c.number(v)) fail(c, std::string("expected ") + what + ", found " + detail::describe_token(c.peek_token()));
  }

  glm::u8vec3 color(LineCursor& c) {
    glm::dvec3 rgb;
    bool real = false;
    for (int k = 0; k < 3; ++k) {
      real = real || c.peek_token().find_first_of(".eE") != std::string_view::npos;
      number(c, rgb[k], "a vertex colour component");
    }
    glm::u8vec3 out;
    for (int k = 0; k < 3; ++k)
      out[k] = real ? detail::unit_to_8bit(rgb[k]) : detail::unit_to_8bit(rgb[k] / 255.0);
    return out;
  }

  [[noreturn]] void fail(const LineCursor& c, const std::string& what) const { fail_col(c.column(), what); }
  [[noreturn]] void fail_col(std::size_t col, const std::string& what) const {
    in_.fail_at(in_.line_offset() + col, in_.line(), what);
  }
  [[noreturn]] void fail_end(const std::string& what, bool prefix_expected = true) const {
    in_.fail_at(in_.file_size(), in_.line(), prefix_expected ? "expected " + what + ", found the end of the file" : what);
  }

  ByteStream in_;
  bool colors_ = false;
  bool normals_ = false;
};

// ---- OBJ ----------------------------------------------------------------------------------------

Mesh read_obj(const std::string& path) {
  ByteStream in(path);
  Mesh mesh;
  Polygons polygons;
  std::vector<glm::u8vec3> colors;  // one per vertex once any vertex has a colour
  std::uint64_t colored = 0;
  std::vector<std::uint32_t> poly;
  std::uint64_t forward_max = 0, forward_line = 0, forward_offset = 0;  // largest not-yet-defined index
  std::string_view line;
  const auto fail = [&](const LineCursor& c, const std::string& what) {
    in.fail_at(in.line_offset() + c.column(), in.line(), what);
  };
  while (in.next_line(line)) {
    LineCursor c(line);
    const std::string_view key = c.token();
    if (key == "v") {
      glm::dvec3 p;
      for (int k = 0; k < 3; ++k)
        if (!c.number(p[k])) fail(c, "expected 3 vertex coordinates, found " + detail::describe_token(c.peek_token()));
      double extra[4];
      int n = 0;
      while (n < 4 && c.number(extra[n])) ++n;
      if (mesh.vertices.size() >= kMaxVertices) fail(c, "expected at most 2^32-1 vertices");
      mesh.vertices.push_back(p);
      if (n == 3 || n == 4) {  // "r g b" or "w r g b"
        const double* rgb = extra + (n - 3);
        colors.resize(mesh.vertices.size() - 1, glm::u8vec3(128));
        colors.emplace_back(detail::unit_to_8bit(rgb[0]), detail::unit_to_8bit(rgb[1]), detail::unit_to_8bit(rgb[2]));
        ++colored;
      }
    } else if (key == "f") {
      poly.clear();
      const auto nv = std::int64_t(mesh.vertices.size());
      for (;;) {
        const std::size_t col = (c.skip_blanks(), c.column());
        const std::string_view tok = c.token();
        if (tok.empty() || tok.front() == '#') break;
        const std::string_view first = tok.substr(0, tok.find('/'));
        std::int64_t idx = 0;
        LineCursor ic(first);
        if (!ic.integer(idx) || idx == 0)
          in.fail_at(in.line_offset() + col, in.line(),
                     "expected a vertex index (1-based, or negative for relative), found " + detail::describe_token(tok));
        const std::int64_t resolved = idx < 0 ? nv + idx : idx - 1;
        if (resolved < 0 || resolved >= std::int64_t(kMaxVertices))
          in.fail_at(in.line_offset() + col, in.line(),
                     "vertex index " + std::to_string(idx) + " out of range (" + std::to_string(nv) + " vertices so far)");
        // The first forward reference counts even when it is vertex 1 (forward_max 0 is "none yet" too).
        if (resolved >= nv && (forward_line == 0 || std::uint64_t(resolved) > forward_max)) {
          forward_max = std::uint64_t(resolved);
          forward_line = in.line();
          forward_offset = in.line_offset() + col;
        }
        poly.push_back(std::uint32_t(resolved));
      }
      if (poly.size() < 3) fail(c, "expected at least 3 vertices in a face, found " + std::to_string(poly.size()));
      add_polygon(mesh, poly, polygons);
    }
  }
  if (forward_line && forward_max >= mesh.vertices.size())
    in.fail_at(forward_offset, forward_line,
               "vertex index " + std::to_string(forward_max + 1) + " out of range (" +
                   std::to_string(mesh.vertices.size()) + " vertices)");
  if (colored > 0 && colored == mesh.vertices.size()) mesh.colors = std::move(colors);
  triangulate_concave(mesh, polygons);
  return mesh;
}

// ---- PLY ----------------------------------------------------------------------------------------

Mesh read_ply_mesh(const std::string& path) {
  ByteStream in(path);
  const detail::PlyHeader header = detail::read_ply_header(in);
  const int v = header.find("vertex");
  const int f = header.find("face");
  if (v < 0) in.fail_at(header.data_offset, header.data_line - 1, "expected an element 'vertex' in the PLY header");
  const detail::PlyElement& vertex = header.elements[std::size_t(v)];
  const int list = f < 0 ? -1 : detail::ply_face_index_property(header.elements[std::size_t(f)]);
  if (list < 0)
    in.fail_at(header.data_offset, header.data_line - 1,
               "expected an element 'face' with a 'vertex_indices' list (not a PLY mesh)");
  if (vertex.count > kMaxVertices) in.fail_at(vertex.header_offset, vertex.header_line, "expected at most 2^32-1 vertices");
  std::vector<int> vslots(vertex.properties.size(), -1);
  for (const char* name : {"x", "y", "z"}) {
    const int i = vertex.find(name);
    if (i < 0 || vertex.properties[std::size_t(i)].is_list)
      in.fail_at(vertex.header_offset, vertex.header_line, std::string("expected a scalar vertex property '") + name + "'");
    vslots[std::size_t(i)] = int(name[0] - 'x');
  }
  const int rgb[3] = {vertex.find("red"), vertex.find("green"), vertex.find("blue")};
  const bool colors = rgb[0] >= 0 && rgb[1] >= 0 && rgb[2] >= 0 && !vertex.properties[std::size_t(rgb[0])].is_list &&
                      !vertex.properties[std::size_t(rgb[1])].is_list && !vertex.properties[std::size_t(rgb[2])].is_list;
  detail::PlyType color_types[3] = {};
  if (colors)
    for (int k = 0; k < 3; ++k) {
      vslots[std::size_t(rgb[k])] = 3 + k;
      color_types[k] = vertex.properties[std::size_t(rgb[k])].type;
    }

  Mesh mesh;
  Polygons polygons;
  std::vector<double> items;
  std::vector<std::uint32_t> poly;
  for (std::size_t e = 0; e < header.elements.size(); ++e) {
    if (int(e) == v) {
      detail::PlyElementReader r(in, header, e, vslots);
      mesh.vertices.reserve(std::size_t(r.plausible_remaining()));
      double val[6] = {0, 0, 0, 0, 0, 0};
      while (r.remaining()) {
        r.read(val);
        mesh.vertices.emplace_back(val[0], val[1], val[2]);
        if (colors) {
          glm::u8vec3 c;
          for (int k = 0; k < 3; ++k) c[k] = detail::ply_color_channel(val[3 + k], color_types[k]);
          mesh.colors.push_back(c);
        }
      }
    } else if (int(e) == f) {
      detail::PlyElementReader r(in, header, e, {}, list);
      while (r.remaining()) {
        r.read(nullptr, &items);
        if (items.size() < 3)
          in.fail_at(r.record_offset(), r.record_line(),
                     "expected at least 3 vertex indices in a face, found " + std::to_string(items.size()));
        poly.clear();
        for (double x : items) {
          if (!(x >= 0.0 && x < double(vertex.count)) || x != std::floor(x))
            in.fail_at(r.record_offset(), r.record_line(),
                       "vertex index " + describe_index(x) + " out of range (" + std::to_string(vertex.count) +
                           " vertices)");
          poly.push_back(std::uint32_t(x));
        }
        add_polygon(mesh, poly, polygons);
      }
    } else if (e > std::size_t(std::max(v, f))) {
      break;  // nothing after the vertex and face elements matters
    } else {
      detail::PlyElementReader(in, header, e, {}).skip_all();
    }
  }
  triangulate_concave(mesh, polygons);
  return mesh;
}

}  // namespace

Mesh read_mesh(const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".off") return OffParser(path).parse();
  if (ext == ".obj") return read_obj(path);
  if (ext == ".ply") return read_ply_mesh(path);
  throw InputError(path, 0, 0, "unknown mesh format '" + ext + "' (expected .off, .obj or .ply)");
}

}  // namespace ps
