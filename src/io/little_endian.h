// The one byte-order codec of every binary format phongsplat reads or writes (store records and payloads,
// compact splats, splat PLYs, LAS, PLY bodies of either order, the exterior grid). Header-only and
// dependency-free so that every module can use it (src/splat's compact splat codec included). Values
// are read and written byte by byte through memcpy: no alignment, aliasing or host-order assumptions;
// on a little-endian host the little-endian forms compile to plain loads and stores.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstring>
#include <type_traits>

namespace ps {

/// The T (an arithmetic type) whose bytes in `order` start at p.
template <class T>
T load_bytes(const void* p, std::endian order) {
  static_assert(std::is_arithmetic_v<T>);
  std::array<unsigned char, sizeof(T)> b;
  std::memcpy(b.data(), p, sizeof(T));
  if (order != std::endian::native) std::reverse(b.begin(), b.end());
  return std::bit_cast<T>(b);
}

/// Writes v's bytes in `order` to p.
template <class T>
void store_bytes(void* p, T v, std::endian order) {
  static_assert(std::is_arithmetic_v<T>);
  auto b = std::bit_cast<std::array<unsigned char, sizeof(T)>>(v);
  if (order != std::endian::native) std::reverse(b.begin(), b.end());
  std::memcpy(p, b.data(), sizeof(T));
}

template <class T>
T load_le(const void* p) {
  return load_bytes<T>(p, std::endian::little);
}
template <class T>
void store_le(void* p, T v) {
  store_bytes<T>(p, v, std::endian::little);
}

/// Appends v in little-endian order to a byte vector (std::vector<std::uint8_t> or std::string).
template <class T, class Bytes>
void append_le(Bytes& out, T v) {
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  store_le<T>(out.data() + at, v);
}

}  // namespace ps
