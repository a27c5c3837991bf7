#include "app/progress.h"

#include <cstdio>
#include <unistd.h>

namespace ps::app {

Progress::Progress(std::string phase, bool quiet)
    : phase_(std::move(phase)), active_(!quiet && isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(std::size_t done, std::size_t total) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200) && done < total) return;
  last_ = now;
  const double s = std::chrono::duration<double>(now - start_).count();
  const double rate = s > 0.0 ? double(done) / s : 0.0;
  const double eta = rate > 0.0 ? double(total - done) / rate : 0.0;
  std::fprintf(stderr, "\r%s: %zu / %zu (%.1f%%), %.2f M/s, ETA %.0f s   ", phase_.c_str(), done, total,
               total ? 100.0 * double(done) / double(total) : 100.0, rate * 1e-6, eta);
}

void Progress::finish() {
  if (!active_) return;
  std::fprintf(stderr, "\n");
  active_ = false;
}

}  // namespace ps::app
