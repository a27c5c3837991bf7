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

struct SparseIntGrid::Impl {
  openvdb::Int32Grid::Ptr grid;
  openvdb::Int32Grid::Accessor acc;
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

void SparseIntGrid::write(const std::string& path, const std::string& name, double voxel_size,
                          const glm::dvec3& origin) const {
  openvdb::Int32Grid::Ptr g = impl_->grid->deepCopy();
  g->setName(name);
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(voxel_size);
  // OpenVDB puts index i at the voxel's centre: voxel i covers origin + voxel_size * [i, i+1).
  xf->postTranslate(openvdb::Vec3d(origin.x, origin.y, origin.z) + 0.5 * voxel_size);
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
}

SparseIntGrid SparseIntGrid::read(const std::string& path, const std::string& name) {
  init_vdb();
  try {
    openvdb::io::File file(path);
    file.open(false);
    openvdb::GridBase::Ptr base = file.readGrid(name);
    file.close();
    openvdb::Int32Grid::Ptr g = openvdb::gridPtrCast<openvdb::Int32Grid>(base);
    if (!g) throw InputError(path, 0, 0, "grid '" + name + "' of type Int32");
    SparseIntGrid out(g->background());
    out.impl_ = std::make_unique<Impl>(g);
    return out;
  } catch (const openvdb::Exception& e) {
    throw InputError(path, 0, 0, std::string("an OpenVDB file with grid '") + name + "' (" + e.what() + ")");
  }
}

double SparseIntGrid::voxel_size() const { return impl_->grid->transform().voxelSize()[0]; }

bool SparseIntGrid::trace(const glm::dvec3& origin, const glm::dvec3& dir, double t0, double t1,
                          const RayVisit& visit) const {
  using RayT = openvdb::math::Ray<double>;
  using Vec3 = openvdb::Vec3d;
  const openvdb::math::Transform& xf = impl_->grid->transform();
  // Index space with voxel i covering [i, i+1) (the transform puts i at the voxel's centre), so that the
  // DDA's floor() names the voxel. The transform is linear: t carries over unchanged.
  const Vec3 o = xf.worldToIndex(Vec3(origin.x, origin.y, origin.z)) + Vec3(0.5);
  const Vec3 d = xf.worldToIndex(Vec3(origin.x + dir.x, origin.y + dir.y, origin.z + dir.z)) + Vec3(0.5) - o;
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
