// A writer of LAS 1.2-1.4 files, byte by byte from the ASPRS specification (header fields at their
// documented offsets, point records of formats 0-3 and 6-8 with their RGB at the documented offsets), for
// tests of the LAS reader and of builds from folders of LAS tiles. Header bounds are left zero.
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace ps::test {

template <class T>
void put(std::string& out, T v, bool big_endian = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

struct LasPoint {
  std::int32_t x, y, z;
  std::uint16_t r = 0, g = 0, b = 0;
};

struct LasSpec {
  int minor = 2;
  int format = 0;
  int record_length = 20;
  std::uint32_t vlr_bytes = 0;  // padding between the header and the points
  std::optional<std::uint64_t> count = {};
  glm::dvec3 scale{0.01, 0.01, 0.01};
  glm::dvec3 offset{0, 0, 0};
};

inline std::string las_bytes(const LasSpec& spec, const std::vector<LasPoint>& points) {
  const std::uint16_t header = spec.minor >= 4 ? 375 : spec.minor == 3 ? 235 : 227;
  const std::uint64_t count = spec.count.value_or(points.size());
  std::string s = "LASF";
  s.resize(24, '\0');
  s += char(1);
  s += char(spec.minor);
  s.resize(94, '\0');
  put(s, header);
  put(s, std::uint32_t(header + spec.vlr_bytes));
  put(s, std::uint32_t(spec.vlr_bytes ? 1 : 0));
  put(s, std::uint8_t(spec.format));
  put(s, std::uint16_t(spec.record_length));
  put(s, std::uint32_t(spec.minor >= 4 && spec.format >= 6 ? 0 : count));
  s.resize(131, '\0');
  for (int k = 0; k < 3; ++k) put(s, spec.scale[k]);
  for (int k = 0; k < 3; ++k) put(s, spec.offset[k]);
  s.resize(227, '\0');  // min/max left zero
  if (spec.minor >= 3) s.resize(235, '\0');
  if (spec.minor >= 4) {
    s.resize(247, '\0');
    put(s, count);
    s.resize(375, '\0');
  }
  s.resize(s.size() + spec.vlr_bytes, 'V');
  const int rgb = spec.format == 2 ? 20 : spec.format == 3 || spec.format == 5 ? 28 : spec.format >= 7 ? 30 : -1;
  for (const auto& p : points) {
    std::string rec;
    put(rec, p.x);
    put(rec, p.y);
    put(rec, p.z);
    rec.resize(std::size_t(spec.record_length), '\x55');
    if (rgb >= 0) {
      std::string c;
      put(c, p.r);
      put(c, p.g);
      put(c, p.b);
      rec.replace(std::size_t(rgb), 6, c);
    }
    s += rec;
  }
  return s;
}

}  // namespace ps::test
