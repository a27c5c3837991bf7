// A single image streams deterministic frames without drawing until the cut is complete (or
// --max-frames), then draws it once: the converged picture for a view, independent of timing. A camera
// path draws every frame, as the runtime would show it, and writes one CSV row per frame.
#include "app/render_store.h"

#include "app/store_view.h"

#include "io/json_io.h"
#include "io/store_format.h"
#include "render/camera_path.h"
#include "render/gl_context.h"
#include "render/image_io.h"
#include "render/stream_renderer.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace ps::app {
namespace {

void write_image(const std::string& path, const render::RenderTarget& target) {
  render::write_png(path, render::image_from_gl(target.read_color(), target.width(), target.height()));
}

}  // namespace

const char* const kStreamCsvHeader =
    "frame,splats_drawn,nodes_drawn,upload_bytes,gpu_bytes,cache_bytes,resident_splats,max_sse_px,nodes_wanted,"
    "nodes_missing,nodes_skipped,nodes_failed,loads_cancelled,complete,ms_select,ms_load_wait,ms_upload,ms_draw,"
    "nodes_fading,splats_fading\n";

std::string stream_csv_row(std::size_t index, const render::StreamFrame& f) {
  const stream::StreamStats& s = f.stream;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%zu,%llu,%u,%llu,%llu,%llu,%llu,%.6g,%u,%u,%u,%u,%u,%d,%.3f,%.3f,%.3f,%.3f,%u,%llu\n", index,
                (unsigned long long)s.splats_drawn, s.nodes_drawn, (unsigned long long)s.upload_bytes,
                (unsigned long long)s.gpu_bytes, (unsigned long long)s.cache_bytes,
                (unsigned long long)s.resident_splats, s.max_sse_px, s.nodes_wanted, s.nodes_missing, s.nodes_skipped,
                s.nodes_failed, s.loads_cancelled, s.complete ? 1 : 0, s.ms_select, s.ms_load_wait, f.ms_upload,
                f.ms_draw, s.nodes_fading, (unsigned long long)s.splats_fading);
  return buf;
}

bool is_store(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec) && std::filesystem::exists(path + "/meta.json", ec);
}

int render_store(const StoreRenderJob& job, const RenderOptions& view) {
  if (view.mesh_mode) throw UsageError("--mode mesh draws meshes; a store holds splats (flat, gouraud, phong)");
  if (!job.camera_path && job.orbit_frames <= 0 && !job.output)
    throw UsageError("-o OUT.png is required (or --camera-path)");
  const bool path = job.camera_path || job.orbit_frames > 0;
  if (job.frames_dir && !path) throw UsageError("--frames DIR goes with --camera-path or --orbit-frames");
  if (job.camera_path && job.orbit_frames > 0) throw UsageError("--camera-path and --orbit-frames exclude each other");
  if (path && (job.depth || job.normals))
    throw UsageError("--depth and --normals are written for one image, not a path");
  const Store store(job.store);
  Warnings warned;
  stream::StreamConfig config = job.stream;
  std::vector<render::Camera> cameras;
  if (job.camera_path)
    cameras = render::read_camera_path(*job.camera_path);
  else if (!path)
    config.deterministic = true, config.fade_frames = 0;  // a single image is the converged cut, whatever the timing
  const std::unique_ptr<stream::Streamer> streamer = start_streamer(store, config, warned);
  const Bounds bounds = store_data_bounds(store, streamer->hierarchy()[0].bounds);
  if (job.orbit_frames > 0) {
    // Once around the store from --view, closing in from the framing distance to half of it.
    const double aspect = double(view.width) / double(view.height);
    for (long long i = 0; i < job.orbit_frames; ++i) {
      const double t = job.orbit_frames > 1 ? double(i) / double(job.orbit_frames - 1) : 0.0;
      render::Camera c =
          render::orbit_camera(bounds, view.azimuth + 360.0 * t, view.elevation, view.up, aspect, view.fov);
      c.eye = c.target + (c.eye - c.target) * (1.0 - 0.5 * t);
      cameras.push_back(c);
    }
  } else if (!job.camera_path) {
    cameras.push_back(make_camera(view, bounds));
  }

  auto context = render::create_headless_context();
  render::RenderTarget target(view.width, view.height);
  render::StreamRenderer renderer(*streamer);
  warned.warn(renderer.prime());
  if (job.frames_dir) std::filesystem::create_directories(*job.frames_dir);

  std::string csv = kStreamCsvHeader;
  render::StreamFrame last;
  std::size_t streamed = 0;
  if (!path) {
    // Stream (deterministically) until nothing more is wanted, then draw that cut.
    for (; streamed < std::size_t(job.max_frames); ++streamed) {
      render::StreamFrame f = renderer.stream(cameras[0], view.width, view.height);
      warned.warn(f.warnings);
      csv += stream_csv_row(streamed, f);
      if (f.stream.complete && f.stream.upload_bytes == 0) break;
    }
    last = renderer.render(cameras[0], target, view.settings);
    warned.warn(last.warnings);
    csv += stream_csv_row(++streamed, last);
    write_image(*job.output, target);
    write_surface_outputs(target, job.depth, job.normals);
  } else {
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      render::StreamFrame f = renderer.render(cameras[i], target, view.settings);
      warned.warn(f.warnings);
      csv += stream_csv_row(i, f);
      if (job.frames_dir) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05zu.png", i);
        write_image(*job.frames_dir + name, target);
      }
      last = std::move(f);
    }
    if (job.output) write_image(*job.output, target);
  }
  if (job.stats) {
    const std::string& p = *job.stats;
    if (path || (p.size() >= 4 && p.substr(p.size() - 4) == ".csv")) {
      write_file_atomic(p, csv.data(), csv.size());
    } else {
      const stream::StreamStats& s = last.stream;
      nlohmann::ordered_json j;
      j["mode"] = render::to_string(view.settings.mode);
      j["width"] = view.width;
      j["height"] = view.height;
      j["frames_streamed"] = streamed;
      j["complete"] = s.complete;
      j["splats_drawn"] = s.splats_drawn;
      j["nodes_drawn"] = s.nodes_drawn;
      j["gpu_bytes"] = s.gpu_bytes;
      j["resident_splats"] = s.resident_splats;
      j["cache_bytes"] = s.cache_bytes;
      j["max_sse_px"] = s.max_sse_px;
      j["nodes_skipped"] = s.nodes_skipped;
      j["submitted"] = last.render.submitted;
      j["drawn"] = last.render.drawn;
      j["ms_visibility"] = json_rounded(last.render.ms_visibility, 3);
      j["ms_accumulate"] = json_rounded(last.render.ms_accumulate, 3);
      j["ms_normalize"] = json_rounded(last.render.ms_normalize, 3);
      j["gl_renderer"] = context->description();
      const std::string text = json_text(j) + "\n";
      write_file_atomic(p, text.data(), text.size());
    }
  }
  return 0;
}

}  // namespace ps::app
