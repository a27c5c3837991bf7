// BuildRanks for one process, and over MPI (point-to-point and collectives only: no one-sided windows,
// which need network support a cluster may lack). Every MPI call of a rank is made by one thread at a
// time (MPI_THREAD_SERIALIZED): the collectives by the builder's thread, a counter's requests under its
// mutex, and on rank 0 the counter's dispatcher thread while the builder's threads take values from the
// atomic it serves.
#include "preprocess/build_ranks.h"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#ifdef PHONGSPLAT_MPI
#include <mpi.h>
#endif

namespace ps {

void RankBytes::u64(std::uint64_t v) {
  for (int k = 0; k < 8; ++k) out_.push_back(std::uint8_t(v >> (8 * k)));
}
void RankBytes::f64(double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  u64(u);
}
std::uint64_t RankBytes::u64() {
  if (!in_ || in_->size() - at_ < 8) throw std::runtime_error("MPI: a rank sent fewer bytes than expected");
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= std::uint64_t((*in_)[at_ + std::size_t(k)]) << (8 * k);
  at_ += 8;
  return v;
}
double RankBytes::f64() {
  const std::uint64_t u = u64();
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}

namespace {

class SingleRank final : public BuildRanks {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void barrier() override {}
  std::vector<std::vector<std::uint8_t>> all_gather(const std::vector<std::uint8_t>& mine) override { return {mine}; }
  std::vector<std::uint8_t> broadcast(const std::vector<std::uint8_t>& value) override { return value; }
  class LocalCounter final : public Counter {
   public:
    explicit LocalCounter(std::uint64_t end) : end_(end) {}
    std::uint64_t next() override { return std::min(value_.fetch_add(1), end_); }

   private:
    std::uint64_t end_;
    std::atomic<std::uint64_t> value_{0};
  };
  std::unique_ptr<Counter> counter(std::uint64_t end) override { return std::make_unique<LocalCounter>(end); }
  [[noreturn]] void abort(int code) override { std::_Exit(code); }
};

#ifdef PHONGSPLAT_MPI

constexpr int kAsk = 1, kDone = 2, kValue = 3;
constexpr std::uint64_t kPiece = 1ull << 30;  // MPI counts are int: large buffers go in pieces

// Waits for `r` without spinning: Open MPI's blocking calls poll a core at 100%, which on a machine whose
// cores all run builder threads takes one from them (rank 0's dispatcher spinning in MPI_Recv cost two
// ranks on two cores a third of the chunk phase). A millisecond's latency is nothing beside a chunk.
void wait_quietly(MPI_Request& r, MPI_Status* status = MPI_STATUS_IGNORE) {
  for (int done = 0;;) {
    MPI_Test(&r, &done, status);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

class MpiRanks final : public BuildRanks {
 public:
  MpiRanks() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    if (provided < MPI_THREAD_SERIALIZED) {
      MPI_Finalize();
      throw std::runtime_error("MPI: this MPI library does not provide MPI_THREAD_SERIALIZED");
    }
    MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  ~MpiRanks() override {
    MPI_Comm_free(&comm_);
    MPI_Finalize();
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void barrier() override {  // the other ranks may be busy for minutes (rank 0's top levels): wait idle
    MPI_Request r;
    MPI_Ibarrier(comm_, &r);
    wait_quietly(r);
  }

  std::vector<std::vector<std::uint8_t>> all_gather(const std::vector<std::uint8_t>& mine) override {
    std::vector<std::uint64_t> sizes(static_cast<std::size_t>(size_));
    std::uint64_t n = mine.size();
    MPI_Allgather(&n, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, comm_);
    std::vector<std::vector<std::uint8_t>> all(static_cast<std::size_t>(size_));
    for (int r = 0; r < size_; ++r) {
      all[std::size_t(r)] = r == rank_ ? mine : std::vector<std::uint8_t>(sizes[std::size_t(r)]);
      send_pieces(all[std::size_t(r)], r);
    }
    return all;
  }
  std::vector<std::uint8_t> broadcast(const std::vector<std::uint8_t>& value) override {
    std::uint64_t n = value.size();
    MPI_Bcast(&n, 1, MPI_UINT64_T, 0, comm_);
    std::vector<std::uint8_t> out = rank_ == 0 ? value : std::vector<std::uint8_t>(n);
    send_pieces(out, 0);
    return out;
  }

  class MpiCounter final : public Counter {
   public:
    MpiCounter(MpiRanks& r, std::uint64_t end) : r_(r), end_(end) {
      r_.barrier();
      if (r_.rank_ == 0 && r_.size_ > 1) dispatcher_ = std::thread([this] { serve(); });
    }
    ~MpiCounter() override {
      if (r_.rank_ == 0) {
        if (dispatcher_.joinable()) dispatcher_.join();
      } else {
        const std::uint64_t none = 0;
        MPI_Send(&none, 1, MPI_UINT64_T, 0, kDone, r_.comm_);
      }
      r_.barrier();
    }
    std::uint64_t next() override {
      if (r_.rank_ == 0) return std::min(value_.fetch_add(1), end_);
      std::lock_guard<std::mutex> lock(mutex_);
      if (exhausted_) return end_;
      const std::uint64_t ask = 0;
      std::uint64_t v = 0;
      MPI_Send(&ask, 1, MPI_UINT64_T, 0, kAsk, r_.comm_);
      MPI_Request r;
      MPI_Irecv(&v, 1, MPI_UINT64_T, 0, kValue, r_.comm_, &r);
      wait_quietly(r);
      if (v >= end_) exhausted_ = true;
      return std::min(v, end_);
    }

   private:
    // Rank 0: answers every other rank's asks from the atomic its own threads take from, until each has
    // said it is done.
    void serve() {
      for (int done = 0; done < r_.size_ - 1;) {
        std::uint64_t msg = 0;
        MPI_Status st;
        MPI_Request r;
        MPI_Irecv(&msg, 1, MPI_UINT64_T, MPI_ANY_SOURCE, MPI_ANY_TAG, r_.comm_, &r);
        wait_quietly(r, &st);
        if (st.MPI_TAG == kDone) {
          ++done;
          continue;
        }
        const std::uint64_t v = std::min(value_.fetch_add(1), end_);
        MPI_Send(&v, 1, MPI_UINT64_T, st.MPI_SOURCE, kValue, r_.comm_);
      }
    }
    MpiRanks& r_;
    std::uint64_t end_;
    std::atomic<std::uint64_t> value_{0};
    std::mutex mutex_;
    bool exhausted_ = false;
    std::thread dispatcher_;
  };
  std::unique_ptr<Counter> counter(std::uint64_t end) override { return std::make_unique<MpiCounter>(*this, end); }
  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);
  }

 private:
  void send_pieces(std::vector<std::uint8_t>& buf, int root) {
    for (std::uint64_t at = 0; at < buf.size(); at += kPiece)
      MPI_Bcast(buf.data() + at, int(std::min<std::uint64_t>(kPiece, buf.size() - at)), MPI_BYTE, root, comm_);
  }
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
};

#endif

}  // namespace

std::unique_ptr<BuildRanks> single_rank() { return std::make_unique<SingleRank>(); }

bool mpi_available() {
#ifdef PHONGSPLAT_MPI
  return true;
#else
  return false;
#endif
}

std::unique_ptr<BuildRanks> mpi_ranks() {
#ifdef PHONGSPLAT_MPI
  return std::make_unique<MpiRanks>();
#else
  throw std::runtime_error("--mpi: this phongsplat was built without MPI (install libopenmpi-dev and rebuild)");
#endif
}

}  // namespace ps
