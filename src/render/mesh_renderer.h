// Ground truth: a triangle mesh with per-pixel Phong shading of its interpolated (crease-aware) vertex
// normals, under the same camera, lights and material as the splats ("Phong shaded polygons").
#pragma once

#include "io/mesh.h"
#include "render/frame.h"

namespace ps::render {

/// A mesh on the GPU, one vertex per triangle corner (corner normals differ across creases), positions
/// relative to the centre of its bounding box.
class MeshBatch {
 public:
  explicit MeshBatch(const Mesh& mesh);
  ~MeshBatch();
  MeshBatch(const MeshBatch&) = delete;
  MeshBatch& operator=(const MeshBatch&) = delete;
  std::size_t triangles() const { return triangles_; }
  const glm::dvec3& origin() const { return origin_; }
  unsigned vao() const { return vao_; }

 private:
  std::size_t triangles_ = 0;
  glm::dvec3 origin_{0.0};
  unsigned vao_ = 0, vbo_ = 0;
};

class MeshRenderer {
 public:
  MeshRenderer();
  /// Renders the mesh into `target` (cleared first) and resolves it; stats count triangles.
  FrameStats render(const Camera& camera, const MeshBatch& mesh, RenderTarget& target, const RenderSettings& settings);

 private:
  FrameContext frame_;
  Program program_;
  PassTimer timer_;
};

}  // namespace ps::render
