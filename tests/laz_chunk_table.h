// LASzip's chunk table coder, both ways, for the tests (written from LASzip's arithmeticencoder.cpp,
// arithmeticdecoder.cpp, arithmeticmodel.cpp and integercompressor.cpp; it shares no code with the helper's
// JavaScript decoder in tools/laz/laz-decode.js). The table after a LAZ file's chunks is u32 version 0,
// u32 chunk count, then arithmetic-coded with an IntegerCompressor(32 bits, 2 contexts): per chunk its
// point count (context 0, only for variable chunk sizes) and its byte size (context 1), each predicted by
// the previous chunk's.
#pragma once

#include <algorithm>
#include <climits>
#include <cstdint>
#include <string>
#include <vector>

namespace ps::test::lazt {

// Amir Said's adaptive models as LASzip configures them.
struct SymbolModel {
  explicit SymbolModel(std::uint32_t n) : symbols(n), dist(n), count(n, 1) {
    cycle = n;
    update();
    until_update = cycle = (n + 6) >> 1;
  }
  void update() {
    if ((total += cycle) > (1u << 15)) {
      total = 0;
      for (auto& c : count) total += (c = (c + 1) >> 1);
    }
    const std::uint32_t scale = 0x80000000u / total;
    std::uint32_t sum = 0;
    for (std::uint32_t k = 0; k < symbols; ++k) {
      dist[k] = (scale * sum) >> 16;
      sum += count[k];
    }
    cycle = std::min((5 * cycle) >> 2, (symbols + 6) << 3);
    until_update = cycle;
  }
  void seen(std::uint32_t s) {
    ++count[s];
    if (--until_update == 0) update();
  }
  std::uint32_t symbols, total = 0, cycle = 0, until_update = 0;
  std::vector<std::uint32_t> dist, count;
};

struct BitModel {
  void update() {
    if ((n += cycle) > (1u << 13)) {
      n = (n + 1) >> 1;
      n0 = (n0 + 1) >> 1;
      if (n0 == n) ++n;
    }
    p0 = (n0 * (0x80000000u / n)) >> 18;
    cycle = std::min((5 * cycle) >> 2, 64u);
    until_update = cycle;
  }
  std::uint32_t n0 = 1, n = 2, p0 = 1u << 12, cycle = 4, until_update = 4;
};

// The integer coder's models: 33 for the corrector's bit count per context, the correctors per bit count.
struct IntModels {
  IntModels() : k{SymbolModel(33), SymbolModel(33)} {
    for (std::uint32_t i = 1; i <= 32; ++i) c.emplace_back(i <= 8 ? 1u << i : 256u);
  }
  SymbolModel k[2];
  BitModel c0;
  std::vector<SymbolModel> c;
};

class Encoder {
 public:
  void symbol(SymbolModel& m, std::uint32_t s) {
    const std::uint32_t init = base_;
    const std::uint32_t x = m.dist[s] * (length_ >> 15);
    base_ += x;
    if (s == m.symbols - 1) length_ -= x;  // the last symbol takes the rest (no product)
    else length_ = m.dist[s + 1] * (length_ >> 15) - x;
    if (init > base_) carry();
    if (length_ < kMin) renorm();
    m.seen(s);
  }
  void bit(BitModel& m, std::uint32_t s) {
    const std::uint32_t x = m.p0 * (length_ >> 13);
    if (s == 0) {
      length_ = x;
      ++m.n0;
    } else {
      const std::uint32_t init = base_;
      base_ += x;
      length_ -= x;
      if (init > base_) carry();
    }
    if (length_ < kMin) renorm();
    if (--m.until_update == 0) m.update();
  }
  void bits(std::uint32_t k, std::uint32_t v) {
    if (k > 19) {
      bits(16, v & 0xFFFF);
      v >>= 16;
      k -= 16;
    }
    const std::uint32_t init = base_;
    base_ += v * (length_ >>= k);
    if (init > base_) carry();
    if (length_ < kMin) renorm();
  }
  // IntegerCompressor::compress with 32 bits (corrections wrap modulo 2^32), bits_high 8.
  void integer(IntModels& m, std::uint32_t pred, std::uint32_t real, int context) {
    const std::int32_t c = std::int32_t(real - pred);
    std::uint32_t k = 0;
    for (std::uint32_t c1 = c <= 0 ? std::uint32_t(-std::int64_t(c)) : std::uint32_t(c - 1); c1; c1 >>= 1) ++k;
    symbol(m.k[context], k);
    if (k == 0) {
      bit(m.c0, std::uint32_t(c));
    } else if (k < 32) {
      std::int64_t v = c < 0 ? std::int64_t(c) + ((std::int64_t(1) << k) - 1) : std::int64_t(c) - 1;
      if (k <= 8) {
        symbol(m.c[k - 1], std::uint32_t(v));
      } else {
        const std::uint32_t k1 = k - 8;
        symbol(m.c[k - 1], std::uint32_t(v >> k1));
        bits(k1, std::uint32_t(v & ((std::int64_t(1) << k1) - 1)));
      }
    }
  }
  std::string done() {
    const std::uint32_t init = base_;
    bool another = true;
    if (length_ > 2 * kMin) {
      base_ += kMin;
      length_ = kMin >> 1;
    } else {
      base_ += kMin >> 1;
      length_ = kMin >> 9;
      another = false;
    }
    if (init > base_) carry();
    renorm();
    out_ += std::string(another ? 3 : 2, '\0');  // the decoder reads ahead this far
    return out_;
  }

 private:
  static constexpr std::uint32_t kMin = 0x01000000u;
  void carry() {
    std::size_t p = out_.size();
    while (p > 0 && static_cast<unsigned char>(out_[p - 1]) == 0xFF) out_[--p] = '\0';
    if (p > 0) out_[p - 1] = char(static_cast<unsigned char>(out_[p - 1]) + 1);
  }
  void renorm() {
    do {
      out_ += char(base_ >> 24);
      base_ <<= 8;
    } while ((length_ <<= 8) < kMin);
  }
  std::uint32_t base_ = 0, length_ = 0xFFFFFFFFu;
  std::string out_;
};

class Decoder {
 public:
  explicit Decoder(const std::string& b) : b_(b) {
    for (int i = 0; i < 4; ++i) value_ = (value_ << 8) | byte();
  }
  std::uint32_t symbol(SymbolModel& m) {
    std::uint32_t y = length_, x = 0, s = 0, n = m.symbols, k = n >> 1;
    length_ >>= 15;
    do {  // bisection over the distribution (LASzip decodes with a table or this; the same result)
      const std::uint32_t z = length_ * m.dist[k];
      if (z > value_) n = k, y = z;
      else s = k, x = z;
    } while ((k = (s + n) >> 1) != s);
    value_ -= x;
    length_ = y - x;
    if (length_ < kMin) renorm();
    m.seen(s);
    return s;
  }
  std::uint32_t bit(BitModel& m) {
    const std::uint32_t x = m.p0 * (length_ >> 13);
    const std::uint32_t s = value_ >= x;
    if (s == 0) {
      length_ = x;
      ++m.n0;
    } else {
      value_ -= x;
      length_ -= x;
    }
    if (length_ < kMin) renorm();
    if (--m.until_update == 0) m.update();
    return s;
  }
  std::uint32_t bits(std::uint32_t k) {
    if (k > 19) {
      const std::uint32_t lo = bits(16);
      return (bits(k - 16) << 16) | lo;
    }
    const std::uint32_t s = value_ / (length_ >>= k);
    value_ -= length_ * s;
    if (length_ < kMin) renorm();
    return s;
  }
  std::uint32_t integer(IntModels& m, std::uint32_t pred, int context) {
    const std::uint32_t k = symbol(m.k[context]);
    std::int64_t c;
    if (k == 0) {
      c = bit(m.c0);
    } else if (k == 32) {
      c = INT32_MIN;
    } else {
      c = symbol(m.c[k - 1]);
      if (k > 8) c = (c << (k - 8)) | bits(k - 8);
      c = c >= (std::int64_t(1) << (k - 1)) ? c + 1 : c - ((std::int64_t(1) << k) - 1);
    }
    return pred + std::uint32_t(c);
  }

 private:
  static constexpr std::uint32_t kMin = 0x01000000u;
  std::uint32_t byte() { return at_ < b_.size() ? static_cast<unsigned char>(b_[at_++]) : 0u; }
  void renorm() {
    do value_ = (value_ << 8) | byte();
    while ((length_ <<= 8) < kMin);
  }
  const std::string& b_;
  std::size_t at_ = 0;
  std::uint32_t value_ = 0, length_ = 0xFFFFFFFFu;
};

/// The coded part of a chunk table: `counts` (variable chunks only; empty for fixed) and `sizes`.
inline std::string encode_table(const std::vector<std::uint32_t>& counts, const std::vector<std::uint32_t>& sizes) {
  Encoder e;
  IntModels m;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (!counts.empty()) e.integer(m, i ? counts[i - 1] : 0, counts[i], 0);
    e.integer(m, i ? sizes[i - 1] : 0, sizes[i], 1);
  }
  return e.done();
}

/// The byte sizes of `n` fixed-size chunks from the coded part of their table.
inline std::vector<std::uint32_t> decode_fixed_sizes(const std::string& coded, std::size_t n) {
  Decoder d(coded);
  IntModels m;
  std::vector<std::uint32_t> sizes;
  for (std::size_t i = 0; i < n; ++i) sizes.push_back(d.integer(m, i ? sizes[i - 1] : 0, 1));
  return sizes;
}

}  // namespace ps::test::lazt
