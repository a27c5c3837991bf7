// Procedural test surfaces streamed in batches: any number of samples with exact normals, in memory that
// does not grow with the number of samples. Sample i is a pure function of (surface, seed, i), so batches
// may be drawn in any order and size, in parallel, and always give the same points.
#pragma once

#include "geom/point_set.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace ps {

/// The surfaces ProceduralSampler streams. Lengths in metres for terrain and city.
enum class ProceduralSurface {
  sphere,   ///< AnalyticSurface::sphere: unit sphere at the origin, normals outward
  torus,    ///< AnalyticSurface::torus: major radius 1, minor radius 0.35 around z, normals outward
  terrain,  ///< height field z = terrain_height(x, y) over [0, 1000]^2, normals upward
  city,     ///< CityLayout: ground z = 0 over [0, 1000]^2 with box buildings, face normals (sharp creases)
};

/// Height of the terrain surface at (x, y): a fixed sum of a few plane sine waves (independent of any
/// seed), amplitude at most kTerrainAmplitude, slope |gradient| at most kTerrainMaxSlope everywhere.
double terrain_height(double x, double y);
/// The exact gradient (dz/dx, dz/dy) of terrain_height.
glm::dvec2 terrain_gradient(double x, double y);
inline constexpr double kTerrainAmplitude = 60.0;
inline constexpr double kTerrainMaxSlope = 1.1;

/// A box building: footprint [x0, x1] x [y0, y1] standing on the ground z = 0, flat roof at z = height.
struct Building {
  double x0, y0, x1, y1, height;
  glm::u8vec3 color;  ///< roof colour (walls are drawn a little lighter)
};

/// The city tile's building set, deterministic for the seed: [0, 1000]^2 cut into 10 x 10 blocks of
/// 100 m with 12 m wide streets between them; each block is a park or 1 to 3 x 1 to 3 lots, most lots hold
/// one building set back at least 1 m from the lot's edges (so buildings never touch), taller towards the
/// centre (3.5 m per storey, up to about 120 m). Memory is O(number of buildings).
class CityLayout {
 public:
  static constexpr double kSize = 1000.0;
  static constexpr double kBlock = 100.0;
  static constexpr double kStreet = 12.0;

  explicit CityLayout(std::uint64_t seed);

  const std::vector<Building>& buildings() const { return buildings_; }
  /// Index into buildings() of the building whose closed footprint contains (x, y), or -1. O(1).
  int building_at(double x, double y) const;
  /// True when (x, y) lies on a street (outside every block's interior).
  bool on_street(double x, double y) const;
  double footprint_area() const { return footprint_area_; }               ///< sum of footprints (= roof area)
  double wall_area() const { return wall_area_; }                         ///< sum of the four walls of every building
  double ground_area() const { return kSize * kSize - footprint_area_; }  ///< ground not under a building
  double max_height() const { return max_height_; }

 private:
  struct Block {
    int nx = 0, ny = 0;     // lots per side; 0 for a park
    std::size_t first = 0;  // index of the block's first lot in lots_
  };
  std::vector<Block> blocks_;  // 10 x 10, row-major from (0, 0)
  std::vector<int> lots_;      // building index per lot, or -1 for an empty lot
  std::vector<Building> buildings_;
  double footprint_area_ = 0.0, wall_area_ = 0.0, max_height_ = 0.0;
};

/// sRGB colour of a unit normal, (n + 1) / 2 per channel.
glm::u8vec3 normal_color(const glm::dvec3& n);

/// Streams samples of a ProceduralSurface uniform by area, with exact unit normals.
class ProceduralSampler {
 public:
  ProceduralSampler(ProceduralSurface surface, std::uint64_t seed);
  ~ProceduralSampler();
  ProceduralSampler(ProceduralSampler&&) noexcept;
  ProceduralSampler& operator=(ProceduralSampler&&) noexcept;

  /// Clears `batch` and fills it with samples first .. first + count - 1: positions, unit normals and,
  /// when `colors`, colours (normal_color for sphere and torus, height tints for terrain, street / yard /
  /// building colours for the city). Samples are independent draws, in no spatial order. Each attribute
  /// holds exactly `count` entries; the sampler keeps no state between calls (its own is fixed at
  /// construction: O(number of buildings) for the city), so the memory used is the batch's whatever
  /// `first` is. Large batches run on the TBB pool; the result does not depend on it.
  void sample(std::uint64_t first, std::size_t count, PointSet& batch, bool colors = false) const;

  /// Total area of the surface (m^2 for terrain and city; the terrain's by a quadrature good to ~1e-6).
  double area() const { return area_; }
  /// A box containing the surface (tight except for the terrain's z range, +-kTerrainAmplitude).
  Bounds bounds() const { return bounds_; }
  /// The building set (city only; nullptr otherwise).
  const CityLayout* city() const { return city_.get(); }

 private:
  void draw(std::uint64_t index, glm::dvec3& p, glm::vec3& n, glm::u8vec3* color) const;

  ProceduralSurface surface_;
  std::uint64_t key_;
  double area_ = 0.0;
  Bounds bounds_;
  std::unique_ptr<CityLayout> city_;
  std::vector<double> city_cumulative_;    // patch j covers [c[j], c[j + 1]): ground, then per building roof, 4 walls
  std::vector<std::uint32_t> city_guide_;  // a patch near area k / size() of the total, for fast draws
};

/// Moves sample first + j of `batch` (for every j) by a Gaussian step of standard deviation `sigma`
/// along its normal; the step is a pure function of (seed, first + j). Normals and colours are kept.
/// Precondition: batch.has_normals() (throws std::invalid_argument otherwise) and sigma >= 0.
void add_normal_noise(PointSet& batch, std::uint64_t first, double sigma, std::uint64_t seed);

}  // namespace ps
