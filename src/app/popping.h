// Popping, measured: how much consecutive frames of a still camera change while a store's detail
// arrives under an upload budget, with and without cross-fades (stream/fade.h). `bench_popping` prints it
// for any store; a test holds the fades to at most half the change of switching at once.
#pragma once

#include "io/store_reader.h"
#include "render/camera.h"
#include "render/splat_renderer.h"
#include "stream/streamer.h"

#include <cstdint>
#include <string>

namespace ps::app {

struct PoppingRun {
  int fade_frames = 0;
  int frames = 0;                   ///< frames drawn until the picture settled (or the limit)
  bool settled = false;             ///< the cut was complete, nothing uploaded and nothing fading
  double max_dssim = 0.0;           ///< largest 1 - SSIM (render::ssim) between consecutive frames
  double min_psnr_db = 0.0;         ///< lowest PSNR between consecutive frames (infinity when none changed)
  std::uint64_t max_splats = 0;     ///< most splats drawn in a frame
  std::uint64_t max_uncovered_increase = 0;  ///< largest rise of empty pixels from one frame to the next
};

/// Streams `store` in deterministic mode at the still `camera` from the pinned top, drawing every frame
/// into a width x height target, until the picture settles or `max_frames`; `config.fade_frames` says
/// whether children fade in. `frames_dir` (when not empty): every frame also written there as
/// frame_00000.png, ... Needs a current GL context.
PoppingRun measure_popping(const Store& store, const render::Camera& camera, int width, int height,
                           const render::RenderSettings& settings, stream::StreamConfig config, int max_frames,
                           const std::string& frames_dir = "");

}  // namespace ps::app
