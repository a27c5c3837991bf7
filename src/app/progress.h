// Progress reporting for long work: a self-overwriting line on a terminal, nothing otherwise.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace ps::app {

class Progress {
 public:
  /// `quiet` silences it; otherwise it draws only when stderr is a terminal.
  Progress(std::string phase, bool quiet);
  ~Progress();
  /// Reports `done` of `total` units (points) with rate and ETA, at most a few times a second.
  void update(std::size_t done, std::size_t total);
  /// Ends the line.
  void finish();

 private:
  std::string phase_;
  bool active_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace ps::app
