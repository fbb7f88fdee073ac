#pragma once
// Off-screen OpenGL 3.3 core rendering of a RenderScene into an RGBA image, on OSMesa
// (llvmpipe). The GL context sits behind this class so an EGL backend can replace it when Mesa
// drops OSMesa (Mesa 25.1 removed it).
#include <memory>

#include "core/result.h"
#include "render/image.h"
#include "render/mesh.h"
#include "render/render_scene.h"

namespace qocsim::render {

struct RendererConfig {
  int width = 1280, height = 720;
  int msaa_samples = 1;  // 1: off; 4: 4x MSAA (about 4.5x the cost on llvmpipe)
};

class Renderer {
 public:
  static core::Result<std::unique_ptr<Renderer>> Create(const RendererConfig& config,
                                                        const Mesh& agv_mesh);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the scene; the image stays valid until the next call.
  const Image& Draw(const RenderScene& scene);

 private:
  Renderer() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace qocsim::render
