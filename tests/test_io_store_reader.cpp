// The store reader (io/store_reader.h) on a store written here from known splats: a root over four chunk
// subtrees, three levels, payloads in chunks/top.bin and four chunk files, one node without splats.
// What test_io_store.cpp does not cover: a missing hierarchy.bin or meta.json, a meta.json whose
// counts.chunks disagrees with the files, lookup by key of every node (and of keys that are not there),
// read_splats returning exactly each record's splats (count, octants, the bytes at its offset decoded in
// its own box), cuts, a payload CRC mismatch through read_splats, meta() outliving a copied Store, and
// two Stores opened at once in two threads reading the same bytes.
#include "geom/random.h"
#include "io/atomic_file.h"
#include "io/input_error.h"
#include "io/store_format.h"
#include "io/store_reader.h"
#include "splat/compact_splat.h"

#include "test_tmp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <latch>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace ps {
namespace {

namespace fs = std::filesystem;

// The box of a key from docs/FORMAT.md ("Octree"): origin + size / 2^l * [x, x+1) x [y, y+1) x [z, z+1).
NodeFrame box_of(const StoreCube& cube, const NodeKey& k) {
  const double side = cube.size / double(1u << k.level);
  const glm::dvec3 lo = cube.origin + side * glm::dvec3(double(k.x), double(k.y), double(k.z));
  return {lo, lo + glm::dvec3(side)};
}

bool same_splat(const Splat& a, const Splat& b) {
  return a.center == b.center && a.axis_u == b.axis_u && a.axis_v == b.axis_v && a.normal == b.normal &&
         a.alpha == b.alpha && a.beta == b.beta && a.color == b.color && a.clip[0].a == b.clip[0].a &&
         a.clip[0].b == b.clip[0].b && a.clip[0].c == b.clip[0].c && a.clip[1].a == b.clip[1].a &&
         a.clip[1].b == b.clip[1].b && a.clip[1].c == b.clip[1].c;
}

// One node as written: its record, the splats it was given and the 32-byte codes of its payload.
struct WrittenNode {
  NodeRecord record;
  std::vector<Splat> original;
  std::vector<std::uint8_t> octants;
  std::vector<std::uint8_t> bytes;
};

// A store written from scratch. Root L0 (chunks/top.bin) with children in octants 0, 3, 5 and 6, each the
// root of a chunk subtree (chunks/<c>.bin) with some children of its own, some of which have children:
// 3 levels below the root. Each node gets 0..12 random splats (the first chunk root none), centred in
// its box, in octants of existing children for inner nodes, grouped by octant.
struct WrittenStore {
  std::string dir;
  StoreCube cube{{100.0, -50.0, 7.25}, 16.0};
  std::vector<WrittenNode> nodes;  // sorted by key
  std::uint32_t chunk_files = 4;
  std::uint64_t splats = 0;

  explicit WrittenStore(const std::string& name) : dir(test::scratch_for_test(name)) {
    fs::remove_all(dir);
    fs::create_directories(dir + "/chunks");
    SplitMix64 rng(29);
    // The keys, then which file each node's payload goes to.
    std::map<NodeKey, std::uint32_t> file_of;  // std::map orders by NodeKey::operator<
    file_of[NodeKey{}] = 0;
    const int roots[4] = {0, 3, 5, 6};
    for (std::uint32_t c = 0; c < 4; ++c) {
      const NodeKey r = NodeKey{}.child(roots[c]);
      file_of[r] = c + 1;
      for (int o = 0; o < 8; ++o) {
        if (rng.next() % 2) continue;
        const NodeKey k = r.child(o);
        file_of[k] = c + 1;
        if (rng.next() % 3 == 0)
          for (int g = 0; g < 8; ++g)
            if (rng.next() % 3 == 0) file_of[k.child(g)] = c + 1;
      }
    }
    std::vector<std::vector<std::uint8_t>> payload(1 + chunk_files);
    for (const auto& [key, file] : file_of) {
      WrittenNode n;
      n.record.key = key;
      for (int o = 0; o < 8; ++o)
        if (file_of.count(key.child(o))) n.record.child_mask |= std::uint8_t(1u << o);
      n.record.file = file;
      const NodeFrame box = box_of(cube, key);
      const double side = box.max.x - box.min.x;
      const std::uint32_t count = key == NodeKey{}.child(0) ? 0u : std::uint32_t(rng.next() % 13);
      for (std::uint32_t i = 0; i < count; ++i) {
        Splat s;
        s.center = box.min + side * glm::dvec3(rng.uniform(0.05, 0.95), rng.uniform(0.05, 0.95), rng.uniform(0.05, 0.95));
        const glm::dvec3 u = glm::normalize(glm::dvec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
        const glm::dvec3 w = glm::normalize(glm::cross(u, glm::dvec3(0.3, -0.5, 0.8)));
        s.axis_u = glm::vec3(u * side * rng.uniform(0.01, 0.2));
        s.axis_v = glm::vec3(w * side * rng.uniform(0.01, 0.2));
        s.normal = glm::vec3(glm::normalize(glm::cross(u, w)));
        s.alpha = float(rng.uniform(-0.3, 0.3));
        s.beta = float(rng.uniform(-0.3, 0.3));
        s.color = glm::u8vec3(std::uint8_t(rng.next()), std::uint8_t(rng.next()), std::uint8_t(rng.next()));
        std::uint8_t octant = std::uint8_t(rng.next() % 8);
        while (!n.record.is_leaf() && !(n.record.child_mask >> octant & 1)) octant = std::uint8_t((octant + 1) % 8);
        n.original.push_back(s);
        n.octants.push_back(octant);
      }
      // Grouped by octant, stably.
      std::vector<std::size_t> order(count);
      for (std::size_t i = 0; i < count; ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return n.octants[a] < n.octants[b]; });
      std::vector<Splat> sorted;
      std::vector<std::uint8_t> sorted_octants;
      for (std::size_t i : order) sorted.push_back(n.original[i]), sorted_octants.push_back(n.octants[i]);
      n.original = sorted;
      n.octants = sorted_octants;
      for (std::size_t i = 0; i < count; ++i) {
        const CompactSplat c = encode_splat(n.original[i], box, n.octants[i]);
        n.bytes.insert(n.bytes.end(), c.bytes, c.bytes + 32);
        ++n.record.octant_count[n.octants[i]];
      }
      n.record.splat_count = count;
      std::vector<std::uint8_t>& out = payload[file];
      n.record.offset = out.size();
      out.insert(out.end(), n.bytes.begin(), n.bytes.end());
      n.record.checksum = crc32(n.bytes.data(), n.bytes.size());
      n.record.geometric_error = float(0.01 * side);
      n.record.spacing = float(side / 128.0);
      n.record.bounds = {box.min, box.max};
      splats += count;
      nodes.push_back(n);
    }
    for (std::uint32_t f = 0; f <= chunk_files; ++f)
      write_file_atomic(payload_path(f), payload[f].data(), payload[f].size());
    write_meta(chunk_files);
    write_hierarchy(hierarchy(), records(), cube);
  }
  std::string hierarchy() const { return dir + "/hierarchy.bin"; }
  std::string meta() const { return dir + "/meta.json"; }
  std::string payload_path(std::uint32_t f) const {
    return dir + "/chunks/" + (f == 0 ? std::string("top") : std::to_string(f - 1)) + ".bin";
  }
  std::vector<NodeRecord> records() const {
    std::vector<NodeRecord> r;
    for (const WrittenNode& n : nodes) r.push_back(n.record);
    return r;
  }
  void write_meta(std::uint32_t chunks) const {
    std::ofstream f(meta(), std::ios::trunc);
    f.precision(17);
    f << R"({"format": "phongsplat-store", "format_version": 3, "cube": {"origin": [)" << cube.origin.x << ", "
      << cube.origin.y << ", " << cube.origin.z << R"(], "size": )" << cube.size << R"(}, "counts": {"chunks": )"
      << chunks << R"(, "nodes": )" << nodes.size() << R"(, "splats": )" << splats
      << R"(}, "parameters": {"epsilon": 0.125, "leaf_max": 4096}})";
  }
};

TEST(StoreReaderOpen, TheWrittenStoreOpensIntact) {
  const WrittenStore w("intact");
  const Store store(w.dir);
  ASSERT_EQ(store.nodes().size(), w.nodes.size());
  EXPECT_GT(w.nodes.size(), 12u) << "the fixture should have a few dozen nodes";
  EXPECT_EQ(store.payload_file_count(), 5u);
  EXPECT_EQ(store.damaged_nodes(), 0u);
  EXPECT_EQ(store.depth(), 3);
  EXPECT_EQ(store.cube().origin, w.cube.origin);
  EXPECT_EQ(store.cube().size, w.cube.size);
  for (std::uint32_t f = 0; f < 5; ++f) EXPECT_EQ(store.payload_path(f), w.payload_path(f));
}

// Every node by its key at its own index; keys without a record (children of leaves, missing siblings,
// below the deepest level, coordinates past a level's range) give -1.
TEST(StoreReaderOpen, EveryNodeIsFoundByItsKeyAndNoOtherKeyIs) {
  const WrittenStore w("find");
  const Store store(w.dir);
  std::set<std::tuple<int, std::uint32_t, std::uint32_t, std::uint32_t>> present;
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    const NodeKey& k = w.nodes[i].record.key;
    present.insert({k.level, k.x, k.y, k.z});
    EXPECT_EQ(store.find(k), long(i)) << k.name();
    EXPECT_EQ(store.nodes()[i].key, k);
  }
  std::size_t absent = 0;
  for (int level = 0; level <= 4; ++level) {
    const std::uint32_t cells = 1u << level;
    for (std::uint32_t x = 0; x < cells; ++x)
      for (std::uint32_t y = 0; y < cells; ++y)
        for (std::uint32_t z = 0; z < cells; ++z) {
          if (present.count({level, x, y, z})) continue;
          ++absent;
          EXPECT_EQ(store.find(NodeKey{std::uint8_t(level), x, y, z}), -1) << level << " " << x << " " << y << " " << z;
        }
  }
  EXPECT_GT(absent, 4000u);
  EXPECT_EQ(store.find(NodeKey{1, 2, 0, 0}), -1) << "x past level 1's two cells";
  EXPECT_EQ(store.find(NodeKey{0, 1, 0, 0}), -1);
  EXPECT_EQ(store.find(NodeKey{20, 0, 0, 0}), -1);
}

// read_splats gives exactly the splats the record counts: splat_count of them, octants grouped and
// counted as octant_count says, each the 32 bytes at the record's offset decoded in the node's own box
// (the bytes read here with an ifstream), each centre where the splat written was (a reader that used
// another node's offset or box would move them), and the payload's CRC-32 the record's.
TEST(StoreReaderSplats, ReadSplatsReturnsExactlyEachRecordsSplats) {
  const WrittenStore w("splats");
  const Store store(w.dir);
  std::size_t total = 0, empty = 0;
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    const WrittenNode& n = w.nodes[i];
    const NodeRecord& r = store.nodes()[i];
    SCOPED_TRACE(r.key.name());
    EXPECT_EQ(r.splat_count, n.original.size());
    EXPECT_EQ(r.octant_count, n.record.octant_count);
    EXPECT_EQ(r.file, n.record.file);
    EXPECT_EQ(r.offset, n.record.offset);
    std::vector<std::uint8_t> octants;
    const std::vector<Splat> got = store.read_splats(r, &octants);
    ASSERT_EQ(got.size(), n.original.size());
    ASSERT_EQ(octants.size(), got.size());
    EXPECT_EQ(octants, n.octants);
    std::array<std::uint32_t, 8> histogram{};
    for (std::uint8_t o : octants) ++histogram[o];
    EXPECT_EQ(histogram, r.octant_count);
    EXPECT_TRUE(std::is_sorted(octants.begin(), octants.end()));
    // The bytes at the record's place in the file, read here.
    std::ifstream f(w.payload_path(r.file), std::ios::binary);
    f.seekg(std::streamoff(r.offset));
    std::vector<std::uint8_t> raw(32 * std::size_t(r.splat_count));
    f.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size()));
    ASSERT_TRUE(f.good() || raw.empty());
    EXPECT_EQ(raw, n.bytes);
    EXPECT_EQ(crc32(raw.data(), raw.size()), r.checksum);
    const NodeFrame box = box_of(w.cube, r.key);
    const double side = box.max.x - box.min.x;
    for (std::size_t s = 0; s < got.size(); ++s) {
      CompactSplat c;
      std::memcpy(c.bytes, raw.data() + 32 * s, 32);
      EXPECT_TRUE(same_splat(got[s], decode_splat(c, box))) << "splat " << s;
      // compact_splat.h: centres within (max - min) / 131070 per axis.
      EXPECT_LE(glm::length(got[s].center - n.original[s].center), 2.0 * side / 131070.0) << "splat " << s;
      EXPECT_EQ(got[s].color, n.original[s].color);
    }
    total += got.size();
    empty += got.empty();
  }
  EXPECT_EQ(total, w.splats);
  EXPECT_GE(empty, 1u) << "the fixture has a node without splats";
  EXPECT_EQ(store.meta()["counts"]["splats"].whole(0, ~0ull), total);
}

// cut(level): the nodes at that level and the leaves above it, each surface region once (no node and its
// ancestor both); cut(-1): the leaves. read_cut: their splats in node order, and the largest error.
TEST(StoreReaderSplats, CutsAreTheLevelsNodesAndTheLeavesAbove) {
  const WrittenStore w("cuts");
  const Store store(w.dir);
  for (int level = -1; level <= store.depth() + 1; ++level) {
    SCOPED_TRACE(level);
    std::vector<std::size_t> expected;
    for (std::size_t i = 0; i < w.nodes.size(); ++i) {
      const NodeRecord& r = w.nodes[i].record;
      const bool leaf = r.child_mask == 0;
      if (level < 0 ? leaf : (r.key.level == level || (leaf && r.key.level < level))) expected.push_back(i);
    }
    const std::vector<const NodeRecord*> cut = store.cut(level);
    std::vector<std::size_t> got;
    for (const NodeRecord* n : cut) got.push_back(std::size_t(n - store.nodes().data()));
    EXPECT_EQ(got, expected);
    // Each written node lies under exactly one cut node or above the cut (a complete, non-overlapping cut).
    for (const WrittenNode& n : w.nodes) {
      int under = 0;
      for (const NodeRecord* c : cut)
        under += c->key.level <= n.record.key.level && n.record.key.ancestor(c->key.level) == c->key;
      const bool above = std::any_of(cut.begin(), cut.end(), [&](const NodeRecord* c) {
        return c->key.level > n.record.key.level && c->key.ancestor(n.record.key.level) == n.record.key;
      });
      EXPECT_EQ(under + int(above), 1) << n.record.key.name();
    }
    double err = -1.0, want = 0.0;
    const std::vector<Splat> splats = store.read_cut(level, &err);
    std::vector<Splat> concatenated;
    for (std::size_t i : expected) {
      const std::vector<Splat> own = store.read_splats(store.nodes()[i]);
      concatenated.insert(concatenated.end(), own.begin(), own.end());
      want = std::max(want, double(w.nodes[i].record.geometric_error));
    }
    ASSERT_EQ(splats.size(), concatenated.size());
    for (std::size_t s = 0; s < splats.size(); ++s) EXPECT_TRUE(same_splat(splats[s], concatenated[s])) << s;
    EXPECT_EQ(err, want);
  }
}

TEST(StoreReaderOpen, AMissingHierarchyFailsTheOpenNamingIt) {
  const WrittenStore w("nohierarchy");
  fs::remove(w.hierarchy());
  try {
    const Store store(w.dir);
    ADD_FAILURE() << "a store without hierarchy.bin opened";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), w.hierarchy()) << e.what();
  }
  // An empty one, and one cut inside its first record.
  std::ofstream(w.hierarchy(), std::ios::binary | std::ios::trunc);
  EXPECT_THROW(Store s(w.dir), InputError);
  write_hierarchy(w.hierarchy(), w.records(), w.cube);
  fs::resize_file(w.hierarchy(), kHierarchyHeaderBytes + 50);
  try {
    const Store store(w.dir);
    ADD_FAILURE() << "a store with a cut hierarchy.bin opened";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), w.hierarchy()) << e.what();
  }
}

TEST(StoreReaderOpen, AMissingMetaFailsTheOpenNamingTheDirectory) {
  const WrittenStore w("nometa");
  fs::remove(w.meta());
  try {
    const Store store(w.dir);
    ADD_FAILURE() << "a store without meta.json opened";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), w.dir) << e.what();
    EXPECT_NE(std::string(e.what()).find("meta.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Store s(w.dir + "/no such store"), InputError);
}

// counts.chunks is the number of chunk files the records may name (payload_file_count = 1 + it).
// Fewer than the records use: the first record naming a file past it fails the open (hierarchy.bin, its
// offset), and StoreOpen::collect lists every such record, nothing else. More than exist: no record
// names the extra files, so the store opens undamaged and reads.
TEST(StoreReaderOpen, ChunkCountsDisagreeingWithTheFiles) {
  WrittenStore w("chunkcount");
  for (const std::uint32_t claimed : {3u, 1u, 0u}) {
    SCOPED_TRACE(claimed);
    w.write_meta(claimed);
    std::size_t first = w.nodes.size();
    std::set<std::size_t> beyond;
    for (std::size_t i = 0; i < w.nodes.size(); ++i)
      if (w.nodes[i].record.file > claimed) beyond.insert(i), first = std::min(first, i);
    ASSERT_FALSE(beyond.empty());
    try {
      const Store store(w.dir);
      ADD_FAILURE() << "opened with counts.chunks " << claimed;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), w.hierarchy()) << e.what();
      EXPECT_EQ(e.offset(), kHierarchyHeaderBytes + first * kNodeRecordBytes) << e.what();
      EXPECT_NE(std::string(e.what()).find(w.nodes[first].record.key.name()), std::string::npos) << e.what();
    }
    const Store collected(w.dir, StoreOpen::collect);
    std::set<std::size_t> listed;
    for (const auto& [i, what] : collected.structural_problems()) listed.insert(i);
    EXPECT_EQ(listed, beyond);
    EXPECT_EQ(collected.damaged_nodes(), beyond.size());
    EXPECT_EQ(collected.payload_file_count(), claimed + 1);
  }
  w.write_meta(7);  // three files more than there are
  const Store store(w.dir);
  EXPECT_EQ(store.payload_file_count(), 8u);
  EXPECT_EQ(store.damaged_nodes(), 0u);
  for (std::size_t i = 0; i < w.nodes.size(); ++i) EXPECT_EQ(store.read_splats(store.nodes()[i]).size(), w.nodes[i].original.size());
  // A chunk file the records need, deleted: its nodes (those with splats) are damaged, the others read.
  fs::remove(w.payload_path(2));
  const Store missing(w.dir);
  std::size_t expected = 0;
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    const bool needs = w.nodes[i].record.file == 2 && w.nodes[i].record.splat_count > 0;
    expected += needs;
    EXPECT_EQ(missing.damage(i).empty(), !needs) << w.nodes[i].record.key.name() << ": " << missing.damage(i);
    if (needs) {
      EXPECT_THROW(missing.read_splats(missing.nodes()[i]), InputError);
    } else {
      EXPECT_EQ(missing.read_splats(missing.nodes()[i]).size(), w.nodes[i].original.size());
    }
  }
  EXPECT_EQ(missing.damaged_nodes(), expected);
  EXPECT_GT(expected, 0u);
}

// counts.chunks above the node count cannot be (every chunk file holds a node): the open fails naming the
// member instead of sizing per-file tables by it (4e9 chunks asked for 16 GB of file descriptors before).
TEST(StoreReaderOpen, MoreChunkFilesThanNodesFailTheOpen) {
  WrittenStore w("toomanychunks");
  for (const std::uint64_t claimed : {std::uint64_t(w.nodes.size()) + 1, std::uint64_t(4000000000u)}) {
    w.write_meta(std::uint32_t(claimed));
    try {
      const Store s(w.dir);
      ADD_FAILURE() << "opened with counts.chunks " << claimed;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), w.meta());
      EXPECT_NE(std::string(e.what()).find("\"counts\".\"chunks\": expected at most"), std::string::npos) << e.what();
    }
  }
  w.write_meta(std::uint32_t(w.nodes.size()));
  EXPECT_NO_THROW(const Store s(w.dir));
}

// A flipped byte in a payload: read_splats of that node throws an InputError naming the payload file, the
// record's offset, the node and the CRC; every other node still reads. A node with no splats whose
// checksum is not that of no bytes (0) throws too.
TEST(StoreReaderSplats, ACorruptPayloadIsAnErrorNamingTheNode) {
  WrittenStore w("crc");
  std::size_t victim = w.nodes.size();
  for (std::size_t i = 0; i < w.nodes.size() && victim == w.nodes.size(); ++i)
    if (w.nodes[i].record.file == 3 && w.nodes[i].record.splat_count > 1) victim = i;
  ASSERT_LT(victim, w.nodes.size());
  const NodeRecord& v = w.nodes[victim].record;
  {
    std::fstream f(w.payload_path(v.file), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(v.offset + 32 + 5));  // the second splat's sixth byte
    f.put(char(w.nodes[victim].bytes[32 + 5] ^ 0x01));
  }
  const Store store(w.dir);
  EXPECT_EQ(store.damaged_nodes(), 0u) << "a CRC is only checked when the payload is read";
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    if (i != victim) {
      EXPECT_EQ(store.read_splats(store.nodes()[i]).size(), w.nodes[i].original.size());
      continue;
    }
    try {
      store.read_splats(store.nodes()[i]);
      ADD_FAILURE() << "a corrupt payload was decoded";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), w.payload_path(v.file)) << what;
      EXPECT_EQ(e.offset(), v.offset) << what;
      EXPECT_NE(what.find("node " + v.key.name()), std::string::npos) << what;
      EXPECT_NE(what.find("CRC"), std::string::npos) << what;
    }
  }
  // The empty node with a checksum.
  std::size_t empty = w.nodes.size();
  for (std::size_t i = 0; i < w.nodes.size(); ++i)
    if (w.nodes[i].record.splat_count == 0) empty = i;
  ASSERT_LT(empty, w.nodes.size());
  EXPECT_TRUE(store.read_splats(store.nodes()[empty]).empty());
  w.nodes[empty].record.checksum = 1;
  write_hierarchy(w.hierarchy(), w.records(), w.cube);
  const Store reopened(w.dir);
  EXPECT_THROW(reopened.read_splats(reopened.nodes()[empty]), InputError);
}

// meta(): members the open does not check read through it (and missing ones throw naming meta.json and
// the key); a copied Store's meta() stays readable after the original is gone (the document is shared).
TEST(StoreReaderOpen, MetaIsReadThroughCheckedFieldsAndOutlivesTheOriginal) {
  const WrittenStore w("meta");
  std::unique_ptr<Store> original = std::make_unique<Store>(w.dir);
  EXPECT_EQ(original->meta()["counts"]["nodes"].whole(0, ~0ull), w.nodes.size());
  EXPECT_EQ(original->meta()["parameters"]["epsilon"].number(), 0.125);
  EXPECT_EQ(original->meta()["parameters"]["leaf_max"].whole(0, ~0ull), 4096u);
  try {
    (void)original->meta()["parameters"]["rep_grid"].number();
    ADD_FAILURE() << "a missing member read as a number";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), w.meta());
    EXPECT_NE(std::string(e.what()).find(R"(key "parameters"."rep_grid")"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(original->meta()["levels"].exists());
  const Store copy = *original;
  original.reset();
  EXPECT_EQ(copy.meta()["counts"]["splats"].whole(0, ~0ull), w.splats);
  EXPECT_EQ(copy.meta()["cube"]["size"].number(), 16.0);
  EXPECT_EQ(copy.nodes().size(), w.nodes.size());
}

// Two Stores of the same directory, opened at the same moment in two threads, each reading every node
// many times: both see the same records and the same splats, which are the written ones.
TEST(StoreReaderThreads, TwoStoresOpenedAtOnceReadIdenticalSplats) {
  const WrittenStore w("threads");
  std::vector<std::vector<Splat>> seen[2];
  std::size_t records[2] = {0, 0};
  std::string failure[2];
  std::latch start(2);
  auto reader = [&](int t) {
    start.arrive_and_wait();
    try {
      const Store store(w.dir);
      records[t] = store.nodes().size();
      for (int round = 0; round < 20; ++round)
        for (std::size_t i = 0; i < store.nodes().size(); ++i) {
          std::vector<Splat> s = store.read_splats(store.nodes()[i]);
          if (round == 0) {
            seen[t].push_back(std::move(s));
          } else if (s.size() != seen[t][i].size() ||
                     !std::equal(s.begin(), s.end(), seen[t][i].begin(), same_splat)) {
            failure[t] = "node " + store.nodes()[i].key.name() + " read differently in round " + std::to_string(round);
            return;
          }
        }
    } catch (const std::exception& e) {
      failure[t] = e.what();
    }
  };
  std::thread a(reader, 0), b(reader, 1);
  a.join();
  b.join();
  EXPECT_EQ(failure[0], "");
  EXPECT_EQ(failure[1], "");
  ASSERT_EQ(records[0], w.nodes.size());
  ASSERT_EQ(records[1], w.nodes.size());
  ASSERT_EQ(seen[0].size(), w.nodes.size());
  ASSERT_EQ(seen[1].size(), w.nodes.size());
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    ASSERT_EQ(seen[0][i].size(), seen[1][i].size()) << i;
    ASSERT_EQ(seen[0][i].size(), w.nodes[i].original.size()) << i;
    const NodeFrame box = box_of(w.cube, w.nodes[i].record.key);
    for (std::size_t s = 0; s < seen[0][i].size(); ++s) {
      EXPECT_TRUE(same_splat(seen[0][i][s], seen[1][i][s])) << i << " " << s;
      CompactSplat c;
      std::memcpy(c.bytes, w.nodes[i].bytes.data() + 32 * s, 32);
      EXPECT_TRUE(same_splat(seen[0][i][s], decode_splat(c, box))) << i << " " << s;
    }
  }
}

}  // namespace
}  // namespace ps
