#include "render/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <fmt/format.h>

#include <type_traits>
#include <vector>

#include "core/enum_names.h"

namespace qocsim::render {
namespace {

class EglContext final : public GlContext {
 public:
  ~EglContext() override {
    if (display_ != EGL_NO_DISPLAY) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
      eglTerminate(display_);
    }
  }
  // `device`: the device platform (EGL_EXT_platform_device) or the surfaceless one.
  static core::Result<std::unique_ptr<GlContext>> Create(bool device) {
    const char* platform = device ? "egl-device" : "egl-surfaceless";
    auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_display) return Fail(platform, "no eglGetPlatformDisplayEXT");
    EGLDisplay display = EGL_NO_DISPLAY;
    if (device) {
      auto query_devices =
          reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
      EGLDeviceEXT devices[16];
      EGLint count = 0;
      if (!query_devices || !query_devices(16, devices, &count) || count == 0) {
        return Fail(platform, "no EGL device");
      }
      display = get_display(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
    } else {
      display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    }
    if (display == EGL_NO_DISPLAY) return Fail(platform, "no display");
    std::unique_ptr<EglContext> c(new EglContext());
    c->display_ = display;
    c->platform_ = platform;
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) {
      c->display_ = EGL_NO_DISPLAY;
      return Fail(platform, fmt::format("eglInitialize failed (0x{:x})", eglGetError()));
    }
    if (!eglBindAPI(EGL_OPENGL_API)) return Fail(platform, "no desktop OpenGL");
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                              3,
                              EGL_CONTEXT_MINOR_VERSION,
                              3,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK,
                              EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              EGL_NONE};
    // No config and no surface: the renderer draws into its own framebuffer object
    // (EGL_KHR_no_config_context, EGL_KHR_surfaceless_context).
    c->context_ = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (c->context_ == EGL_NO_CONTEXT) {
      return Fail(platform, fmt::format("no GL 3.3 core context (0x{:x})", eglGetError()));
    }
    if (!c->MakeCurrent()) return Fail(platform, "eglMakeCurrent failed");
    return std::unique_ptr<GlContext>(std::move(c));
  }
  bool MakeCurrent() override {
    return eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_TRUE;
  }
  void* ProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(eglGetProcAddress(name));
  }
  std::string name() const override { return platform_; }

 private:
  EglContext() = default;
  static core::Error Fail(const char* platform, const std::string& why) {
    return core::RuntimeFailure(fmt::format("{}: {}", platform, why), core::AtFlag("--gl"));
  }
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string platform_;
};

// OSMesa's entry points, from the library loaded on first use: linked, it would map Mesa's LLVM
// into every process of qocsim, most of which never draw. Never unloaded (Mesa keeps threads).
struct OsmesaApi {
  decltype(&OSMesaCreateContextAttribs) create_context;
  decltype(&OSMesaMakeCurrent) make_current;
  decltype(&OSMesaGetProcAddress) proc_address;
  decltype(&OSMesaDestroyContext) destroy_context;
};

core::Result<const OsmesaApi*> LoadOsmesa() {
  static const core::Result<OsmesaApi> api = []() -> core::Result<OsmesaApi> {
    void* library = dlopen(QOCSIM_OSMESA_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (!library) {
      return core::RuntimeFailure(
          fmt::format("osmesa: cannot load {}: {}", QOCSIM_OSMESA_SONAME, dlerror()),
          core::AtFlag("--gl"));
    }
    OsmesaApi a{};
    const char* missing = nullptr;
    const auto bind = [&](auto& entry, const char* name) {
      entry = reinterpret_cast<std::remove_reference_t<decltype(entry)>>(dlsym(library, name));
      if (!entry && !missing) missing = name;
    };
    bind(a.create_context, "OSMesaCreateContextAttribs");
    bind(a.make_current, "OSMesaMakeCurrent");
    bind(a.proc_address, "OSMesaGetProcAddress");
    bind(a.destroy_context, "OSMesaDestroyContext");
    if (missing) {
      return core::RuntimeFailure(
          fmt::format("osmesa: {} has no {}", QOCSIM_OSMESA_SONAME, missing), core::AtFlag("--gl"));
    }
    return a;
  }();
  if (!api.ok()) return api.error();
  return &*api;
}

class OsmesaContext final : public GlContext {
 public:
  ~OsmesaContext() override {
    if (context_) api_->destroy_context(context_);
  }
  static core::Result<std::unique_ptr<GlContext>> Create() {
    auto api = LoadOsmesa();
    if (!api.ok()) return api.error();
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    std::unique_ptr<OsmesaContext> c(new OsmesaContext(*api));
    c->context_ = c->api_->create_context(attribs, nullptr);
    if (!c->context_) {
      return core::RuntimeFailure("osmesa: no GL 3.3 core context", core::AtFlag("--gl"));
    }
    if (!c->MakeCurrent())
      return core::RuntimeFailure("osmesa: OSMesaMakeCurrent failed", core::AtFlag("--gl"));
    return std::unique_ptr<GlContext>(std::move(c));
  }
  // A token default framebuffer: the renderer draws into its own framebuffer object.
  bool MakeCurrent() override {
    return api_->make_current(context_, buffer_.data(), GL_UNSIGNED_BYTE, kSide, kSide) != 0;
  }
  void* ProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(api_->proc_address(name));
  }
  std::string name() const override { return "osmesa"; }

 private:
  static constexpr int kSide = 16;
  explicit OsmesaContext(const OsmesaApi* api) : api_(api), buffer_(kSide * kSide * 4) {}
  const OsmesaApi* api_;
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

constexpr core::EnumName<GlBackend> kBackendNames[] = {
    {GlBackend::kAuto, "auto"}, {GlBackend::kEgl, "egl"}, {GlBackend::kOsmesa, "osmesa"}};

core::Result<GlBackend> ParseGlBackend(const std::string& text) {
  auto backend = core::ParseName(kBackendNames, text, "GL back-end");
  if (!backend.ok()) return core::BadInput(backend.error().message, core::AtFlag("--gl"));
  return backend;
}

core::Result<std::unique_ptr<GlContext>> GlContext::Create(GlBackend backend) {
  std::vector<std::string> failures;
  auto attempt = [&](core::Result<std::unique_ptr<GlContext>> r) -> std::unique_ptr<GlContext> {
    if (r.ok()) return std::move(*r);
    failures.push_back(r.error().message);
    return nullptr;
  };
  if (backend != GlBackend::kOsmesa) {
    for (const bool device : {true, false}) {
      if (auto c = attempt(EglContext::Create(device))) return c;
    }
  }
  if (backend != GlBackend::kEgl) {
    if (auto c = attempt(OsmesaContext::Create())) return c;
  }
  std::string all;
  for (const auto& f : failures) all += (all.empty() ? "" : "; ") + f;
  return core::RuntimeFailure("no off-screen GL context: " + all, core::AtFlag("--gl"));
}

}  // namespace qocsim::render
