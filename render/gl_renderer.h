#pragma once
// Off-screen OpenGL 3.3 core rendering of a RenderScene into an RGBA image, on whichever
// context render/gl_context.h gives (EGL or OSMesa, both llvmpipe without a display). Text is
// drawn from FreeType glyph atlases (render/font.h).
#include <memory>
#include <string>

#include "core/result.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/mesh.h"
#include "render/render_scene.h"

namespace qocsim::render {

struct RendererConfig {
  int width = 1280, height = 720;
  int msaa_samples = 1;  // 1: off; 4: 4x MSAA (about 4.5x the cost on llvmpipe)
  GlBackend backend = GlBackend::kAuto;
  bool text = true;  // load a font; scenes with text need it
  std::string font;  // empty: DejaVu Sans (render/font.h)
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
  // The context's platform ("egl-device", "egl-surfaceless", "osmesa").
  std::string backend() const;
  // The font's text width [px] (0 without text).
  float TextWidth(const std::string& utf8, int size_px);

 private:
  Renderer() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace qocsim::render
