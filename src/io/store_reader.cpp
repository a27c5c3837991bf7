#include "io/store_reader.h"

#include "io/input_error.h"
#include "splat/compact_splat.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace ps {

Store::Store(std::string dir) : dir_(std::move(dir)) {
  const std::string meta_path = dir_ + "/meta.json";
  if (!std::filesystem::exists(meta_path))
    throw InputError(dir_, 0, 0, "a phongsplat store directory with meta.json (built by `phongsplat build`)");
  meta_ = read_json_file(meta_path);
  const JsonValue* format = meta_.find("format");
  const JsonValue* version = meta_.find("format_version");
  if (!format || !format->is_string() || format->as_string() != "phongsplat-store")
    throw InputError(meta_path, 0, 1, "\"format\": \"phongsplat-store\"");
  if (!version || !version->is_number() || version->as_number() != double(kStoreFormatVersion))
    throw InputError(meta_path, 0, 1, "format_version " + std::to_string(kStoreFormatVersion));
  const JsonValue* cube = meta_.find("cube");
  const JsonValue* origin = cube ? cube->find("origin") : nullptr;
  const JsonValue* size = cube ? cube->find("size") : nullptr;
  if (!origin || !origin->is_array() || origin->as_array().size() != 3 || !size || !size->is_number())
    throw InputError(meta_path, 0, 1, "\"cube\": {\"origin\": [x, y, z], \"size\": s}");
  for (int i = 0; i < 3; ++i) cube_.origin[i] = origin->as_array()[std::size_t(i)].as_number();
  cube_.size = size->as_number();
  nodes_ = read_hierarchy(dir_ + "/hierarchy.bin");
}

long Store::find(const NodeKey& key) const {
  const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), key,
                                   [](const NodeRecord& r, const NodeKey& k) { return r.key < k; });
  return it != nodes_.end() && it->key == key ? long(it - nodes_.begin()) : -1;
}

std::string Store::payload_path(std::uint32_t file) const {
  return dir_ + "/chunks/" + (file == 0 ? std::string("top") : std::to_string(file - 1)) + ".bin";
}

std::vector<Splat> Store::read_splats(const NodeRecord& node, std::vector<std::uint8_t>* octants) const {
  const std::string path = payload_path(node.file);
  std::vector<std::uint8_t> bytes(std::size_t(node.splat_count) * sizeof(CompactSplat));
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path, node.offset, 0, "a readable payload file");
  const bool ok = std::fseek(f, long(node.offset), SEEK_SET) == 0 &&
                  std::fread(bytes.data(), 1, bytes.size(), f) == bytes.size();
  std::fclose(f);
  if (!ok) throw InputError(path, node.offset, 0, std::to_string(bytes.size()) + " payload bytes of node " + node.key.name());
  if (crc32(bytes.data(), bytes.size()) != node.checksum)
    throw InputError(path, node.offset, 0, "the CRC-32 recorded for node " + node.key.name() + " (payload corrupt)");
  const Bounds box = cube_.box(node.key);
  const NodeFrame frame{box.min, box.max};
  std::vector<Splat> out(node.splat_count);
  if (octants) octants->resize(node.splat_count);
  for (std::size_t i = 0; i < out.size(); ++i) {
    CompactSplat c;
    std::copy_n(bytes.data() + i * sizeof c.bytes, sizeof c.bytes, c.bytes);
    std::uint8_t oct = 0;
    out[i] = decode_splat(c, frame, &oct);
    if (octants) (*octants)[i] = oct;
  }
  return out;
}

int Store::depth() const {
  int d = 0;
  for (const NodeRecord& n : nodes_) d = std::max(d, int(n.key.level));
  return d;
}

std::vector<const NodeRecord*> Store::cut(int level) const {
  std::vector<const NodeRecord*> out;
  for (const NodeRecord& n : nodes_)
    if (level < 0 ? n.is_leaf() : (n.key.level == level || (n.is_leaf() && n.key.level < level))) out.push_back(&n);
  return out;
}

std::vector<Splat> Store::read_cut(int level, double* geometric_error) const {
  std::vector<Splat> out;
  double error = 0.0;
  for (const NodeRecord* n : cut(level)) {
    const std::vector<Splat> s = read_splats(*n);
    out.insert(out.end(), s.begin(), s.end());
    error = std::max(error, double(n->geometric_error));
  }
  if (geometric_error) *geometric_error = error;
  return out;
}

}  // namespace ps
