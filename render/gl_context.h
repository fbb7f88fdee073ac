#pragma once
// An off-screen OpenGL 3.3 core context, without a display: EGL (device platform, then
// surfaceless) or OSMesa. The backends differ only here; the renderer draws into its own
// framebuffer object through GL functions resolved from the context that created them.
#include <memory>
#include <string>

#include "core/result.h"

namespace qocsim::render {

enum class GlBackend { kAuto, kEgl, kOsmesa };
core::Result<GlBackend> ParseGlBackend(const std::string& text);  // auto | egl | osmesa

class GlContext {
 public:
  virtual ~GlContext() = default;
  // auto: the EGL device platform, then EGL surfaceless, then OSMesa; the first that gives a
  // GL 3.3 core context.
  static core::Result<std::unique_ptr<GlContext>> Create(GlBackend backend);
  virtual bool MakeCurrent() = 0;
  virtual void* ProcAddress(const char* name) const = 0;
  // "egl-device", "egl-surfaceless" or "osmesa", and the GL renderer string.
  virtual std::string name() const = 0;
};

}  // namespace qocsim::render
