// `phongsplat render STORE`: a store drawn through the streaming runtime, one image or a camera path.
#pragma once

#include "app/render_options.h"
#include "render/render_target.h"
#include "render/stream_renderer.h"
#include "stream/streamer.h"

#include <optional>
#include <string>

namespace ps::app {

struct StoreRenderJob {
  std::string store;
  std::optional<std::string> output;       ///< -o: the image (single camera), or the path's last frame
  std::optional<std::string> camera_path;  ///< --camera-path PATH.json
  std::optional<std::string> frames_dir;   ///< --frames DIR: frame_00000.png, ...
  long long orbit_frames = 0;              ///< --orbit-frames N: a generated path (see render's --help)
  std::optional<std::string> stats;        ///< --stats: CSV per frame (.csv), else JSON of the image
  std::optional<std::string> depth, normals;
  long long max_frames = 10000;  ///< single image: stream at most this many frames to converge
  stream::StreamConfig stream;
};

/// Runs the job; warnings (skipped nodes) go to stderr once each. Returns the exit status.
int render_store(const StoreRenderJob& job, const RenderOptions& view);

/// --depth (PFM) and --normals (PNG) of a rendered target (cmd_render.cpp).
void write_surface_outputs(const render::RenderTarget& target, const std::optional<std::string>& depth,
                           const std::optional<std::string>& normals);

/// The per-frame statistics CSV of `render STORE` (docs/FORMAT.md): the header line, and one row.
extern const char* const kStreamCsvHeader;
std::string stream_csv_row(std::size_t index, const render::StreamFrame& f);

/// True when `path` is a store directory (it holds meta.json).
bool is_store(const std::string& path);

}  // namespace ps::app
