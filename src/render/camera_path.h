// Camera paths for streamed renders (`render STORE --camera-path`, and the viewer's replay): a list of
// cameras in store coordinates (docs/FORMAT.md, "Camera path").
#pragma once

#include "render/camera.h"

#include <string>
#include <vector>

namespace ps::render {

/// Reads {"fov_y": deg, "frames": [{"eye": [x,y,z], "target": [x,y,z], "up": [x,y,z], "fov_y": deg}, ...]}
/// or the same with "keyframes" instead of "frames" and "frames_between": N (N interpolated cameras
/// between consecutive keyframes: eye, target and up linearly, fov_y too). "up" defaults to [0, 0, 1],
/// fov_y to 45 (per frame overrides the top level). Both "frames" and "keyframes" may be given: frames
/// first. Throws InputError naming the file, the frame and what was expected.
std::vector<Camera> read_camera_path(const std::string& path);

}  // namespace ps::render
