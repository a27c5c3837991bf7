// ASPRS LAS specification 1.4 R15 (and 1.0-1.3, whose public header is a prefix of 1.4's): public
// header block fields used, all little-endian: signature "LASF" @0, version major/minor @24/25, header
// size @94 (u16), offset to point data @96 (u32), point data format @104 (u8), record length @105
// (u16), legacy point count @107 (u32), scale @131 and offset @155 (3 doubles each), and in 1.4 the
// 64-bit point count @247. Point records start with X, Y, Z as i32; RGB is 3 x u16 at byte 20 (format
// 2), 28 (formats 3, 5) or 30 (formats 7, 8, 10). VLRs and EVLRs are skipped.
#include "io/las_reader.h"
#include "io/little_endian.h"

#include "io/byte_stream.h"
#include "io/laz.h"
#include "io/laz_process.h"
#include "io/point_emit.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

namespace ps::detail {
namespace {

template <class T>
T le(const char* p) {
  return load_le<T>(p);
}

constexpr std::array<std::uint16_t, 11> kMinRecordLength{20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
constexpr std::array<int, 11> kRgbOffset{-1, -1, 20, 28, -1, 28, -1, 30, 30, -1, 30};
constexpr std::uint64_t kColorProbes = 4096;

/// What probed LAS records' colour channels hold (see las_reader.h): 16-bit values once any exceeds
/// 255, else 8-bit ones, unless every channel probed is 0. Ordered: a probe keeps the largest it meets.
enum class ColorDepth { unset, narrow, wide };

ColorDepth color_depth(const char* rgb) {
  ColorDepth d = ColorDepth::unset;
  for (int k = 0; k < 3; ++k) {
    const std::uint16_t v = le<std::uint16_t>(rgb + 2 * k);
    d = std::max(d, v > 255 ? ColorDepth::wide : v > 0 ? ColorDepth::narrow : ColorDepth::unset);
  }
  return d;
}

class LasReader final : public PointSource {
 public:
  /// `probe`: decide the colour depth now (a reader only for the header passes false).
  explicit LasReader(const std::string& path, bool probe = true) : in_(path) {
    const char* h = in_.peek(227);
    if (!h) {
      const std::size_t have = in_.available();
      if (have >= 4 && std::memcmp(in_.peek(have), "LASF", 4) == 0)
        in_.fail_at(have, 0, "file ends inside the 227-byte LAS public header");
      in_.fail_at(0, 0, "expected the signature 'LASF' (not a LAS file)");
    }
    if (std::memcmp(h, "LASF", 4) != 0) in_.fail_at(0, 0, "expected the signature 'LASF' (not a LAS file)");
    const int major = static_cast<unsigned char>(h[24]);
    const int minor = static_cast<unsigned char>(h[25]);
    if (major != 1 || minor > 4)
      in_.fail_at(24, 0, "expected LAS version 1.0 to 1.4, found " + std::to_string(major) + "." + std::to_string(minor));
    const std::uint16_t header_size = le<std::uint16_t>(h + 94);
    const std::uint32_t data_offset = le<std::uint32_t>(h + 96);
    unsigned format_byte = static_cast<unsigned char>(h[104]);
    record_length_ = le<std::uint16_t>(h + 105);
    count_ = le<std::uint32_t>(h + 107);
    for (int k = 0; k < 3; ++k) {
      scale_[k] = le<double>(h + 131 + 8 * k);
      offset_[k] = le<double>(h + 155 + 8 * k);
    }
    const std::size_t needed = minor >= 4 ? 375 : minor == 3 ? 235 : 227;
    if (header_size < needed)
      in_.fail_at(94, 0, "expected a header size of at least " + std::to_string(needed) + " for LAS 1." +
                             std::to_string(minor) + ", found " + std::to_string(header_size));
    if (minor >= 4) {
      h = in_.peek(375);
      if (!h) in_.fail_at(in_.available(), 0, "file ends inside the 375-byte LAS 1.4 public header");
      const std::uint64_t count64 = le<std::uint64_t>(h + 247);
      if (count64 != 0) count_ = count64;
    }
    // LAZ: LASzip sets bit 7 (some writers bit 6) of the format byte; the records are the helper's.
    compressed_ = (format_byte & 0xC0) != 0;
    format_byte &= 0x3F;
    if (compressed_ && !(format_byte <= 3 || (format_byte >= 6 && format_byte <= 8)))
      in_.fail_at(104, 0, "a LAZ point format 0-3 or 6-8 (the formats laz-perf decodes), found " +
                              std::to_string(format_byte));
    if (format_byte > 10)
      in_.fail_at(104, 0, "expected a point data record format 0 to 10, found " + std::to_string(format_byte));
    if (record_length_ < kMinRecordLength[format_byte])
      in_.fail_at(105, 0, "expected a record length of at least " + std::to_string(kMinRecordLength[format_byte]) +
                              " for point format " + std::to_string(format_byte) + ", found " +
                              std::to_string(record_length_));
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(scale_[k]) || scale_[k] == 0.0 || !std::isfinite(offset_[k]))
        in_.fail_at(std::uint64_t(131 + 8 * k), 0, "expected finite, non-zero scale factors and finite offsets");
    if (data_offset < header_size)
      in_.fail_at(96, 0, "expected the offset to point data (" + std::to_string(data_offset) +
                             ") to be at least the header size (" + std::to_string(header_size) + ")");
    rgb_offset_ = kRgbOffset[format_byte];
    data_offset_ = data_offset;

    info_.path = path;
    info_.format = compressed_ ? "laz" : "las";
    info_.declared_count = count_;
    // A compressed record takes at least a byte in practice (LASzip's smallest are a few): what the file
    // can hold, for reservations.
    const std::uint64_t data_bytes = in_.file_size() > data_offset ? in_.file_size() - data_offset : 0;
    info_.plausible_count = std::min<std::uint64_t>(count_, compressed_ ? data_bytes : data_bytes / record_length_);
    info_.has_colors = rgb_offset_ >= 0;
    if (info_.has_colors && probe) {
      const ColorDepth depth = compressed_ ? probe_color_depth_laz() : probe_color_depth();
      info_.has_colors = depth != ColorDepth::unset;
      color_shift_ = depth == ColorDepth::wide ? 8 : 0;
    }
    if (compressed_) return;  // the helper is asked for the records at the first read
    if (!in_.skip(data_offset))
      in_.fail_at(in_.offset(), 0, "file ends before the point data, which starts at byte " + std::to_string(data_offset));
  }

  const SourceInfo& info() const override { return info_; }
  const ReadStats& stats() const override { return stats_; }

  std::size_t read(PointSet& batch, std::size_t max_points) override {
    batch.clear();
    const std::size_t expect = std::size_t(std::min<std::uint64_t>({count_ - done_, max_points, 1u << 20}));
    batch.positions.reserve(expect);
    if (info_.has_colors) batch.colors.reserve(expect);
    while (batch.size() < max_points && done_ < count_) {
      const char* r = compressed_ ? next_laz_record() : in_.take(record_length_);
      if (!r)
        in_.fail_at(in_.offset() + in_.available(), 0,
                    "file ends after " + std::to_string(done_) + " of " + std::to_string(count_) + " points");
      ++done_;
      const glm::dvec3 p(double(le<std::int32_t>(r)) * scale_[0] + offset_[0],
                         double(le<std::int32_t>(r + 4)) * scale_[1] + offset_[1],
                         double(le<std::int32_t>(r + 8)) * scale_[2] + offset_[2]);
      glm::u8vec3 c(0);
      if (rgb_offset_ >= 0)
        for (int k = 0; k < 3; ++k)
          c[k] = static_cast<std::uint8_t>(std::min(le<std::uint16_t>(r + rgb_offset_ + 2 * k) >> color_shift_, 255));
      emit_point(batch, stats_, false, info_.has_colors, p, glm::dvec3(0.0), c);
    }
    if (compressed_ && done_ == count_ && laz_) {
      char extra;
      if (laz_->read(&extra, 1))  // the helper must end exactly here, and exit 0
        throw InputError(info_.path, 0, 0, "LAZ with the " + std::to_string(count_) +
                                               " points its header declares (the helper gave more)");
      laz_.reset();
    }
    return batch.size();
  }

 private:
  // The next record from the helper, through a buffer of whole records (about 1 MiB).
  const char* next_laz_record() {
    if (laz_at_ == laz_buf_.size()) {
      if (!laz_) laz_ = std::make_unique<LazProcess>(info_.path, LazProcess::Select::range, 0, count_);
      const std::uint64_t records = std::min<std::uint64_t>(count_ - done_, std::max<std::size_t>(1, (1u << 20) / record_length_));
      laz_buf_.resize(std::size_t(records) * record_length_);
      laz_at_ = 0;
      if (!laz_->read(laz_buf_.data(), laz_buf_.size()))
        throw InputError(info_.path, 0, 0, "LAZ records for all " + std::to_string(count_) +
                                               " points its header declares (the helper stopped after " +
                                               std::to_string(done_) + ")");
    }
    const char* r = laz_buf_.data() + laz_at_;
    laz_at_ += record_length_;
    return r;
  }

  // probe_color_depth over the same records (so a LAZ and its LAS twin read the same colours), which the
  // helper picks out, decoding each chunk only up to its last probe. All of them are read, so that the
  // helper finishes its answer and serves again.
  ColorDepth probe_color_depth_laz() {
    const std::uint64_t probes = std::min(count_, kColorProbes);
    if (probes == 0) return ColorDepth::narrow;
    LazProcess picked(info_.path, LazProcess::Select::pick, count_ / probes, probes);
    std::vector<char> r(std::size_t(probes) * record_length_);
    if (!picked.read(r.data(), r.size()))
      throw InputError(info_.path, 0, 0, "LAZ records for the colour probe (the helper gave none)");
    char extra;
    if (picked.read(&extra, 1)) throw InputError(info_.path, 0, 0, "the colour probe's records (the helper gave more)");
    ColorDepth depth = ColorDepth::unset;
    for (std::uint64_t i = 0; i < probes; ++i) depth = std::max(depth, color_depth(r.data() + i * record_length_ + std::size_t(rgb_offset_)));
    return depth;
  }

 public:
  std::uint64_t count() const { return count_; }
  std::uint64_t data_offset() const { return data_offset_; }
  std::uint16_t record_length() const { return record_length_; }
  bool compressed() const { return compressed_; }

 private:

  ColorDepth probe_color_depth() {
    // Only the records the file holds: the count is the header's word (up to 2^64 - 1 in LAS 1.4), and
    // offsets computed from it unchecked wrapped around (reading before the buffer).
    const std::uint64_t held = in_.file_size() > data_offset_ ? (in_.file_size() - data_offset_) / record_length_ : 0;
    const std::uint64_t records = std::min(count_, held);
    const std::uint64_t probes = std::min(records, kColorProbes);
    if (probes == 0) return ColorDepth::narrow;
    const std::uint64_t step = records / probes;
    ColorDepth depth = ColorDepth::unset;
    for (std::uint64_t i = 0; i < probes && depth != ColorDepth::wide; ++i) {
      std::array<char, 6> rgb;
      if (!in_.read_at(data_offset_ + i * step * record_length_ + std::uint64_t(rgb_offset_), rgb.data(), 6)) break;
      depth = std::max(depth, color_depth(rgb.data()));
    }
    return depth;
  }

  ByteStream in_;
  bool compressed_ = false;
  std::unique_ptr<LazProcess> laz_;
  std::vector<char> laz_buf_;
  std::size_t laz_at_ = 0;
  std::uint64_t count_ = 0;
  std::uint64_t done_ = 0;
  std::uint16_t record_length_ = 0;
  std::uint64_t data_offset_ = 0;
  int rgb_offset_ = -1;
  int color_shift_ = 8;
  std::array<double, 3> scale_{};
  std::array<double, 3> offset_{};
  SourceInfo info_;
  ReadStats stats_;
};

}  // namespace

std::unique_ptr<PointSource> open_las(const std::string& path) { return std::make_unique<LasReader>(path); }

}  // namespace ps::detail

namespace ps {

bool is_laz(const std::string& path) {
  char h[105];
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  const bool whole = std::fread(h, 1, sizeof h, f) == sizeof h;
  std::fclose(f);
  return whole && std::memcmp(h, "LASF", 4) == 0 && (static_cast<unsigned char>(h[104]) & 0xC0) != 0;
}

LazToLas::LazToLas(const std::string& laz, const std::string& las) : laz_(laz), las_(las) {
  const detail::LasReader header(laz, false);  // the LAS reader's checks, no records read
  if (!header.compressed()) throw InputError(laz, 104, 0, "a LAZ file (a compression bit in the point format byte)");
  points_ = header.count();
  data_offset_ = header.data_offset();
  record_length_ = header.record_length();
  // The LAZ file's bytes before its points: the header and VLRs (the laszip VLR among them, which the LAS
  // reader skips like any other), its point format's compression bits cleared; no EVLRs follow the
  // records in the copy.
  std::string head(std::size_t(data_offset_), '\0');
  {
    std::ifstream in(laz, std::ios::binary);
    if (!in.read(head.data(), std::streamsize(head.size())))
      throw InputError(laz, 0, 0, "the header and VLRs before the points at byte " + std::to_string(data_offset_));
  }
  head[104] = char(static_cast<unsigned char>(head[104]) & 0x3F);
  if (static_cast<unsigned char>(head[25]) >= 4) std::fill(head.begin() + 235, head.begin() + 247, '\0');
  const int fd = ::open(las.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + las + ": " + std::strerror(errno));
  const std::uint64_t size = data_offset_ + points_ * record_length_;
  const bool ok = ::write(fd, head.data(), head.size()) == ssize_t(head.size()) && ::ftruncate(fd, off_t(size)) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok) throw std::runtime_error("cannot write " + las + ": " + std::strerror(err));
}

void LazToLas::decode(std::uint64_t first, std::uint64_t count) const {
  if (first > points_ || count > points_ - first) throw std::logic_error("LazToLas::decode: range beyond the points");
  if (count > 0) detail::laz_decode_into(laz_, las_, data_offset_ + first * record_length_, first, count);
}

}  // namespace ps
