// Consistent normal orientation after H. Hoppe, T. DeRose, T. Duchamp, J. McDonald, W. Stuetzle,
// "Surface reconstruction from unorganized points", SIGGRAPH 1992, Sec. 3.3: on the symmetric k-NN graph
// with edge weights 1 - |n_i . n_j|, grow a minimum spanning tree (Prim, indexed binary heap) and give
// every normal the sign that agrees with its parent's, so that the sign travels across nearly parallel
// tangent planes first. Sources of the propagation: given normals (anchors) where a component of the
// graph touches any, otherwise one root per component whose sign is fixed geometrically. With several
// sources the trees form a minimum spanning forest (a virtual super-root joined to every source).
// Deterministic whatever the threads: the one-way edges are found in parallel but placed in order, and the
// propagation is sequential, heap ties broken on the sample index.
#include "geom/normal_estimation.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace ps::detail {
namespace {

constexpr std::uint32_t kNone = NormalGraph::kNone;

bool is_known(const glm::vec3& n) {
  const float len2 = glm::dot(n, n);
  return len2 > 0.0f && std::isfinite(len2);
}

/// Binary min-heap of sample indices keyed by `key[index]`, ties broken by the smaller index, with
/// decrease-key. Each entry carries a copy of its key, so sifting reads the heap array alone instead of
/// one random access into `key` per comparison (the heap spans millions of samples).
class IndexedHeap {
 public:
  IndexedHeap(const std::vector<double>& key, std::size_t n) : key_(key), pos_(n, kNone) {}

  bool empty() const { return heap_.empty(); }

  /// Inserts `v`, or restores the heap after key[v] decreased.
  void push_or_decrease(std::uint32_t v) {
    if (pos_[v] == kNone) {
      pos_[v] = std::uint32_t(heap_.size());
      heap_.push_back({key_[v], v});
    } else {
      heap_[pos_[v]].key = key_[v];
    }
    up(pos_[v]);
  }

  std::uint32_t pop() {
    const std::uint32_t top = heap_.front().v;
    pos_[top] = kNone;
    const Entry last = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) {
      heap_[0] = last;
      pos_[last.v] = 0;
      down(0);
    }
    return top;
  }

 private:
  struct Entry {
    double key;
    std::uint32_t v;
  };
  static bool less(const Entry& a, const Entry& b) { return a.key < b.key || (a.key == b.key && a.v < b.v); }
  void place(std::size_t i, const Entry& e) {
    heap_[i] = e;
    pos_[e.v] = std::uint32_t(i);
  }
  void up(std::size_t i) {
    const Entry e = heap_[i];
    while (i > 0 && less(e, heap_[(i - 1) / 2])) {
      place(i, heap_[(i - 1) / 2]);
      i = (i - 1) / 2;
    }
    place(i, e);
  }
  void down(std::size_t i) {
    const Entry e = heap_[i];
    for (;;) {
      std::size_t c = 2 * i + 1;
      if (c >= heap_.size()) break;
      if (c + 1 < heap_.size() && less(heap_[c + 1], heap_[c])) ++c;
      if (!less(heap_[c], e)) break;
      place(i, heap_[c]);
      i = c;
    }
    place(i, e);
  }

  const std::vector<double>& key_;
  std::vector<Entry> heap_;
  std::vector<std::uint32_t> pos_;
};

/// The k-NN relation made symmetric: a's neighbours are its own k-NN list (restricted to estimated
/// samples) plus the samples that list a without a listing them (`reverse`, compressed rows).
class SymmetricGraph {
 public:
  explicit SymmetricGraph(const NormalGraph& g) : g_(g), offsets_(g.samples.size() + 1, 0) {
    const std::size_t count = g.samples.size();
    // Per forward edge a -> b (in list order): whether b does not list a, so that a is b's reverse
    // neighbour. Found in parallel, then counted and filled in order (reverse rows ascending).
    std::vector<std::uint8_t> one_way(count * g.m, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t a = r.begin(); a != r.end(); ++a) {
        std::uint8_t* flag = &one_way[a * g.m];
        for_each_forward(std::uint32_t(a), [&](std::uint32_t b) { *flag++ = !lists(b, std::uint32_t(a)); });
      }
    });
    for (std::size_t a = 0; a < count; ++a) {
      const std::uint8_t* flag = &one_way[a * g.m];
      for_each_forward(std::uint32_t(a), [&](std::uint32_t b) { offsets_[b + 1] += *flag++; });
    }
    for (std::size_t a = 0; a < count; ++a) offsets_[a + 1] += offsets_[a];
    reverse_.resize(offsets_[count]);
    std::vector<std::size_t> fill(offsets_.begin(), offsets_.end() - 1);
    for (std::size_t a = 0; a < count; ++a) {
      const std::uint8_t* flag = &one_way[a * g.m];
      for_each_forward(std::uint32_t(a), [&](std::uint32_t b) {
        if (*flag++) reverse_[fill[b]++] = std::uint32_t(a);
      });
    }
  }

  template <class F>
  void for_each(std::uint32_t a, const F& visit) const {
    for_each_forward(a, visit);
    for (std::size_t i = offsets_[a]; i < offsets_[a + 1]; ++i) visit(reverse_[i]);
  }

 private:
  template <class F>
  void for_each_forward(std::uint32_t a, const F& visit) const {
    const std::uint32_t* row = &g_.neighbors[std::size_t(a) * g_.m];
    if (all_) {  // every sample estimated: local is the identity, and one load per neighbour is saved
      for (std::size_t j = 0; j < g_.m; ++j)
        if (row[j] != a) visit(row[j]);
      return;
    }
    for (std::size_t j = 0; j < g_.m; ++j) {
      const std::uint32_t b = g_.local[row[j]];
      if (b != kNone && b != a) visit(b);
    }
  }
  /// Whether b's k-NN list holds a. Exact k-NN search lists everything strictly nearer than its
  /// farthest entry (`reach`) and nothing farther, so only near-ties need the scan.
  bool lists(std::uint32_t b, std::uint32_t a) const {
    const glm::dvec3 d = g_.positions[g_.samples[a]] - g_.positions[g_.samples[b]];
    const double d2 = glm::dot(d, d);
    if (d2 < g_.reach[b] * (1.0 - 1e-9)) return true;
    if (d2 > g_.reach[b] * (1.0 + 1e-9)) return false;
    const std::uint32_t* row = &g_.neighbors[std::size_t(b) * g_.m];
    for (std::size_t j = 0; j < g_.m; ++j)
      if (row[j] == g_.samples[a]) return true;
    return false;
  }

  const NormalGraph& g_;
  bool all_ = g_.samples.size() == g_.positions.size();  // samples are ranks in order, so then local[r] == r
  std::vector<std::size_t> offsets_;
  std::vector<std::uint32_t> reverse_;
};

}  // namespace

void orient_along_spanning_tree(const NormalGraph& g, NormalOrientation mode, std::vector<glm::dvec3>& normals,
                                NormalEstimationStats& stats,
                                const std::function<int(const glm::dvec3&, const glm::dvec3&)>& side) {
  const std::size_t count = g.samples.size();
  const SymmetricGraph graph(g);

  // Sources: a sample's own given normal (re-estimation), else its best given neighbour.
  std::vector<double> key(count, std::numeric_limits<double>::infinity());
  // The sample (index into positions/given) whose given normal is the reference, if any.
  std::vector<std::uint32_t> source(count, kNone);
  for (std::size_t a = 0; a < count; ++a) {
    const std::uint32_t s = g.samples[a];
    if (!g.given.empty() && is_known(g.given[s])) {
      key[a] = 0.0;
      source[a] = s;
      continue;
    }
    for (std::size_t j = 0; j < g.m; ++j) {
      const std::uint32_t q = g.neighbors[a * g.m + j];
      if (g.local[q] != kNone) continue;
      const double w = 1.0 - std::abs(glm::dot(normals[a], glm::normalize(glm::dvec3(g.given[q]))));
      if (w < key[a]) {
        key[a] = w;
        source[a] = q;
      }
    }
  }

  // Connected components (breadth first, in index order); a root for each one without a source.
  std::vector<std::uint32_t> component(count, kNone);
  std::vector<glm::dvec3> root_ref;  // per component: the direction its root's normal must face
  std::vector<bool> free_component;  // per component: no anchors (its root, or `side`, decides)
  std::vector<std::uint32_t> members;
  members.reserve(count);
  for (std::size_t start = 0; start < count; ++start) {
    if (component[start] != kNone) continue;
    const std::uint32_t id = std::uint32_t(root_ref.size());
    const std::size_t first = members.size();
    component[start] = id;
    members.push_back(std::uint32_t(start));
    bool anchored = false;
    for (std::size_t head = first; head < members.size(); ++head) {
      const std::uint32_t a = members[head];
      anchored = anchored || source[a] != kNone;
      graph.for_each(a, [&](std::uint32_t b) {
        if (component[b] != kNone) return;
        component[b] = id;
        members.push_back(b);
      });
    }
    root_ref.emplace_back(0, 0, 1);
    free_component.push_back(!anchored);
    if (anchored) {
      ++stats.anchored;
      continue;
    }
    const glm::dvec3 origin = g.positions[g.samples[start]];  // keeps the sums small for far-off scans
    glm::dvec3 centroid(0.0);
    for (std::size_t i = first; i < members.size(); ++i)
      centroid += g.positions[g.samples[members[i]]] - origin;
    centroid = origin + centroid / double(members.size() - first);
    std::uint32_t root = members[first];
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t i = first; i < members.size(); ++i) {
      const glm::dvec3 p = g.positions[g.samples[members[i]]];
      const double score = mode == NormalOrientation::upward ? p.z : glm::dot(p - centroid, p - centroid);
      if (score > best || (score == best && members[i] < root)) {
        best = score;
        root = members[i];
      }
    }
    const glm::dvec3 away = g.positions[g.samples[root]] - centroid;
    if (mode == NormalOrientation::outward && glm::dot(away, away) > 0.0) root_ref.back() = away;
    key[root] = 0.0;
  }
  stats.components = root_ref.size();

  // Prim from all sources at once.
  IndexedHeap heap(key, count);
  for (std::size_t a = 0; a < count; ++a)
    if (key[a] < std::numeric_limits<double>::infinity()) heap.push_or_decrease(std::uint32_t(a));
  std::vector<std::uint32_t> parent(count, kNone);
  std::vector<std::uint8_t> done(count, 0);
  while (!heap.empty()) {
    const std::uint32_t v = heap.pop();
    done[v] = 1;
    const glm::dvec3 ref = parent[v] != kNone   ? normals[parent[v]]
                           : source[v] != kNone ? glm::dvec3(g.given[source[v]])
                                                : root_ref[component[v]];
    if (glm::dot(normals[v], ref) < 0.0) {
      normals[v] = -normals[v];
      ++stats.flipped;
    }
    const glm::dvec3 nv = normals[v];  // (the stores into key could alias it)
    graph.for_each(v, [&](std::uint32_t u) {
      if (done[u]) return;
      const double w = 1.0 - std::abs(glm::dot(nv, normals[u]));
      if (w < key[u]) {
        key[u] = w;
        parent[u] = v;
        heap.push_or_decrease(u);
      }
    });
  }

  // The outside, where known, overrules a free component's root (whose choice sees only this component).
  if (!side) return;
  std::vector<std::int64_t> votes(root_ref.size(), 0);
  for (std::size_t a = 0; a < count; ++a)
    if (free_component[component[a]]) votes[component[a]] += side(g.positions[g.samples[a]], normals[a]);
  for (std::size_t c = 0; c < votes.size(); ++c) {
    stats.sided += votes[c] != 0;
    stats.side_flipped += votes[c] < 0;
  }
  for (std::size_t a = 0; a < count; ++a)
    if (votes[component[a]] < 0) normals[a] = -normals[a];
}

}  // namespace ps::detail
