// PLY (Polygon File Format, Greg Turk 1994; as written by rply, CGAL, PCL, MeshLab): header parsing and
// record decoding for ascii, binary_little_endian and binary_big_endian bodies. Header: "ply", one
// "format" line, "comment"/"obj_info" lines (ignored), "element <name> <count>" followed by its
// "property <type> <name>" / "property list <count type> <item type> <name>" lines, "end_header".
// Types: char uchar short ushort int uint float double and int8 uint8 int16 uint16 int32 uint32
// float32 float64. ASCII bodies hold one record per line (blank lines are tolerated); an ascii value of
// a float property is rounded to float, so that ascii and binary files of the same data read alike.
#include "io/ply_format.h"
#include "io/little_endian.h"

#include "io/point_emit.h"
#include "io/text_scan.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace ps::detail {
namespace {

constexpr std::uint64_t kMaxWantedListItems = std::uint64_t(1) << 20;

bool parse_type(std::string_view s, PlyType& t) {
  static constexpr std::array<std::pair<std::string_view, PlyType>, 16> names{{
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64},
  }};
  for (const auto& [name, type] : names)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

template <class T>
T load(const char* p, std::endian order) {
  return load_bytes<T>(p, order);
}

double decode(const char* p, PlyType t, std::endian order) {
  switch (t) {
    case PlyType::Int8: return double(static_cast<std::int8_t>(*p));
    case PlyType::UInt8: return double(static_cast<std::uint8_t>(*p));
    case PlyType::Int16: return double(load<std::int16_t>(p, order));
    case PlyType::UInt16: return double(load<std::uint16_t>(p, order));
    case PlyType::Int32: return double(load<std::int32_t>(p, order));
    case PlyType::UInt32: return double(load<std::uint32_t>(p, order));
    case PlyType::Float32: return double(load<float>(p, order));
    case PlyType::Float64: return load<double>(p, order);
  }
  return 0.0;
}

// An ascii value of a float property, rounded as the binary encoding would have stored it.
double to_float_precision(double v) {
  if (std::abs(v) <= double(std::numeric_limits<float>::max())) return double(static_cast<float>(v));
  return std::isnan(v) ? v : std::copysign(std::numeric_limits<double>::infinity(), v);
}

std::string header_line_message(std::string_view what, std::string_view found) {
  return "expected " + std::string(what) + ", found " + describe_token(found);
}

}  // namespace

std::size_t ply_type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 0;
}

bool ply_type_is_integer(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

std::uint8_t ply_color_channel(double v, PlyType t) {
  switch (t) {
    case PlyType::Float32:
    case PlyType::Float64: return unit_to_8bit(v);
    case PlyType::Int16:
    case PlyType::UInt16: return unit_to_8bit(v / 65535.0);
    default:  // written so that NaN gives 0 (std::clamp passes NaN through, and its cast is undefined)
      return !(v > 0.0) ? 0 : v >= 255.0 ? 255 : static_cast<std::uint8_t>(v);
  }
}

int PlyElement::find(std::string_view n) const {
  for (std::size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == n) return int(i);
  return -1;
}

std::string PlyElement::plural() const { return name == "vertex" ? "vertices" : name + "s"; }

int PlyHeader::find(std::string_view n) const {
  for (std::size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == n) return int(i);
  return -1;
}

std::string PlyHeader::format_name() const {
  switch (format) {
    case PlyFormat::Ascii: return "ply-ascii";
    case PlyFormat::BinaryLittleEndian: return "ply-binary-le";
    case PlyFormat::BinaryBigEndian: return "ply-binary-be";
  }
  return "ply";
}

PlyHeader read_ply_header(ByteStream& in) {
  PlyHeader h;
  std::string_view line;
  if (!in.next_line(line) || line != "ply") in.fail_at(0, 1, "expected 'ply' as the first line (not a PLY file)");
  bool have_format = false;
  for (;;) {
    if (!in.next_line(line)) in.fail("expected 'end_header' before the end of the file");
    const auto at = [&](LineCursor& c) { return in.line_offset() + c.column(); };
    LineCursor c(line);
    const std::string_view key = c.token();
    if (key == "comment") {
      constexpr std::size_t kKeptComments = 256;  // a header of a million comments is still no memory sink
      c.skip_blanks();
      if (h.comments.size() < kKeptComments) h.comments.emplace_back(line.substr(c.column()));
      continue;
    }
    if (key.empty() || key == "obj_info") continue;
    if (key == "end_header") break;
    if (key == "format") {
      const std::string_view f = c.token();
      if (f == "ascii") h.format = PlyFormat::Ascii;
      else if (f == "binary_little_endian") h.format = PlyFormat::BinaryLittleEndian;
      else if (f == "binary_big_endian") h.format = PlyFormat::BinaryBigEndian;
      else in.fail_at(at(c), in.line(), header_line_message("ascii, binary_little_endian or binary_big_endian", f));
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(c.token());
      std::int64_t count = 0;
      if (e.name.empty() || !c.integer(count) || count < 0)
        in.fail_at(at(c), in.line(), header_line_message("'element <name> <count>'", c.peek_token()));
      e.count = std::uint64_t(count);
      e.header_offset = in.line_offset();
      e.header_line = in.line();
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) in.fail_at(in.line_offset(), in.line(), "expected an 'element' line before 'property'");
      PlyProperty p;
      std::string_view t = c.token();
      if (t == "list") {
        p.is_list = true;
        const std::string_view ct = c.token();
        if (!parse_type(ct, p.count_type) || !ply_type_is_integer(p.count_type))
          in.fail_at(at(c) - ct.size(), in.line(), header_line_message("an integer list count type", ct));
        t = c.token();
      }
      if (!parse_type(t, p.type)) in.fail_at(at(c) - t.size(), in.line(), header_line_message("a property type", t));
      p.name = std::string(c.token());
      if (p.name.empty()) in.fail_at(at(c), in.line(), "expected a property name");
      h.elements.back().properties.push_back(std::move(p));
    } else {
      in.fail_at(in.line_offset(), in.line(),
                 header_line_message("a PLY header keyword (format, element, property, comment, end_header)", key));
    }
  }
  if (!have_format) in.fail_at(in.line_offset(), in.line(), "expected a 'format' line before 'end_header'");
  for (auto& e : h.elements) {
    e.record_size = 0;
    bool fixed = true;
    for (const auto& p : e.properties) {
      if (p.is_list) fixed = false;
      e.record_size += ply_type_size(p.type);
    }
    if (!fixed) e.record_size = 0;
  }
  h.data_offset = in.offset();
  h.data_line = in.line() + 1;
  return h;
}

int ply_face_index_property(const PlyElement& face) {
  for (const char* name : {"vertex_indices", "vertex_index"}) {
    const int i = face.find(name);
    if (i >= 0 && face.properties[std::size_t(i)].is_list) return i;
  }
  return -1;
}

bool ply_is_mesh(const PlyHeader& header) {
  const int f = header.find("face");
  return f >= 0 && header.elements[std::size_t(f)].count > 0 &&
         ply_face_index_property(header.elements[std::size_t(f)]) >= 0;
}

PlyElementReader::PlyElementReader(ByteStream& in, const PlyHeader& header, std::size_t element,
                                   std::vector<int> slots, int list_property)
    : in_(in), element_(header.elements.at(element)), slots_(std::move(slots)), list_property_(list_property),
      ascii_(header.format == PlyFormat::Ascii),
      order_(header.format == PlyFormat::BinaryBigEndian ? std::endian::big : std::endian::little) {
  slots_.resize(element_.properties.size(), -1);
  if (element_.record_size) {
    std::size_t offset = 0;
    for (std::size_t i = 0; i < element_.properties.size(); ++i) {
      const auto& p = element_.properties[i];
      if (slots_[i] >= 0) fields_.push_back({offset, p.type, slots_[i]});
      offset += ply_type_size(p.type);
    }
  }
}

std::uint64_t PlyElementReader::plausible_remaining() const {
  if (element_.properties.empty()) return 0;  // such records occupy nothing and hold nothing
  std::uint64_t least = 0;
  for (const PlyProperty& p : element_.properties) least += ascii_ ? 2 : ply_type_size(p.is_list ? p.count_type : p.type);
  return std::min(remaining(), in_.bytes_left() / least);
}

void PlyElementReader::fail_truncated() const {
  in_.fail_at(in_.offset() + in_.available(), ascii_ ? in_.line() + 1 : 0,
              "file ends after " + std::to_string(done_) + " of " + std::to_string(element_.count) + " " +
                  element_.plural());
}

const char* PlyElementReader::take_or_fail(std::size_t n) {
  const char* p = in_.take(n);
  if (!p) fail_truncated();
  return p;
}

double PlyElementReader::list_count(double raw, std::uint64_t at) const {
  if (!(raw >= 0.0) || raw != std::floor(raw) || raw > 4294967295.0)
    in_.fail_at(at, record_line(), "expected a non-negative integer list count");
  return raw;
}

void PlyElementReader::read(double* out, std::vector<double>* list) {
  if (list) list->clear();
  record_offset_ = in_.offset();
  if (element_.properties.empty()) {  // such records occupy nothing
    ++done_;
    return;
  }
  if (ascii_) {
    read_ascii(out, list);
  } else if (element_.record_size) {
    const char* rec = take_or_fail(element_.record_size);
    for (const Field& f : fields_) out[f.slot] = decode(rec + f.offset, f.type, order_);
  } else {
    read_binary_variable(out, list);
  }
  ++done_;
}

void PlyElementReader::read_binary_variable(double* out, std::vector<double>* list) {
  record_offset_ = in_.offset();
  for (std::size_t i = 0; i < element_.properties.size(); ++i) {
    const PlyProperty& p = element_.properties[i];
    const std::size_t size = ply_type_size(p.type);
    if (!p.is_list) {
      const char* v = take_or_fail(size);
      if (slots_[i] >= 0) out[slots_[i]] = decode(v, p.type, order_);
      continue;
    }
    const std::uint64_t at = in_.offset();
    const auto n = std::uint64_t(list_count(decode(take_or_fail(ply_type_size(p.count_type)), p.count_type, order_), at));
    if (list && int(i) == list_property_) {
      if (n > kMaxWantedListItems)
        in_.fail_at(at, 0, "expected at most " + std::to_string(kMaxWantedListItems) + " list items, found " +
                               std::to_string(n));
      const char* items = take_or_fail(std::size_t(n) * size);
      for (std::size_t k = 0; k < n; ++k) list->push_back(decode(items + k * size, p.type, order_));
    } else if (!in_.skip(n * size)) {
      fail_truncated();
    }
  }
}

void PlyElementReader::read_ascii(double* out, std::vector<double>* list) {
  std::string_view line;
  do {
    if (!in_.next_line(line)) fail_truncated();
  } while (LineCursor(line).at_end());
  record_offset_ = in_.line_offset();
  LineCursor c(line);
  const auto bad_value = [&](const PlyProperty& p, const char* what) {
    in_.fail_at(record_offset_ + c.column(), in_.line(),
                std::string("expected ") + what + " for property '" + p.name + "' of " + element_.name + " " +
                    std::to_string(done_) + ", found " + describe_token(c.peek_token()));
  };
  double v = 0.0;
  for (std::size_t i = 0; i < element_.properties.size(); ++i) {
    const PlyProperty& p = element_.properties[i];
    if (!p.is_list) {
      c.skip_blanks();
      const std::size_t column = c.column();
      if (!c.number(v)) bad_value(p, "a number");
      if (ply_type_is_integer(p.type) && !std::isfinite(v)) {  // "nan" or "inf" for an integer property
        in_.fail_at(record_offset_ + column, in_.line(),
                    "expected an integer for property '" + p.name + "' of " + element_.name + " " +
                        std::to_string(done_) + ", found a non-finite number");
      }
      if (slots_[i] >= 0) out[slots_[i]] = p.type == PlyType::Float32 ? to_float_precision(v) : v;
      continue;
    }
    const std::uint64_t at = record_offset_ + c.column();
    if (!c.number(v)) bad_value(p, "a list count");
    const auto n = std::uint64_t(list_count(v, at));
    const bool wanted = list && int(i) == list_property_;
    for (std::uint64_t k = 0; k < n; ++k) {
      if (!c.number(v)) bad_value(p, ("list item " + std::to_string(k + 1) + " of " + std::to_string(n)).c_str());
      if (wanted) list->push_back(v);
    }
  }
}

void PlyElementReader::skip_all() {
  if (element_.properties.empty()) {  // records without properties occupy nothing
    done_ = element_.count;
    return;
  }
  if (!ascii_ && element_.record_size) {
    const std::uint64_t left = remaining();
    const std::uint64_t start = in_.offset();
    const std::uint64_t bytes =
        left > UINT64_MAX / element_.record_size ? UINT64_MAX : left * element_.record_size;
    if (!in_.skip(bytes)) {
      done_ += (in_.offset() - start) / element_.record_size;
      fail_truncated();
    }
    done_ = element_.count;
    return;
  }
  double scratch[1];
  std::vector<int> none(element_.properties.size(), -1);
  std::swap(slots_, none);
  while (remaining() > 0) read(scratch, nullptr);
  std::swap(slots_, none);
}

}  // namespace ps::detail
