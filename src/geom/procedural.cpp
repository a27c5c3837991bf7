// Procedural surfaces for large tests and benchmarks (geom/procedural.h), sampled uniformly by area with
// exact normals. Every sample seeds its own splitmix64 from (seed, index), which makes the stream
// random-access and independent of batching and threads.
//  - sphere: z uniform in [-1, 1] and azimuth uniform (Archimedes: uniform by area).
//  - torus: (u, v) uniform, accepted with probability (1 + r cos v) / (1 + r), the area element.
//  - terrain: (x, y) uniform, accepted with probability sqrt(1 + |grad z|^2) / sqrt(1 + kTerrainMaxSlope^2).
//  - city: a patch (ground, a roof or a wall) chosen by area from a cumulative table, then uniform on it;
//    the ground is the tile minus the footprints, by rejection against CityLayout::building_at.
#include "geom/procedural.h"

#include "geom/random.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ps {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kTorusMinor = 0.35;  // as AnalyticSurface::torus

/// The splitmix64 output function: a bijection on 64-bit words that scrambles nearby inputs.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

SplitMix64 rng_for(std::uint64_t key, std::uint64_t index) {
  return SplitMix64(key ^ mix64(index + 0x9E3779B97F4A7C15ull));
}

// Terrain waves a sin(2 pi (m x + n y) / 1000 + phase): whole cycles per tile, so the field tiles.
struct Wave {
  double m, n, amplitude, phase;
};
constexpr std::array<Wave, 6> kWaves{{{1, 0, 25.0, 0.3},
                                      {1, 2, 15.0, 1.7},
                                      {-3, 2, 8.0, 4.1},
                                      {5, 6, 4.0, 2.2},
                                      {-11, 7, 2.0, 5.0},
                                      {23, 19, 0.8, 0.9}}};

constexpr double constexpr_sqrt(double v) {
  double x = v > 1.0 ? v : 1.0;
  for (int i = 0; i < 60; ++i) x = 0.5 * (x + v / x);
  return x;
}
constexpr double waves_bound(bool slope) {
  double sum = 0.0;
  for (const Wave& w : kWaves)
    sum += w.amplitude * (slope ? kTwoPi / CityLayout::kSize * constexpr_sqrt(w.m * w.m + w.n * w.n) : 1.0);
  return sum;
}
constexpr double kWaveNumber = kTwoPi / CityLayout::kSize;
static_assert(waves_bound(false) <= kTerrainAmplitude && waves_bound(true) <= kTerrainMaxSlope);

// Bits needed for the largest |m|, |n| of the waves.
constexpr int wave_bits() {
  int k = 0, bits = 0;
  for (const Wave& w : kWaves) k = std::max({k, int(w.m < 0 ? -w.m : w.m), int(w.n < 0 ? -w.n : w.n)});
  while (k >> bits) ++bits;
  return bits;
}
using Squares = std::array<glm::dvec2, wave_bits()>;

// Complex multiplication of (cos, sin) pairs: the rotation by the sum of the angles.
glm::dvec2 rotate(const glm::dvec2& a, const glm::dvec2& b) {
  return {a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x};
}

// (cos 2^b t, sin 2^b t) for every bit b, from one sincos by repeated squaring.
Squares squares(double t) {
  Squares s;
  s[0] = {std::cos(t), std::sin(t)};
  for (std::size_t b = 1; b < s.size(); ++b) s[b] = rotate(s[b - 1], s[b - 1]);
  return s;
}

// (cos k t, sin k t) from the squares of t.
inline glm::dvec2 power(const Squares& s, double k) {
  const int a = int(k < 0 ? -k : k);
  glm::dvec2 r(1.0, 0.0);
#pragma GCC unroll 8
  for (std::size_t b = 0; b < s.size(); ++b)
    if ((a >> b) & 1) r = rotate(r, s[b]);
  return k < 0 ? glm::dvec2(r.x, -r.y) : r;
}

const std::array<glm::dvec2, kWaves.size()> kPhases = [] {
  std::array<glm::dvec2, kWaves.size()> r;
  for (std::size_t i = 0; i < kWaves.size(); ++i) r[i] = {std::cos(kWaves[i].phase), std::sin(kWaves[i].phase)};
  return r;
}();

// Height and gradient at once, with two sincos instead of one per wave: the angle of every wave is built
// from those of x and y by angle addition (agrees with terrain_height to ~1e-13 m).
double terrain_eval(double x, double y, glm::dvec2& gradient) {
  const Squares sx = squares(kWaveNumber * x), sy = squares(kWaveNumber * y);
  double z = 0.0;
  gradient = glm::dvec2(0.0);
#pragma GCC unroll 8
  for (std::size_t i = 0; i < kWaves.size(); ++i) {
    const Wave& w = kWaves[i];
    // (cos t, sin t) with t = 2 pi (m x + n y) / 1000 + phase
    const glm::dvec2 e = rotate(rotate(power(sx, w.m), power(sy, w.n)), kPhases[i]);
    z += w.amplitude * e.y;
    gradient += w.amplitude * kWaveNumber * e.x * glm::dvec2(w.m, w.n);
  }
  return z;
}

// lo + t (hi - lo) for t in [0, 1), never outside [lo, hi] despite rounding.
double within(double lo, double hi, double t) {
  return std::min(hi, lo + t * (hi - lo));
}

glm::u8vec3 lerp_color(glm::dvec3 a, glm::dvec3 b, double t) {
  return glm::u8vec3(glm::clamp(glm::round(glm::mix(a, b, glm::clamp(t, 0.0, 1.0))), 0.0, 255.0));
}

glm::u8vec3 terrain_color(double z) {
  const double t = (z + kTerrainAmplitude) / (2.0 * kTerrainAmplitude);
  if (t < 0.6) return lerp_color({60, 115, 45}, {140, 115, 80}, t / 0.6);
  return lerp_color({140, 115, 80}, {235, 235, 235}, (t - 0.6) / 0.4);
}

}  // namespace

double terrain_height(double x, double y) {
  double z = 0.0;
  for (const Wave& w : kWaves) z += w.amplitude * std::sin(kWaveNumber * (w.m * x + w.n * y) + w.phase);
  return z;
}

glm::dvec2 terrain_gradient(double x, double y) {
  glm::dvec2 g(0.0);
  for (const Wave& w : kWaves)
    g += w.amplitude * kWaveNumber * std::cos(kWaveNumber * (w.m * x + w.n * y) + w.phase) * glm::dvec2(w.m, w.n);
  return g;
}

glm::u8vec3 normal_color(const glm::dvec3& n) {
  return glm::u8vec3(glm::clamp(glm::round((n + 1.0) * 127.5), 0.0, 255.0));
}

CityLayout::CityLayout(std::uint64_t seed) {
  const int blocks = int(kSize / kBlock);
  const double inner = kBlock - kStreet;
  const glm::dvec2 centre(0.5 * kSize);
  blocks_.resize(std::size_t(blocks * blocks));
  for (int by = 0; by < blocks; ++by)
    for (int bx = 0; bx < blocks; ++bx) {
      Block& block = blocks_[std::size_t(by * blocks + bx)];
      SplitMix64 rng(mix64(seed) ^ mix64(std::uint64_t(by * blocks + bx) + 1));
      block.first = lots_.size();
      if (rng.uniform() < 0.08) continue;  // a park
      block.nx = 1 + int(rng.next() % 3);
      block.ny = 1 + int(rng.next() % 3);
      const glm::dvec2 origin(bx * kBlock + 0.5 * kStreet, by * kBlock + 0.5 * kStreet);
      const double d = glm::length(origin + 0.5 * inner - centre);
      const double downtown = std::exp(-(d * d) / (300.0 * 300.0));
      const glm::dvec2 lot(inner / block.nx, inner / block.ny);
      for (int ly = 0; ly < block.ny; ++ly)
        for (int lx = 0; lx < block.nx; ++lx) {
          if (rng.uniform() < 0.12) {
            lots_.push_back(-1);
            continue;
          }
          const glm::dvec2 lo = origin + glm::dvec2(lx, ly) * lot;
          Building b;
          b.x0 = lo.x + rng.uniform(1.0, 0.2 * lot.x);
          b.x1 = lo.x + lot.x - rng.uniform(1.0, 0.2 * lot.x);
          b.y0 = lo.y + rng.uniform(1.0, 0.2 * lot.y);
          b.y1 = lo.y + lot.y - rng.uniform(1.0, 0.2 * lot.y);
          const double u = rng.uniform();
          b.height = 3.5 * (1.0 + std::floor(u * u * (3.0 + 31.0 * downtown)));
          const double tint = rng.uniform(0.0, 1.0);
          b.color = lerp_color({150, 70, 60}, {190, 190, 200}, tint);
          lots_.push_back(int(buildings_.size()));
          buildings_.push_back(b);
          footprint_area_ += (b.x1 - b.x0) * (b.y1 - b.y0);
          wall_area_ += 2.0 * ((b.x1 - b.x0) + (b.y1 - b.y0)) * b.height;
          max_height_ = std::max(max_height_, b.height);
        }
    }
}

bool CityLayout::on_street(double x, double y) const {
  const double lx = std::fmod(x, kBlock), ly = std::fmod(y, kBlock);
  const double lo = 0.5 * kStreet, hi = kBlock - 0.5 * kStreet;
  return !(lx >= lo && lx <= hi && ly >= lo && ly <= hi);
}

int CityLayout::building_at(double x, double y) const {
  const int blocks = int(kSize / kBlock);
  if (!(x >= 0.0 && x <= kSize && y >= 0.0 && y <= kSize)) return -1;
  const int bx = std::min(int(x / kBlock), blocks - 1), by = std::min(int(y / kBlock), blocks - 1);
  const Block& block = blocks_[std::size_t(by * blocks + bx)];
  if (block.nx == 0) return -1;
  const double inner = kBlock - kStreet;
  const double lx = x - bx * kBlock - 0.5 * kStreet, ly = y - by * kBlock - 0.5 * kStreet;
  if (!(lx >= 0.0 && lx <= inner && ly >= 0.0 && ly <= inner)) return -1;
  const int ix = std::min(int(lx / (inner / block.nx)), block.nx - 1);
  const int iy = std::min(int(ly / (inner / block.ny)), block.ny - 1);
  const int b = lots_[block.first + std::size_t(iy * block.nx + ix)];
  if (b < 0) return -1;
  const Building& s = buildings_[std::size_t(b)];
  return x >= s.x0 && x <= s.x1 && y >= s.y0 && y <= s.y1 ? b : -1;
}

ProceduralSampler::ProceduralSampler(ProceduralSurface surface, std::uint64_t seed)
    : surface_(surface), key_(mix64(seed ^ 0x70726F63ull)) {
  switch (surface) {
    case ProceduralSurface::sphere:
      area_ = 4.0 * std::numbers::pi;
      bounds_ = {glm::dvec3(-1.0), glm::dvec3(1.0)};
      break;
    case ProceduralSurface::torus:
      area_ = 4.0 * std::numbers::pi * std::numbers::pi * kTorusMinor;
      bounds_ = {glm::dvec3(-1.0 - kTorusMinor, -1.0 - kTorusMinor, -kTorusMinor),
                 glm::dvec3(1.0 + kTorusMinor, 1.0 + kTorusMinor, kTorusMinor)};
      break;
    case ProceduralSurface::terrain: {
      // The integrand is smooth and periodic over the tile, so the uniform midpoint rule converges fast.
      constexpr int kGrid = 256;
      const double h = CityLayout::kSize / kGrid;
      double sum = 0.0;
      for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i) {
          const glm::dvec2 g = terrain_gradient((i + 0.5) * h, (j + 0.5) * h);
          sum += std::sqrt(1.0 + glm::dot(g, g));
        }
      area_ = sum * h * h;
      bounds_ = {glm::dvec3(0.0, 0.0, -kTerrainAmplitude),
                 glm::dvec3(CityLayout::kSize, CityLayout::kSize, kTerrainAmplitude)};
      break;
    }
    case ProceduralSurface::city: {
      city_ = std::make_unique<CityLayout>(seed);
      city_cumulative_.reserve(2 + 5 * city_->buildings().size());
      city_cumulative_ = {0.0, city_->ground_area()};
      for (const Building& b : city_->buildings()) {
        const double w = b.x1 - b.x0, d = b.y1 - b.y0;
        for (const double a : {w * d, d * b.height, d * b.height, w * b.height, w * b.height})
          city_cumulative_.push_back(city_cumulative_.back() + a);
      }
      area_ = city_cumulative_.back();
      // Guide table (Chen and Asau 1974): guide[k] is the patch at area k / P of the total, P patches, so
      // that a draw starts next to its patch instead of binary-searching (the search mispredicts a lot).
      const std::size_t patches = city_cumulative_.size() - 1;
      city_guide_.resize(patches);
      for (std::size_t k = 0, j = 0; k < patches; ++k) {
        while (j + 1 < patches && city_cumulative_[j + 1] <= area_ * double(k) / double(patches)) ++j;
        city_guide_[k] = std::uint32_t(j);
      }
      bounds_ = {glm::dvec3(0.0), glm::dvec3(CityLayout::kSize, CityLayout::kSize, city_->max_height())};
      break;
    }
  }
}

ProceduralSampler::~ProceduralSampler() = default;
ProceduralSampler::ProceduralSampler(ProceduralSampler&&) noexcept = default;
ProceduralSampler& ProceduralSampler::operator=(ProceduralSampler&&) noexcept = default;

void ProceduralSampler::draw(std::uint64_t index, glm::dvec3& p, glm::vec3& n, glm::u8vec3* color) const {
  SplitMix64 rng = rng_for(key_, index);
  switch (surface_) {
    case ProceduralSurface::sphere: {
      const double z = rng.uniform(-1.0, 1.0), phi = rng.uniform(0.0, kTwoPi);
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      p = {r * std::cos(phi), r * std::sin(phi), z};
      n = glm::vec3(p);
      if (color) *color = normal_color(p);
      return;
    }
    case ProceduralSurface::torus: {
      for (;;) {
        const double u = rng.uniform(0.0, kTwoPi), v = rng.uniform(0.0, kTwoPi);
        const double cv = std::cos(v);
        if (rng.uniform() * (1.0 + kTorusMinor) > 1.0 + kTorusMinor * cv) continue;
        const double cu = std::cos(u), su = std::sin(u), sv = std::sin(v);
        const double ring = 1.0 + kTorusMinor * cv;
        p = {ring * cu, ring * su, kTorusMinor * sv};
        const glm::dvec3 nd(cv * cu, cv * su, sv);
        n = glm::vec3(nd);
        if (color) *color = normal_color(nd);
        return;
      }
    }
    case ProceduralSurface::terrain: {
      const double limit = std::sqrt(1.0 + kTerrainMaxSlope * kTerrainMaxSlope);
      for (;;) {
        const double x = rng.uniform(0.0, CityLayout::kSize), y = rng.uniform(0.0, CityLayout::kSize);
        glm::dvec2 g;
        const double z = terrain_eval(x, y, g);
        const double element = std::sqrt(1.0 + glm::dot(g, g));
        if (rng.uniform() * limit > element) continue;
        p = {x, y, z};
        n = glm::vec3(glm::dvec3(-g.x, -g.y, 1.0) / element);
        if (color) *color = terrain_color(p.z);
        return;
      }
    }
    case ProceduralSurface::city: {
      const CityLayout& city = *city_;
      const double u = rng.uniform(), at = u * area_;
      const std::size_t patches = city_guide_.size();
      std::size_t patch = city_guide_[std::min(std::size_t(u * double(patches)), patches - 1)];
      while (patch > 0 && city_cumulative_[patch] > at) --patch;  // the first patch whose range holds `at`
      while (patch + 1 < patches && city_cumulative_[patch + 1] <= at) ++patch;
      const double a = rng.uniform(), b = rng.uniform();
      if (patch == 0) {
        double x = a * CityLayout::kSize, y = b * CityLayout::kSize;
        while (city.building_at(x, y) >= 0)
          x = rng.uniform(0.0, CityLayout::kSize), y = rng.uniform(0.0, CityLayout::kSize);
        p = {x, y, 0.0};
        n = {0.0f, 0.0f, 1.0f};
        if (color) *color = city.on_street(x, y) ? glm::u8vec3(80, 80, 85) : glm::u8vec3(90, 125, 65);
        return;
      }
      const Building& s = city.buildings()[(patch - 1) / 5];
      const double x = within(s.x0, s.x1, a), y = within(s.y0, s.y1, a), z = within(0.0, s.height, b);
      switch ((patch - 1) % 5) {
        case 0:
          p = {x, within(s.y0, s.y1, b), s.height}, n = {0.0f, 0.0f, 1.0f};
          break;
        case 1:
          p = {s.x0, y, z}, n = {-1.0f, 0.0f, 0.0f};
          break;
        case 2:
          p = {s.x1, y, z}, n = {1.0f, 0.0f, 0.0f};
          break;
        case 3:
          p = {x, s.y0, z}, n = {0.0f, -1.0f, 0.0f};
          break;
        default:
          p = {x, s.y1, z}, n = {0.0f, 1.0f, 0.0f};
          break;
      }
      if (color) *color = (patch - 1) % 5 == 0 ? s.color : glm::u8vec3((glm::uvec3(s.color) + 255u) / 2u);
      return;
    }
  }
}

void ProceduralSampler::sample(std::uint64_t first, std::size_t count, PointSet& batch, bool colors) const {
  batch.clear();
  batch.positions.resize(count);
  batch.normals.resize(count);
  if (colors) batch.colors.resize(count);
  const auto run = [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i)
      draw(first + i, batch.positions[i], batch.normals[i], colors ? &batch.colors[i] : nullptr);
  };
  constexpr std::size_t kGrain = 4096;
  if (count <= kGrain) return run(0, count);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) { run(r.begin(), r.end()); });
}

void add_normal_noise(PointSet& batch, std::uint64_t first, double sigma, std::uint64_t seed) {
  if (batch.normals.size() != batch.positions.size())
    throw std::invalid_argument("add_normal_noise: the batch needs one normal per position");
  if (!(sigma > 0.0)) return;
  const std::uint64_t key = mix64(seed ^ 0x6E6F697365ull);
  for (std::size_t i = 0; i < batch.size(); ++i) {
    SplitMix64 rng = rng_for(key, first + i);
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();  // Box-Muller, u1 in (0, 1]
    const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
    batch.positions[i] += sigma * g * glm::dvec3(batch.normals[i]);
  }
}

}  // namespace ps
