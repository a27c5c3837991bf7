// Smooth refinement (stream/fade.h): a child that starts being drawn cross-fades with its parent's
// octant over --fade frames, with weights (age + 1) / (frames + 1) and their complements, never over the
// splat budget and never in the first frame; and, measured on the image, the largest change between
// consecutive frames at a still camera while detail streams in is at most half of what switching at once
// gives (1 - SSIM; render::ssim is checked against a direct evaluation in test_render_ssim.cpp), with no
// more empty pixels appearing from one frame to the next than without fades.
#include "app/popping.h"
#include "render/gl_context.h"
#include "stream/streamer.h"

#include "stream_fixture.h"

#include <gtest/gtest.h>

#include <map>

namespace ps {
namespace {

using stream::StreamConfig;

StreamConfig small_budgets(int fade) {
  StreamConfig c;
  c.deterministic = true;
  c.sse_px = 0.5;
  c.budgets.gpu_bytes = 256 << 10;
  c.budgets.upload_bytes = 64 << 10;
  c.fade_frames = fade;
  return c;
}

const render::Camera kStill = test::terrain_camera(300, 350, 160, 520, 560);

/// Per frame of a still camera: node -> weight of its ordinary ranges, and the blend-only ranges.
struct FadeLog {
  std::vector<std::map<std::int32_t, float>> weights;
  std::vector<std::vector<stream::DrawRange>> blends;
  std::vector<std::uint64_t> splats;
};

FadeLog run_still(const Store& store, const StreamConfig& config, int frames) {
  stream::Streamer s(store, config);
  stream::FramePlan plan;
  while (s.prime(plan)) {
  }
  FadeLog log;
  for (int f = 0; f < frames; ++f) {
    plan = s.frame(test::view_of(kStill));
    std::map<std::int32_t, float> w;
    std::vector<stream::DrawRange> b;
    for (const stream::DrawRange& r : plan.cut.ranges) (r.blend_only ? (b.push_back(r), void()) : (w[r.node] = r.weight, void()));
    log.weights.push_back(w);
    log.blends.push_back(b);
    log.splats.push_back(plan.stats.splats_drawn);
  }
  return log;
}

TEST(Fades, WeightsRampOverTheFadeFramesThenStop) {
  const Store store(test::terrain_store());
  const int F = 4;
  const FadeLog log = run_still(store, small_budgets(F), 20);
  const FadeLog none = run_still(store, small_budgets(0), 20);
  for (const auto& [node, w] : log.weights[0]) EXPECT_EQ(w, 1.0f) << "nothing fades in the first frame";
  EXPECT_TRUE(log.blends[0].empty());
  int faded = 0;
  std::map<std::int32_t, int> first_seen;
  for (std::size_t f = 0; f < log.weights.size(); ++f)
    for (const auto& [node, w] : log.weights[f]) first_seen.emplace(node, int(f));
  for (const auto& [node, f0] : first_seen) {
    if (f0 == 0) continue;
    ++faded;
    for (int age = 0; age <= F + 1 && f0 + age < int(log.weights.size()); ++age) {
      const float expected = age < F ? float(age + 1) / float(F + 1) : 1.0f;
      ASSERT_TRUE(log.weights[std::size_t(f0 + age)].count(node)) << "a node stays drawn at a still camera";
      EXPECT_FLOAT_EQ(log.weights[std::size_t(f0 + age)].at(node), expected) << "node " << node << " age " << age;
    }
  }
  EXPECT_GT(faded, 5) << "the still camera streams detail in";
  // Once every fade has run its course, the frame is the one without fades.
  EXPECT_TRUE(log.blends.back().empty());
  EXPECT_EQ(log.weights.back(), none.weights.back());
  for (const auto& [node, w] : none.weights.back()) EXPECT_EQ(w, 1.0f);
  for (const auto& b : none.blends) EXPECT_TRUE(b.empty()) << "--fade 0 never blends";
}

TEST(Fades, NeverOverTheSplatBudget) {
  const Store store(test::terrain_store());
  StreamConfig tight = small_budgets(6);
  const FadeLog free_run = run_still(store, small_budgets(0), 20);
  std::uint64_t most = 0;
  for (std::uint64_t s : free_run.splats) most = std::max(most, s);
  tight.budgets.splats = most + 200;  // room for a few fading octants, not all of them
  const FadeLog log = run_still(store, tight, 20);
  int blended_frames = 0;
  for (std::size_t f = 0; f < log.splats.size(); ++f) {
    EXPECT_LE(log.splats[f], tight.budgets.splats) << "frame " << f;
    blended_frames += !log.blends[f].empty();
  }
  EXPECT_GT(blended_frames, 0);
}

TEST(Fades, HalveTheLargestChangeBetweenFrames) {
  const Store store(test::terrain_store());
  auto context = render::create_headless_context();
  render::RenderSettings settings;
  const app::PoppingRun at_once = app::measure_popping(store, kStill, 320, 240, settings, small_budgets(0), 200);
  const app::PoppingRun faded = app::measure_popping(store, kStill, 320, 240, settings, small_budgets(4), 200);
  std::printf("popping: 1 - SSIM %.4f at once, %.4f with --fade 4 (ratio %.3f); PSNR %.2f / %.2f dB; frames %d / %d\n",
              at_once.max_dssim, faded.max_dssim, faded.max_dssim / at_once.max_dssim, at_once.min_psnr_db,
              faded.min_psnr_db, at_once.frames, faded.frames);
  ASSERT_TRUE(at_once.settled);
  ASSERT_TRUE(faded.settled);
  EXPECT_GT(at_once.frames, 2) << "the detail must stream in over several frames";
  EXPECT_GT(at_once.max_dssim, 0.01) << "switching at once must visibly pop for the comparison to mean anything";
  EXPECT_LE(faded.max_dssim, 0.5 * at_once.max_dssim);
  EXPECT_GT(faded.min_psnr_db, at_once.min_psnr_db);
  EXPECT_LE(faded.max_uncovered_increase, at_once.max_uncovered_increase) << "a fade opens no holes";
}

}  // namespace
}  // namespace ps
