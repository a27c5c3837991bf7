#include "stream/loader.h"

#include "stream/hierarchy.h"

#include <algorithm>
#include <utility>

namespace ps::stream {

Loader::Loader(const Store& store, int threads)
    : store_(store), files_(store), keep_(store.nodes().size(), 0), in_flight_(store.nodes().size(), 0) {
  for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { run(); });
}

Loader::~Loader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

LoadResult Loader::read(std::int32_t node) const {
  const NodeRecord& r = store_.nodes()[std::size_t(node)];
  LoadResult out;
  out.node = node;
  out.bytes.resize(std::size_t(r.splat_count) * kSplatBytes);
  out.status = files_.read(r, out.bytes.data());
  if (out.status != PayloadStatus::ok) std::vector<std::uint8_t>().swap(out.bytes);  // `= {}` keeps the capacity
  return out;
}

void Loader::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || !urgent_.empty() || !queue_.empty(); });
    if (stop_) return;
    if (!urgent_.empty()) {
      const auto [slot, node] = urgent_.back();
      urgent_.pop_back();
      lock.unlock();
      LoadResult r = read(node);
      lock.lock();
      urgent_results_[slot] = std::move(r);
      if (--urgent_left_ == 0) done_.notify_all();
      continue;
    }
    const std::int32_t node = queue_.front();
    queue_.pop_front();
    ++reading_;
    in_flight_[std::size_t(node)] = 1;
    lock.unlock();
    LoadResult r = read(node);
    lock.lock();
    --reading_;
    finished_.push_back(std::move(r));  // still in flight until take_finished() hands it over
  }
}

std::vector<std::int32_t> Loader::replace_queue(const std::vector<std::int32_t>& nodes) {
  std::vector<std::int32_t> cancelled;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (nodes.empty() && queue_.empty()) return cancelled;  // the steady state: nothing to do, nothing allocated
    for (std::int32_t n : nodes) keep_[std::size_t(n)] = 1;
    for (std::int32_t n : queue_)
      if (!keep_[std::size_t(n)]) cancelled.push_back(n);
    for (std::int32_t n : nodes) keep_[std::size_t(n)] = 0;
    // A node being read now is not queued again: its result is on its way (one read, one buffer).
    queue_.clear();
    for (std::int32_t n : nodes)
      if (!in_flight_[std::size_t(n)]) queue_.push_back(n);
  }
  wake_.notify_all();
  return cancelled;
}

std::vector<LoadResult> Loader::take_finished() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_.empty()) return {};
  for (const LoadResult& r : finished_) in_flight_[std::size_t(r.node)] = 0;
  return std::exchange(finished_, {});
}

std::vector<LoadResult> Loader::load_and_wait(const std::vector<std::int32_t>& nodes) {
  if (nodes.empty()) return {};
  std::unique_lock<std::mutex> lock(mutex_);
  urgent_results_.assign(nodes.size(), {});
  urgent_left_ = nodes.size();
  for (std::size_t i = nodes.size(); i-- > 0;) urgent_.push_back({i, nodes[i]});  // popped from the back: in order
  wake_.notify_all();
  done_.wait(lock, [&] { return urgent_left_ == 0; });
  return std::exchange(urgent_results_, {});
}

std::size_t Loader::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size() + reading_;
}

}  // namespace ps::stream
