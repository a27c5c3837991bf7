// Internal to src/io: the PLY header and a record decoder shared by the point reader (ply_reader) and
// the mesh reader (mesh_reader). Follows Greg Turk's PLY description (ascii, binary_little_endian,
// binary_big_endian; scalar and list properties of the eight base types and their sized aliases).
#pragma once

#include "io/byte_stream.h"

#include <bit>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ps::detail {

enum class PlyType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::size_t ply_type_size(PlyType t);
bool ply_type_is_integer(PlyType t);

/// A colour channel stored as type `t` in 8 bits: integer types hold 0-255 (16-bit types 0-65535 and are
/// scaled), float types hold [0, 1]; out-of-range values are clamped.
std::uint8_t ply_color_channel(double v, PlyType t);

enum class PlyFormat : std::uint8_t { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  ///< the value type, or the item type of a list
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;  ///< lists only
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  std::size_t record_size = 0;  ///< bytes per binary record; 0 when a list property makes it variable
  std::uint64_t header_offset = 0;  ///< where its "element" line starts (for errors about the header)
  std::uint64_t header_line = 0;

  /// Index of the property called `name`, or -1.
  int find(std::string_view name) const;
  /// "vertices" for vertex, "<name>s" otherwise (for messages).
  std::string plural() const;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::uint64_t data_offset = 0;  ///< first byte after the end_header line
  std::uint64_t data_line = 0;    ///< number of the first line after end_header
  std::vector<std::string> comments;  ///< the text after "comment " of the first 256 comment lines, in order

  /// Index of the element called `name`, or -1.
  int find(std::string_view name) const;
  /// "ply-ascii", "ply-binary-le" or "ply-binary-be".
  std::string format_name() const;
};

/// Parses the header from the start of `in` and leaves `in` at the first byte of the body. Throws
/// InputError on a missing "ply" magic, unknown keywords or types, or a missing end_header.
PlyHeader read_ply_header(ByteStream& in);

/// Index of the face element's vertex index list (`vertex_indices` or `vertex_index`), or -1.
int ply_face_index_property(const PlyElement& face);

/// True when the header describes a mesh: a non-empty face element with a vertex index list.
bool ply_is_mesh(const PlyHeader& header);

/// Reads the records of one element in order. Scalars that a caller wants go to `out[slot]`; one list
/// property may be wanted, its items then go to a vector; everything else is skipped (lists included).
class PlyElementReader {
 public:
  /// `slots[i]` is where property i's value goes (-1: ignored; a list property must be -1).
  /// `list_property` is the index of the list whose items are wanted, or -1.
  PlyElementReader(ByteStream& in, const PlyHeader& header, std::size_t element, std::vector<int> slots,
                   int list_property = -1);

  std::uint64_t remaining() const { return element_.count - done_; }
  /// remaining(), capped at the records the rest of the file can hold (each at least one byte and a
  /// separator per ASCII value, or its binary size with empty lists): what may be reserved.
  std::uint64_t plausible_remaining() const;
  /// Reads the next record (remaining() must be > 0). Throws InputError when the file ends early or a
  /// value is malformed. `list` receives the wanted list's items (cleared first).
  void read(double* out, std::vector<double>* list = nullptr);
  /// Skips all remaining records (fast for fixed-size binary records).
  void skip_all();

  /// Offset of the record read last (for errors about its values).
  std::uint64_t record_offset() const { return record_offset_; }
  /// Line of the record read last (0 for binary).
  std::uint64_t record_line() const { return ascii_ ? in_.line() : 0; }

 private:
  struct Field {
    std::size_t offset;
    PlyType type;
    int slot;
  };
  [[noreturn]] void fail_truncated() const;
  void read_ascii(double* out, std::vector<double>* list);
  void read_binary_variable(double* out, std::vector<double>* list);
  const char* take_or_fail(std::size_t n);
  double list_count(double raw, std::uint64_t at) const;

  ByteStream& in_;
  const PlyElement& element_;
  std::vector<int> slots_;
  int list_property_;
  bool ascii_;
  std::endian order_;  ///< of a binary body (io/little_endian.h)
  std::vector<Field> fields_;  // fixed-size binary records: the wanted scalars
  std::uint64_t done_ = 0;
  std::uint64_t record_offset_ = 0;
};

}  // namespace ps::detail
