// LAZ (compressed LAS) files as uncompressed LAS twins. Every reader of LAS reads LAZ too (open_point_source:
// the records stream from the decoder helper, see laz_process.h); this is for a reader that passes over
// the same points several times, as the preprocessor does: it decodes each LAZ file once, into a scratch
// LAS file, with several helpers at once (one per range of points), and then reads that.
#pragma once

#include <cstdint>
#include <string>

namespace ps {

/// True when `path` starts like a LAZ file: the LAS signature and a compression bit (6 or 7) in the point
/// format byte. False for anything else, unreadable files included (their readers say why).
bool is_laz(const std::string& path);

/// Writes the uncompressed LAS twin of a LAZ file: reading `las` gives exactly the points, colours and
/// counts that reading `laz` gives. Its bytes before the points are the LAZ file's (header and VLRs),
/// with the point format's compression bits cleared and no EVLRs; its records are filled by decode().
class LazToLas {
 public:
  /// Checks `laz`'s header as the LAS reader does (InputError naming it), writes `las`'s header and
  /// sizes it for every record (std::runtime_error naming `las` when it cannot be written).
  LazToLas(const std::string& laz, const std::string& las);
  std::uint64_t points() const { return points_; }
  /// Decodes points [first, first + count) into their records' place in `las`. Calls for disjoint ranges
  /// may run on several threads at once (each uses its own helper). InputError naming `laz`, with the
  /// chunk and byte offset, for a bad chunk.
  void decode(std::uint64_t first, std::uint64_t count) const;

 private:
  std::string laz_, las_;
  std::uint64_t points_ = 0, data_offset_ = 0;
  std::uint16_t record_length_ = 0;
};

}  // namespace ps
