// OpenVDB (Museth 2013) as the preprocessor's sparse index: counting points per cell without dense arrays
// (a city tile with empty space costs nothing), looking cells up, and the store's occupancy grid.
#include "preprocess/vdb_grids.h"

#include "io/input_error.h"
#include "io/store_format.h"

#include <openvdb/io/Stream.h>
#include <openvdb/math/DDA.h>
#include <openvdb/math/Ray.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <cstdio>
#include <mutex>
#include <sstream>

namespace ps {
namespace {

void init_vdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::Coord coord(const glm::ivec3& c) { return openvdb::Coord(c.x, c.y, c.z); }

}  // namespace

// The grid's world frame: cell (i,j,k) covers origin + voxel * [i, i+1) etc. Kept beside the grid rather
// than read from its OpenVDB transform, which cannot hold a voxel below ~1.4e-5 (math::ScaleMap refuses a
// scale whose determinant is under 3e-15: "Non-zero scale values required"), i.e. any store of an object a
// few millimetres across in metres. write() records it as grid metadata; the transform carries it too
// whenever OpenVDB can represent it, for other tools reading the file.
constexpr const char* kVoxelMeta = "phongsplat_voxel_size";
constexpr const char* kOriginMeta = "phongsplat_origin";
constexpr double kSmallestTransformVoxel = 1e-4;  // det 1e-12, far above ScaleMap's 3e-15

struct SparseIntGrid::Impl {
  openvdb::Int32Grid::Ptr grid;
  openvdb::Int32Grid::Accessor acc;
  double voxel = 1.0;
  openvdb::Vec3d origin{-0.5};  // a grid never written: index space, cell i centred on i
  explicit Impl(openvdb::Int32Grid::Ptr g) : grid(std::move(g)), acc(grid->getAccessor()) {}
};

SparseIntGrid::SparseIntGrid(std::int32_t background) {
  init_vdb();
  impl_ = std::make_unique<Impl>(openvdb::Int32Grid::create(background));
}
SparseIntGrid::~SparseIntGrid() = default;
SparseIntGrid::SparseIntGrid(SparseIntGrid&&) noexcept = default;
SparseIntGrid& SparseIntGrid::operator=(SparseIntGrid&&) noexcept = default;

void SparseIntGrid::add(const glm::ivec3& cell, std::int32_t delta) {
  const openvdb::Coord c = coord(cell);
  impl_->acc.setValue(c, impl_->acc.getValue(c) + delta);
}

void SparseIntGrid::set(const glm::ivec3& cell, std::int32_t value) { impl_->acc.setValue(coord(cell), value); }

std::int32_t SparseIntGrid::get(const glm::ivec3& cell) const { return impl_->acc.getValue(coord(cell)); }

bool SparseIntGrid::is_active(const glm::ivec3& cell) const { return impl_->acc.isValueOn(coord(cell)); }

std::uint64_t SparseIntGrid::active_count() const { return impl_->grid->activeVoxelCount(); }

void SparseIntGrid::for_each_active(const std::function<void(const glm::ivec3&, std::int32_t)>& visit) const {
  for (auto it = impl_->grid->cbeginValueOn(); it; ++it) {
    if (!it.isVoxelValue()) {  // a tile: every voxel of its box is active with this value
      const openvdb::CoordBBox box = it.getBoundingBox();
      for (auto c = box.begin(); c; ++c) visit({(*c).x(), (*c).y(), (*c).z()}, *it);
      continue;
    }
    const openvdb::Coord c = it.getCoord();
    visit({c.x(), c.y(), c.z()}, *it);
  }
}

FileDigest SparseIntGrid::write(const std::string& path, const std::string& name, double voxel_size,
                                const glm::dvec3& origin) const {
  openvdb::Int32Grid::Ptr g = impl_->grid->deepCopy();
  g->setName(name);
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size) || !std::isfinite(origin.x) || !std::isfinite(origin.y) ||
      !std::isfinite(origin.z))
    throw std::invalid_argument("SparseIntGrid::write: a finite voxel size > 0 and a finite origin");
  g->insertMeta(kVoxelMeta, openvdb::DoubleMetadata(voxel_size));
  g->insertMeta(kOriginMeta, openvdb::Vec3DMetadata(openvdb::Vec3d(origin.x, origin.y, origin.z)));
  // OpenVDB puts index i at the voxel's centre: voxel i covers origin + voxel_size * [i, i+1). A voxel
  // too small for its transform leaves the transform at index space (voxel 1, cell i covering [i, i+1)).
  const bool representable = voxel_size >= kSmallestTransformVoxel;
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(representable ? voxel_size : 1.0);
  if (representable)
    xf->postTranslate(openvdb::Vec3d(origin.x, origin.y, origin.z) + 0.5 * voxel_size);
  else
    xf->postTranslate(openvdb::Vec3d(0.5));
  g->setTransform(xf);
  g->setGridClass(openvdb::GRID_UNKNOWN);
  std::ostringstream os(std::ios::binary);
  openvdb::io::Stream(os).write(openvdb::GridCPtrVec{g});
  std::string bytes = os.str();
  // Archive::writeHeader: magic (8), file version (4), library version (4 + 4), grid-offset flag (1), then
  // a random UUID as 36 ASCII characters. Make it a function of the content so equal grids give equal files.
  constexpr std::size_t kUuidAt = 21, kUuidLen = 36;
  if (bytes.size() > kUuidAt + kUuidLen && bytes[kUuidAt + 8] == '-' && bytes[kUuidAt + 13] == '-') {
    const std::uint32_t a = crc32(bytes.data() + kUuidAt + kUuidLen, bytes.size() - kUuidAt - kUuidLen);
    const std::uint32_t b = crc32(&a, sizeof a, 0x5053u);
    char uuid[40];
    std::snprintf(uuid, sizeof uuid, "%08x-%04x-%04x-%04x-%04x%08x", a, b >> 16, 0x4000u | (b & 0x0fffu),
                  0x8000u | (a >> 20 & 0x3fffu), b & 0xffffu, a ^ b);
    bytes.replace(kUuidAt, kUuidLen, uuid, kUuidLen);
  }
  write_file_atomic(path, bytes.data(), bytes.size());
  return {bytes.size(), crc32(bytes.data(), bytes.size())};
}

SparseIntGrid SparseIntGrid::read(const std::string& path, const std::string& name,
                                  const std::optional<FileDigest>& expected) {
  init_vdb();
  try {
    // The bytes checked are the bytes parsed: read once, checked, then moved into the stream OpenVDB
    // parses (no second copy of the file is kept).
    std::istringstream in(std::ios::binary);
    {
      const std::vector<std::uint8_t> bytes = read_file_bytes(path);
      if (expected && bytes.size() != expected->bytes)
        throw InputError(path, 0, 0, std::to_string(expected->bytes) + " bytes, as meta.json records (found " +
                                         std::to_string(bytes.size()) + "; the file is damaged)");
      if (expected && crc32(bytes.data(), bytes.size()) != expected->crc32)
        throw InputError(path, 0, 0, "the CRC-32 meta.json records (the file is damaged)");
      in.str(std::string(bytes.begin(), bytes.end()));  // C++20: the string is moved in, not copied
    }
    openvdb::io::Stream stream(in, /*delayLoad=*/false);  // true would copy the bytes to a temporary file
    openvdb::GridBase::Ptr base;
    for (const openvdb::GridBase::Ptr& grid : *stream.getGrids())
      if (grid && grid->getName() == name) base = grid;
    if (!base) throw InputError(path, 0, 0, "an OpenVDB file with a grid named '" + name + "'");
    openvdb::Int32Grid::Ptr g = openvdb::gridPtrCast<openvdb::Int32Grid>(base);
    if (!g) throw InputError(path, 0, 0, "grid '" + name + "' of type Int32");
    if (g->tree().activeTileCount() > 0)
      throw InputError(path, 0, 0, "grid '" + name + "' holding active voxels only, no active tiles (found " +
                                       std::to_string(g->tree().activeTileCount()) + " tiles)");
    SparseIntGrid out(g->background());
    out.impl_ = std::make_unique<Impl>(g);
    const auto voxel = g->getMetadata<openvdb::DoubleMetadata>(kVoxelMeta);
    const auto origin = g->getMetadata<openvdb::Vec3DMetadata>(kOriginMeta);
    if (voxel && origin) {
      const openvdb::Vec3d o = origin->value();
      if (!(voxel->value() > 0.0) || !std::isfinite(voxel->value()) || !std::isfinite(o[0]) || !std::isfinite(o[1]) ||
          !std::isfinite(o[2]))
        throw InputError(path, 0, 0, "grid '" + name + "' with a finite voxel size > 0 and a finite origin");
      out.impl_->voxel = voxel->value();
      out.impl_->origin = o;
    } else {  // a file from before the metadata: its transform is the frame
      const openvdb::math::Transform& xf = g->transform();
      if (!xf.isLinear() || !g->hasUniformVoxels())
        throw InputError(path, 0, 0, "grid '" + name + "' with a uniform linear transform");
      out.impl_->voxel = xf.voxelSize()[0];
      out.impl_->origin = xf.indexToWorld(openvdb::Vec3d(-0.5));
    }
    return out;
  } catch (const openvdb::Exception& e) {
    throw InputError(path, 0, 0, std::string("an OpenVDB file with grid '") + name + "' (" + e.what() + ")");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // OpenVDB sizes some buffers from the file before checking them (io::bloscFromStream: a damaged size
    // asks for terabytes, std::bad_alloc; found by fuzz_store): the file is what is wrong.
    throw InputError(path, 0, 0, std::string("an OpenVDB file with grid '") + name + "' (reading it failed: " +
                                     e.what() + ")");
  }
}

double SparseIntGrid::voxel_size() const { return impl_->voxel; }

bool SparseIntGrid::trace(const glm::dvec3& origin, const glm::dvec3& dir, double t0, double t1,
                          const RayVisit& visit) const {
  using RayT = openvdb::math::Ray<double>;
  using Vec3 = openvdb::Vec3d;
  // Index space with voxel i covering [i, i+1), so that the DDA's floor() names the voxel. The map is
  // linear: t carries over unchanged.
  const double inv = 1.0 / impl_->voxel;
  const Vec3 o = (Vec3(origin.x, origin.y, origin.z) - impl_->origin) * inv;
  const Vec3 d = Vec3(dir.x, dir.y, dir.z) * inv;
  if (!(d.lengthSqr() > 0.0) || !(t1 >= t0)) return false;
  // Clip to the active voxels' box (slab test) so that the walk never starts far outside the data.
  const openvdb::CoordBBox box = impl_->grid->evalActiveVoxelBoundingBox();
  if (box.empty()) return false;
  for (int a = 0; a < 3; ++a) {
    const double lo = box.min()[a], hi = box.max()[a] + 1.0;
    if (d[a] == 0.0) {
      if (o[a] < lo || o[a] >= hi) return false;
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return false;
  const RayT ray(o, d, t0, t1);
  auto& acc = impl_->acc;
  using Leaf = openvdb::Int32Grid::TreeType::LeafNodeType;
  openvdb::math::DDA<RayT, Leaf::LOG2DIM> nodes(ray);
  do {
    const double n_enter = nodes.time(), n_exit = nodes.next();
    const openvdb::Coord& c = nodes.voxel();
    const bool occupied = acc.probeConstLeaf(c) != nullptr || acc.isValueOn(c);  // a leaf, or an active tile
    if (!occupied) continue;
    openvdb::math::DDA<RayT, 0> voxels(ray, n_enter, n_exit);
    do {
      const openvdb::Coord& v = voxels.voxel();
      // The node walk and the voxel walk can disagree by a rounding step at the node's faces.
      if ((v.x() >> Leaf::LOG2DIM) != (c.x() >> Leaf::LOG2DIM) || (v.y() >> Leaf::LOG2DIM) != (c.y() >> Leaf::LOG2DIM) ||
          (v.z() >> Leaf::LOG2DIM) != (c.z() >> Leaf::LOG2DIM))
        continue;
      if (acc.isValueOn(v) && visit({v.x(), v.y(), v.z()}, acc.getValue(v), voxels.time(), voxels.next()))
        return true;
    } while (voxels.step());
  } while (nodes.step());
  return false;
}

}  // namespace ps
