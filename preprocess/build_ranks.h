// The processes of one build: one without MPI, or the ranks of an `mpirun` (or `srun`) job with
// `phongsplat build --mpi`. build_store speaks only this interface, so the builder has one code path:
// every rank runs it, works on its share (a block of the input files for the scan, counting and
// distribution; chunks taken from a shared counter for the per-chunk step), and the shares are combined
// in rank order, which makes the store the same bytes for any number of ranks. MPI is an optional
// dependency: without it (PHONGSPLAT_MPI off) mpi_ranks() says so.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ps {

class BuildRanks {
 public:
  virtual ~BuildRanks() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool leader() const { return rank() == 0; }
  /// Every rank waits for every other.
  virtual void barrier() = 0;
  /// Every rank's `mine`, in rank order, on every rank (collective).
  virtual std::vector<std::vector<std::uint8_t>> all_gather(const std::vector<std::uint8_t>& mine) = 0;
  /// The leader's `value` on every rank (collective).
  virtual std::vector<std::uint8_t> broadcast(const std::vector<std::uint8_t>& value) = 0;
  /// Hands out 0, 1, 2, ... across all ranks, each value once, to whichever thread of whichever rank asks
  /// first (dynamic scheduling: a rank that finishes early takes more). next() returns end and more once
  /// the values are used up. Making one and destroying it are collective.
  class Counter {
   public:
    virtual ~Counter() = default;
    virtual std::uint64_t next() = 0;
  };
  virtual std::unique_ptr<Counter> counter(std::uint64_t end) = 0;
  /// Ends the whole job at once with `code` (MPI_Abort): a rank that fails must not leave the others
  /// waiting in a collective. A single process just exits.
  [[noreturn]] virtual void abort(int code) = 0;
};

/// One process: rank 0 of 1.
std::unique_ptr<BuildRanks> single_rank();

/// The job's MPI ranks (MPI_Init_thread on the first call, MPI_Finalize when the object goes). Throws
/// std::runtime_error when this binary was built without MPI.
std::unique_ptr<BuildRanks> mpi_ranks();

/// Whether this binary was built with MPI.
bool mpi_available();

/// Little-endian byte packing for what the ranks exchange.
class RankBytes {
 public:
  RankBytes() = default;
  explicit RankBytes(const std::vector<std::uint8_t>& in) : in_(&in) {}
  void u64(std::uint64_t v);
  void f64(double v);
  std::uint64_t u64();
  double f64();
  std::vector<std::uint8_t> take() { return std::move(out_); }
  bool done() const { return in_ && at_ == in_->size(); }

 private:
  std::vector<std::uint8_t> out_;
  const std::vector<std::uint8_t>* in_ = nullptr;
  std::size_t at_ = 0;
};

}  // namespace ps
