// Internal to preprocess: the refitting schedule of LodParams::reduction (lod_builder.cpp's inner nodes),
// apart from the fits themselves, so that a test can drive it with fits of any counts.
#pragma once

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <cstddef>
#include <optional>
#include <utility>

namespace ps::detail {

/// The fit an inner node keeps. `fit(scale, creases, cap)` fits at scale x the node's tolerance, with or
/// without sharp features; with cap > 0 it may stop once it holds `cap` splats (CoverParams::max_splats:
/// it then holds exactly `cap`). `count(f)`: f's splats. `budget`: the most splats a kept fit may have.
/// `refits`: whether refitting applies at all (LodParams::reduction > 0 and twice the tolerance within the
/// node); `allowed(scale)`: whether the node's size allows that scale (scales it does not are not tried).
///
/// Schedule: the fit at scale 1 with creases; if over budget, at scale 2 with creases, kept if smaller;
/// if still over budget, a bisection over scales 1, 2, 4, 8 without creases for the smallest scale
/// within budget (the crease-free count falls as the scale grows), else the fit with the fewest splats.
/// Deterministic: it depends only on the counts.
///
/// Every fit after the first is capped at the best count so far: best is then over budget, so a fit that
/// reaches that count is neither within budget nor smaller than best and is discarded whatever its end,
/// and an uncapped fit that would have reached it is discarded just the same. So `speculate` runs the
/// fits at once instead (the two with creases together, then every bisection scale together), uncapped,
/// and makes the same choices from them: more work, less time where cores would idle.
template <class Fit, class FitFn, class CountFn, class AllowedFn>
Fit refit_schedule(const FitFn& fit, const CountFn& count, double budget, bool refits, const AllowedFn& allowed,
                   bool speculate) {
  auto within = [&](const Fit& f) { return double(count(f)) <= budget; };
  Fit best, wider;
  if (speculate && refits) {
    tbb::parallel_invoke([&] { best = fit(1.0, true, std::size_t(0)); }, [&] { wider = fit(2.0, true, std::size_t(0)); });
  } else {
    best = fit(1.0, true, std::size_t(0));
  }
  if (!refits || within(best)) return best;
  if (!speculate) wider = fit(2.0, true, count(best));
  if (count(wider) < count(best)) best = std::move(wider);
  if (within(best)) return best;
  static constexpr double kScales[] = {1.0, 2.0, 4.0, 8.0};
  int lo = 0, hi = 3;  // 2 first, then 1 or 4, then 8: at most three fits instead of four
  while (hi >= 0 && !allowed(kScales[hi])) --hi;
  std::optional<Fit> ahead[4];  // speculate: every scale the bisection may visit, fitted at once
  if (speculate && hi >= 0)
    tbb::parallel_for(0, hi + 1, [&](int i) { ahead[i] = fit(kScales[i], false, std::size_t(0)); });
  std::optional<Fit> smallest;
  while (lo <= hi) {
    const int mid = (lo + hi) / 2;
    Fit loose = ahead[mid] ? std::move(*ahead[mid]) : fit(kScales[mid], false, count(best));
    if (within(loose)) {
      smallest = std::move(loose);
      hi = mid - 1;
    } else {
      if (count(loose) < count(best)) best = std::move(loose);
      lo = mid + 1;
    }
  }
  return smallest ? std::move(*smallest) : std::move(best);
}

}  // namespace ps::detail
