// Loader threads: node payloads read with pread on the store's open payload files (io/store_reader.h
// PayloadFiles: no open/close per node) and checked against their CRC-32, off the render thread.
// Requests are a priority queue that the runtime replaces every frame, so requests that fall out of the
// wanted set are cancelled before they start; a read in progress always finishes.
#pragma once

#include "io/store_reader.h"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

namespace ps::stream {

struct LoadResult {
  std::int32_t node = -1;
  PayloadStatus status = PayloadStatus::ok;
  std::vector<std::uint8_t> bytes;  ///< the payload when status is ok
};

class Loader {
 public:
  /// Starts `threads` (>= 1) reader threads over `store`'s payload files. The store must outlive the loader.
  Loader(const Store& store, int threads);
  ~Loader();
  Loader(const Loader&) = delete;
  Loader& operator=(const Loader&) = delete;

  /// Replaces the queue of requests not yet started by `nodes` (highest priority first; a node being
  /// read now stays out of the queue: it is reported once). Returns the nodes that were queued and are
  /// not in `nodes` (cancelled; they will never be reported).
  std::vector<std::int32_t> replace_queue(const std::vector<std::int32_t>& nodes);
  /// Finished reads since the last call, in completion order.
  std::vector<LoadResult> take_finished();
  /// Reads `nodes` now on the loader threads and waits for all of them; results in the order of `nodes`.
  /// Independent of the thread count (each read is a pure function of the store). The queue is untouched.
  std::vector<LoadResult> load_and_wait(const std::vector<std::int32_t>& nodes);
  /// Requests queued or being read.
  std::size_t pending() const;

 private:
  void run();
  LoadResult read(std::int32_t node) const;

  const Store& store_;
  PayloadFiles files_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::deque<std::int32_t> queue_;
  std::vector<std::uint8_t> keep_;       ///< replace_queue's marks, all 0 between calls
  std::vector<std::uint8_t> in_flight_;  ///< per node: popped from the queue and not yet taken
  std::vector<std::pair<std::size_t, std::int32_t>> urgent_;  ///< (slot in urgent_results_, node)
  std::vector<LoadResult> urgent_results_;
  std::size_t urgent_left_ = 0;
  std::vector<LoadResult> finished_;
  std::size_t reading_ = 0;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace ps::stream
