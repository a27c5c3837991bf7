// The store's binary formats (docs/FORMAT.md): little-endian fixed records, CRC-32 checksums, atomic writes.
#include "io/store_format.h"
#include "io/little_endian.h"

#include <zlib.h>

#include "geom/morton.h"
#include "io/input_error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace ps {
namespace {

// Fields in little-endian order whatever the host (io/little_endian.h).
template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  append_le(out, v);
}

template <class T>
T get(const std::uint8_t* p) {
  return load_le<T>(p);
}

constexpr char kMagic[8] = {'P', 'S', 'H', 'I', 'E', 'R', '0', '1'};

// The float f nearest to v - base, stepped outwards (down for a minimum, up for a maximum) until
// base + double(f) is on the far side of v: decoding in double then never cuts into the box.
float relative_outward(double v, double base, bool down) {
  float f = float(v - base);
  if (down)
    while (base + double(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  else
    while (base + double(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// Decodes `bytes` of records; errors name `source` and the offset `first` + the record's offset.
std::vector<NodeRecord> decode_records(const std::uint8_t* bytes, std::size_t size, const std::string& source,
                                       const StoreCube& cube, std::uint64_t first) {
  if (size % kNodeRecordBytes)
    throw InputError(source, first + size, 0,
                     "a whole number of " + std::to_string(kNodeRecordBytes) + "-byte node records");
  std::vector<NodeRecord> out(size / kNodeRecordBytes);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::uint8_t* p = bytes + i * kNodeRecordBytes;
    NodeRecord& n = out[i];
    n.key.level = p[0];
    n.child_mask = p[1];
    n.key.x = get<std::uint32_t>(p + 4);
    n.key.y = get<std::uint32_t>(p + 8);
    n.key.z = get<std::uint32_t>(p + 12);
    n.file = get<std::uint32_t>(p + 16);
    n.offset = get<std::uint64_t>(p + 20);
    n.splat_count = get<std::uint32_t>(p + 28);
    n.checksum = get<std::uint32_t>(p + 32);
    n.geometric_error = get<float>(p + 36);
    n.spacing = get<float>(p + 40);
    for (std::size_t o = 0; o < 8; ++o) n.octant_count[o] = get<std::uint32_t>(p + 48 + 4 * o);
    const std::uint32_t cells = n.key.level < 32 ? (1u << n.key.level) : 0u;
    if (n.key.level > 31 || n.key.x >= cells || n.key.y >= cells || n.key.z >= cells)
      throw InputError(source, first + i * kNodeRecordBytes, 0, "a node key inside its level's grid");
    const glm::dvec3 base = cube.box(n.key).min;
    for (int k = 0; k < 3; ++k) {
      n.bounds.min[k] = base[k] + double(get<float>(p + 80 + 4 * k));
      n.bounds.max[k] = base[k] + double(get<float>(p + 92 + 4 * k));
    }
  }
  return out;
}

}  // namespace

bool NodeKey::operator<(const NodeKey& o) const {
  if (level != o.level) return level < o.level;
  // morton_code(x, y, z) < morton_code(o.x, o.y, o.z) without interleaving (Chan's comparison): the
  // coordinate whose XOR has the highest set bit decides, z before y before x at equal bits (z's bit is the
  // most significant of each triple). Same 21 bits as morton_code.
  constexpr std::uint32_t kMask = 0x1fffffu;
  const std::uint32_t a[3] = {x & kMask, y & kMask, z & kMask}, b[3] = {o.x & kMask, o.y & kMask, o.z & kMask};
  auto msb_less = [](std::uint32_t p, std::uint32_t q) { return p < q && p < (p ^ q); };
  int axis = 2;
  std::uint32_t top = a[2] ^ b[2];
  for (int k = 1; k >= 0; --k)
    if (msb_less(top, a[k] ^ b[k])) axis = k, top = a[k] ^ b[k];
  return a[axis] < b[axis];
}

std::string NodeKey::name() const {
  return "L" + std::to_string(level) + "-" + std::to_string(x) + "-" + std::to_string(y) + "-" + std::to_string(z);
}

Bounds StoreCube::box(const NodeKey& k) const {
  const double s = size / double(1ull << k.level);
  Bounds b;
  b.min = origin + s * glm::dvec3(k.x, k.y, k.z);
  b.max = b.min + glm::dvec3(s);
  return b;
}

NodeKey StoreCube::key_at(const glm::dvec3& p, int level) const {
  const double cells = double(1ull << level);
  const glm::dvec3 q = (p - origin) / size * cells;
  auto cell = [&](double v) { return std::uint32_t(std::clamp(std::floor(v), 0.0, cells - 1.0)); };
  return {std::uint8_t(level), cell(q.x), cell(q.y), cell(q.z)};
}

std::uint32_t crc32(const void* data, std::size_t bytes, std::uint32_t crc) {
  // zlib's (uInt lengths: long buffers in pieces).
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = crc;
  while (bytes > 0) {
    const auto n = uInt(std::min<std::size_t>(bytes, std::size_t(1) << 30));
    c = ::crc32(c, p, n);
    p += n;
    bytes -= n;
  }
  return std::uint32_t(c);
}

std::vector<std::uint8_t> encode_node_records(const std::vector<NodeRecord>& nodes, const StoreCube& cube) {
  std::vector<std::uint8_t> out;
  out.reserve(nodes.size() * kNodeRecordBytes);
  for (const NodeRecord& n : nodes) {
    put<std::uint8_t>(out, n.key.level);
    put<std::uint8_t>(out, n.child_mask);
    put<std::uint16_t>(out, 0);
    put<std::uint32_t>(out, n.key.x);
    put<std::uint32_t>(out, n.key.y);
    put<std::uint32_t>(out, n.key.z);
    put<std::uint32_t>(out, n.file);
    put<std::uint64_t>(out, n.offset);
    put<std::uint32_t>(out, n.splat_count);
    put<std::uint32_t>(out, n.checksum);
    put<float>(out, n.geometric_error);
    put<float>(out, n.spacing);
    put<std::uint32_t>(out, 0);  // reserved
    for (std::uint32_t c : n.octant_count) put<std::uint32_t>(out, c);
    const glm::dvec3 base = cube.box(n.key).min;
    const bool empty = n.splat_count == 0;
    for (int i = 0; i < 3; ++i) put<float>(out, empty ? 0.0f : relative_outward(n.bounds.min[i], base[i], true));
    for (int i = 0; i < 3; ++i) put<float>(out, empty ? 0.0f : relative_outward(n.bounds.max[i], base[i], false));
  }
  return out;
}

std::vector<NodeRecord> decode_node_records(const std::vector<std::uint8_t>& bytes, const std::string& source,
                                            const StoreCube& cube) {
  return decode_records(bytes.data(), bytes.size(), source, cube, 0);
}

void write_hierarchy(const std::string& path, const std::vector<NodeRecord>& nodes, const StoreCube& cube) {
  std::vector<std::uint8_t> out(kMagic, kMagic + 8);
  put<std::uint32_t>(out, kStoreFormatVersion);
  put<std::uint32_t>(out, std::uint32_t(nodes.size()));
  const std::vector<std::uint8_t> body = encode_node_records(nodes, cube);
  out.insert(out.end(), body.begin(), body.end());
  put<std::uint32_t>(out, crc32(body.data(), body.size()));
  write_file_atomic(path, out.data(), out.size());
}

std::vector<NodeRecord> read_hierarchy(const std::string& path, const StoreCube& cube) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  if (bytes.size() < kHierarchyHeaderBytes + 4 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw InputError(path, 0, 0, "a phongsplat hierarchy file (magic PSHIER01)");
  if (get<std::uint32_t>(bytes.data() + 8) != kStoreFormatVersion)
    throw InputError(path, 8, 0, "store format version " + std::to_string(kStoreFormatVersion));
  const std::uint64_t count = get<std::uint32_t>(bytes.data() + 12);
  if (bytes.size() != kHierarchyHeaderBytes + count * kNodeRecordBytes + 4)
    throw InputError(path, bytes.size(), 0, std::to_string(count) + " node records and a checksum");
  const std::uint8_t* body = bytes.data() + kHierarchyHeaderBytes;
  const std::size_t body_bytes = bytes.size() - kHierarchyHeaderBytes - 4;
  if (crc32(body, body_bytes) != get<std::uint32_t>(bytes.data() + bytes.size() - 4))
    throw InputError(path, bytes.size() - 4, 0, "a matching CRC-32 of the node records (the file is corrupt)");
  return decode_records(body, body_bytes, path, cube, kHierarchyHeaderBytes);
}

void append_raw_points(std::vector<std::uint8_t>& out, const PointSet& points, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    const glm::dvec3& p = points.positions[i];
    put<double>(out, p.x), put<double>(out, p.y), put<double>(out, p.z);
    const glm::vec3 n = points.has_normals() ? points.normals[i] : glm::vec3(0.0f);
    put<float>(out, n.x), put<float>(out, n.y), put<float>(out, n.z);
    const glm::u8vec3 c = points.has_colors() ? points.colors[i] : glm::u8vec3(0);
    out.insert(out.end(), {c.x, c.y, c.z, std::uint8_t(points.has_colors() ? 1 : 0)});
  }
}

namespace {

// The length of an open regular file, or 0 when it is not one (a pipe, a device) or fstat fails: a size
// to reserve, never a promise (the readers read on to the end).
std::size_t regular_file_length(std::FILE* f) {
  struct stat st{};
  return ::fstat(::fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0 ? std::size_t(st.st_size) : 0;
}

// Appends the n records at `data` to `out` (positions and normals) and `colors` (every record's bytes);
// returns whether any record has the colour flag.
bool append_decoded(const std::uint8_t* data, std::size_t n, PointSet& out, std::vector<glm::u8vec3>& colors) {
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = data + i * kRawPointBytes;
    out.positions.push_back({get<double>(p), get<double>(p + 8), get<double>(p + 16)});
    out.normals.push_back({get<float>(p + 24), get<float>(p + 28), get<float>(p + 32)});
    colors.push_back({p[36], p[37], p[38]});
    any = any || (p[39] & 1);
  }
  return any;
}

}  // namespace

PointSet decode_raw_points(const std::uint8_t* data, std::size_t bytes) {
  const std::size_t n = bytes / kRawPointBytes;
  PointSet out;
  std::vector<glm::u8vec3> colors;
  out.positions.reserve(n);
  out.normals.reserve(n);
  colors.reserve(n);
  if (append_decoded(data, n, out, colors)) out.colors = std::move(colors);
  return out;
}

PointSet read_raw_points(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path, 0, 0, std::string("a readable file (") + std::strerror(errno) + ")");
  PointSet out;
  std::vector<glm::u8vec3> colors;
  if (const std::size_t n = regular_file_length(f) / kRawPointBytes) {
    out.positions.reserve(n);
    out.normals.reserve(n);
    colors.reserve(n);
  }
  constexpr std::size_t kBlock = 16384;  // records per read: 640 KiB
  std::vector<std::uint8_t> block(kBlock * kRawPointBytes);
  std::size_t held = 0, offset = 0;  // bytes of a partial record carried over; bytes read so far
  bool any = false;
  for (;;) {
    const std::size_t got = std::fread(block.data() + held, 1, block.size() - held, f);
    if (got == 0) break;
    offset += got;
    held += got;
    const std::size_t whole = held / kRawPointBytes;
    any = append_decoded(block.data(), whole, out, colors) || any;
    std::memmove(block.data(), block.data() + whole * kRawPointBytes, held - whole * kRawPointBytes);
    held -= whole * kRawPointBytes;
  }
  const bool bad = std::ferror(f);
  std::fclose(f);
  if (bad) throw InputError(path, offset, 0, "a readable file (read error)");
  if (any) out.colors = std::move(colors);
  return out;
}

std::vector<std::uint8_t> read_file_bytes(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path, 0, 0, std::string("a readable file (") + std::strerror(errno) + ")");
  // Sized by the file's length up front and read into place: growing by 64 KiB reads reallocated and
  // copied the bytes about twice over (8% of a chunk build went there). A file that grows while read
  // is read to its end all the same; a pipe or a special file (length 0) the same way.
  std::vector<std::uint8_t> out;
  out.resize(regular_file_length(f));
  out.resize(std::fread(out.data(), 1, out.size(), f));
  std::uint8_t buf[1 << 16];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) out.insert(out.end(), buf, buf + got);
  const bool bad = std::ferror(f);
  std::fclose(f);
  if (bad) throw InputError(path, out.size(), 0, "a readable file (read error)");
  return out;
}

}  // namespace ps
