// `phongsplat verify`: every check a store's files allow, without trusting any of them. Store opening
// (store_reader.h) checks the hierarchy's frame and structure and where payloads lie; verification adds
// what opening leaves to readers: each payload's CRC-32, its decoded splats (finite, octant tags sorted
// and matching the record's octant counts, ellipses inside the record's bounds), meta.json's counts
// and levels against the hierarchy, and the occupancy grid (every active voxel names a leaf whose cell
// holds it, every leaf with splats has a voxel).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ps {

struct VerifyProblem {
  std::string node;  ///< key name ("L3-1-2-3"); empty for a problem of the store as a whole
  std::string what;  ///< one line naming the file (and offset) and what was expected
};

struct VerifyReport {
  std::string store;
  bool opened = false;              ///< meta.json and hierarchy.bin could be read at all
  std::size_t nodes = 0;
  std::uint64_t splats = 0;         ///< splats decoded and checked
  std::uint64_t payload_bytes = 0;  ///< payload bytes read and checksummed
  std::vector<VerifyProblem> problems;  ///< node problems in hierarchy order, then store problems
  std::vector<std::string> damaged_nodes;  ///< key names of the nodes with a problem, hierarchy order

  bool ok() const { return problems.empty(); }
};

/// Verifies the store directory `dir`. Never throws for damage (it is reported); throws only for
/// programming errors. Payloads are read in parallel; `progress(done, total)` counts nodes.
VerifyReport verify_store(const std::string& dir, const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace ps
