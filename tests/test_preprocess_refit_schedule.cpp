// The refit schedule (preprocess/refit_schedule.h) driven by fits of made-up counts: its speculative form
// (every fit at once, uncapped) must keep exactly the fit its sequential form keeps, also where capped fits
// stop at their cap, which real covers rarely do (Build.SpeculativeRefitsChooseWhatTheSequentialSchedule-
// Chooses runs the real thing on a city).
#include "preprocess/refit_schedule.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <random>

namespace {

// A fit as the schedule sees it: how many splats, which fit (scale index * 2 + creases), and whether it
// stopped at its cap (then it holds exactly the cap, the first splats of the uncapped fit).
struct FakeFit {
  std::size_t splats = 0;
  int which = -1;
  bool stopped = false;
};

int scale_index(double scale) { return scale == 1.0 ? 0 : scale == 2.0 ? 1 : scale == 4.0 ? 2 : 3; }

// The fit of `splats` splats (uncapped) at `scale`, as a cover given `cap` leaves it (CoverParams::max_splats).
FakeFit fake_fit(std::size_t splats, double scale, bool creases, std::size_t cap) {
  FakeFit f{splats, scale_index(scale) * 2 + (creases ? 1 : 0), false};
  if (cap > 0 && f.splats > cap) f.splats = cap, f.stopped = true;
  return f;
}

}  // namespace

TEST(RefitSchedule, SpeculativeKeepsTheFitTheSequentialScheduleKeeps) {
  std::mt19937_64 rng(12345);
  std::size_t stops = 0, cases_refitted = 0, kept_smallest_scale = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::size_t full[4][2];  // uncapped counts by scale index and creases
    const std::size_t top = 1 + rng() % 300;
    for (auto& row : full)
      for (std::size_t& n : row) n = 1 + rng() % top;
    const double budget = double(rng() % 150);
    const bool refits = rng() % 8 != 0;
    const int largest = int(rng() % 5) - 1;  // the largest allowed scale index; -1: none
    std::atomic<std::size_t> stopped{0};
    auto fit = [&](double scale, bool creases, std::size_t cap) {
      const FakeFit f = fake_fit(full[scale_index(scale)][creases ? 1 : 0], scale, creases, cap);
      if (f.stopped) ++stopped;
      return f;
    };
    auto count = [](const FakeFit& f) { return f.splats; };
    auto allowed = [&](double scale) { return scale_index(scale) <= largest; };
    const FakeFit sequential = ps::detail::refit_schedule<FakeFit>(fit, count, budget, refits, allowed, false);
    stops += stopped.exchange(0);
    const FakeFit speculative = ps::detail::refit_schedule<FakeFit>(fit, count, budget, refits, allowed, true);
    EXPECT_EQ(speculative.stopped, false);
    ASSERT_EQ(sequential.stopped, false) << "trial " << trial << ": a capped fit was kept";
    ASSERT_EQ(speculative.which, sequential.which) << "trial " << trial;
    ASSERT_EQ(speculative.splats, sequential.splats) << "trial " << trial;
    if (refits && double(full[0][1]) > budget) ++cases_refitted;
    if (sequential.which % 2 == 0) ++kept_smallest_scale;
  }
  // The made-up counts reach every path: capped fits that stop, refits, crease-free fits kept.
  EXPECT_GT(stops, 1000u);
  EXPECT_GT(cases_refitted, 5000u);
  EXPECT_GT(kept_smallest_scale, 1000u);
}

// The schedule's own rules on hand-picked counts (budget 10): what each case must keep, reasoned from the
// rules in refit_schedule.h, not from the code's output.
TEST(RefitSchedule, KeepsWhatTheRulesSay) {
  for (const bool speculate : {false, true}) {
    auto run = [&](std::size_t f1, std::size_t f2, const std::size_t (&loose)[4], int largest, bool refits = true) {
      auto fit = [&](double scale, bool creases, std::size_t cap) {
        const int s = scale_index(scale);
        return fake_fit(creases ? (s == 0 ? f1 : f2) : loose[s], scale, creases, cap);
      };
      return ps::detail::refit_schedule<FakeFit>(
          fit, [](const FakeFit& f) { return f.splats; }, 10.0, refits,
          [&](double scale) { return scale_index(scale) <= largest; }, speculate);
    };
    // Within budget at once: the first fit (scale 1, creases).
    EXPECT_EQ(run(8, 5, {1, 1, 1, 1}, 3).which, 1);
    // No refits allowed: the first fit whatever its count.
    EXPECT_EQ(run(50, 5, {1, 1, 1, 1}, 3, false).which, 1);
    // Over budget, twice the tolerance within it: that fit (scale 2, creases).
    EXPECT_EQ(run(50, 9, {1, 1, 1, 1}, 3).which, 3);
    // Both over: the smallest crease-free scale within budget, here scale 1 (falling counts 9, 7, 5, 3).
    EXPECT_EQ(run(50, 40, {9, 7, 5, 3}, 3).which, 0);
    // Crease-free within budget only from scale 4 on: scale 4.
    EXPECT_EQ(run(50, 40, {30, 20, 9, 3}, 3).which, 4);
    // ... but scale 4 not allowed by the node's size: none within, the fewest splats (scale 2: 20) kept.
    EXPECT_EQ(run(50, 40, {30, 20, 9, 3}, 1).which, 2);
    // Nothing within and crease-free fits worse than best: best (scale 2 with creases, 40) kept.
    EXPECT_EQ(run(50, 40, {60, 70, 80, 90}, 3).which, 3);
  }
}
