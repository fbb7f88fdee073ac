#include "render/gl_renderer.h"

#include <GL/glcorearb.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <map>
#include <vector>

#include "render/camera.h"
#include "render/font.h"

namespace qocsim::render {
namespace {

// Every GL function the renderer calls, resolved from its context (no link-time GL library:
// EGL and OSMesa each hand out their own).
#define QOCSIM_GL_FUNCTIONS(X)                                               \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                   \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                     \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                         \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                               \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                             \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                       \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                               \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                           \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                               \
  X(PFNGLBUFFERDATAPROC, BufferData)                                         \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                 \
  X(PFNGLCLEARPROC, Clear)                                                   \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                         \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                   \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                   \
  X(PFNGLCREATESHADERPROC, CreateShader)                                     \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                     \
  X(PFNGLDISABLEPROC, Disable)                                               \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                         \
  X(PFNGLDRAWELEMENTSINSTANCEDPROC, DrawElementsInstanced)                   \
  X(PFNGLENABLEPROC, Enable)                                                 \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)               \
  X(PFNGLFINISHPROC, Finish)                                                 \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)               \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                         \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                               \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                             \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                       \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                               \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                     \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                             \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                       \
  X(PFNGLGETSTRINGPROC, GetString)                                           \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                         \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                       \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                       \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                         \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                       \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample) \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                     \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                         \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                   \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                           \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                             \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                         \
  X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                       \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                       \
  X(PFNGLVIEWPORTPROC, Viewport)

struct Gl {
#define QOCSIM_GL_MEMBER(type, name) type name = nullptr;
  QOCSIM_GL_FUNCTIONS(QOCSIM_GL_MEMBER)
#undef QOCSIM_GL_MEMBER
  // Returns the first function the context does not have (empty: all resolved).
  std::string Load(const GlContext& c) {
#define QOCSIM_GL_LOAD(type, name)                          \
  name = reinterpret_cast<type>(c.ProcAddress("gl" #name)); \
  if (!name) return "gl" #name;
    QOCSIM_GL_FUNCTIONS(QOCSIM_GL_LOAD)
#undef QOCSIM_GL_LOAD
    return "";
  }
};

// Mesh instances: per-instance position, Z-Y-X Euler angles, per-axis scale and colour.
constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 at;
layout(location = 3) in vec3 rpy;
layout(location = 4) in vec3 scale;
layout(location = 5) in vec3 colour;
uniform mat4 view_proj;
out vec3 v_colour;
out vec3 v_normal;
void main() {
  float cr = cos(rpy.x), sr = sin(rpy.x), cp = cos(rpy.y), sp = sin(rpy.y);
  float cy = cos(rpy.z), sy = sin(rpy.z);
  mat3 r = mat3(cy * cp, sy * cp, -sp,
                cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr,
                cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr);
  v_normal = r * (normal / scale);
  v_colour = colour;
  gl_Position = view_proj * vec4(r * (pos * scale) + at, 1.0);
})";
constexpr const char* kMeshFs = R"(#version 330 core
in vec3 v_colour;
in vec3 v_normal;
out vec4 frag;
void main() {
  vec3 light = normalize(vec3(0.4, 0.3, 1.0));
  float d = max(dot(normalize(v_normal), light), 0.0);
  frag = vec4(v_colour * (0.35 + 0.65 * d), 1.0);
})";
constexpr const char* kFlatVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec4 colour;
uniform mat4 view_proj;
out vec4 v_colour;
void main() { v_colour = colour; gl_Position = view_proj * vec4(pos, 1.0); })";
constexpr const char* kFlatFs = R"(#version 330 core
in vec4 v_colour;
out vec4 frag;
void main() { frag = v_colour; })";
constexpr const char* kTextVs = R"(#version 330 core
layout(location = 0) in vec2 pos;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec3 colour;
uniform mat4 view_proj;
out vec2 v_uv;
out vec3 v_colour;
void main() { v_uv = uv; v_colour = colour; gl_Position = view_proj * vec4(pos, 0.0, 1.0); })";
constexpr const char* kTextFs = R"(#version 330 core
in vec2 v_uv;
in vec3 v_colour;
uniform sampler2D atlas;
out vec4 frag;
void main() { frag = vec4(v_colour, texture(atlas, v_uv).r); })";

struct FlatVertex {
  float x, y, z, r, g, b, a;
};
struct TextVertex {
  float x, y, u, v, r, g, b;
};

// A mesh drawn instanced.
struct Batch {
  GLuint vao = 0, vbo = 0, ebo = 0, instances = 0;
  GLsizei indices = 0;
};

}  // namespace

struct Renderer::Impl {
  RendererConfig config;
  std::unique_ptr<GlContext> context;
  Gl gl;
  std::unique_ptr<Font> font;
  Image image;
  GLuint mesh_program = 0, flat_program = 0, text_program = 0;
  Batch body, wheel, disc;
  GLuint flat_vao = 0, flat_vbo = 0, text_vao = 0, text_vbo = 0;
  GLuint fbo = 0, colour = 0, depth = 0;                 // what is read back
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0;  // drawn into when multisampled
  std::map<int, GLuint> atlas_textures;                  // per text size

  GLuint Compile(GLenum type, const char* src, std::string& log) {
    GLuint s = gl.CreateShader(type);
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char buf[2048];
      gl.GetShaderInfoLog(s, sizeof buf, nullptr, buf);
      log += buf;
    }
    return s;
  }

  GLuint Program(const char* vs, const char* fs, std::string& log) {
    GLuint p = gl.CreateProgram();
    GLuint a = Compile(GL_VERTEX_SHADER, vs, log), b = Compile(GL_FRAGMENT_SHADER, fs, log);
    gl.AttachShader(p, a);
    gl.AttachShader(p, b);
    gl.LinkProgram(p);
    gl.DeleteShader(a);
    gl.DeleteShader(b);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) log += "link failed";
    return p;
  }

  Batch MakeBatch(const Mesh& mesh) {
    Batch b;
    gl.GenVertexArrays(1, &b.vao);
    gl.BindVertexArray(b.vao);
    gl.GenBuffers(1, &b.vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, b.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, mesh.vertices.size() * sizeof(float), mesh.vertices.data(),
                  GL_STATIC_DRAW);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                           reinterpret_cast<void*>(3 * sizeof(float)));
    gl.EnableVertexAttribArray(1);
    gl.GenBuffers(1, &b.ebo);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ebo);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, mesh.indices.size() * sizeof(unsigned),
                  mesh.indices.data(), GL_STATIC_DRAW);
    b.indices = static_cast<GLsizei>(mesh.indices.size());
    gl.GenBuffers(1, &b.instances);
    gl.BindBuffer(GL_ARRAY_BUFFER, b.instances);
    for (GLuint k = 0; k < 4; ++k) {  // at, rpy, scale, colour
      gl.VertexAttribPointer(2 + k, 3, GL_FLOAT, GL_FALSE, 12 * sizeof(float),
                             reinterpret_cast<void*>(3 * k * sizeof(float)));
      gl.EnableVertexAttribArray(2 + k);
      gl.VertexAttribDivisor(2 + k, 1);
    }
    return b;
  }

  void DrawInstances(const Batch& b, const std::vector<MeshInstance>& instances) {
    if (instances.empty()) return;
    std::vector<float> data;
    data.reserve(instances.size() * 12);
    for (const MeshInstance& m : instances) {
      data.insert(data.end(), {static_cast<float>(m.pose.x), static_cast<float>(m.pose.y),
                               static_cast<float>(m.pose.z), static_cast<float>(m.pose.roll),
                               static_cast<float>(m.pose.pitch), static_cast<float>(m.pose.yaw),
                               m.sx, m.sy, m.sz, m.colour.r, m.colour.g, m.colour.b});
    }
    gl.BindVertexArray(b.vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, b.instances);
    gl.BufferData(GL_ARRAY_BUFFER, data.size() * sizeof(float), data.data(), GL_STREAM_DRAW);
    gl.DrawElementsInstanced(GL_TRIANGLES, b.indices, GL_UNSIGNED_INT, nullptr,
                             static_cast<GLsizei>(instances.size()));
  }

  void DrawFlat(const std::vector<FlatVertex>& v, GLenum mode, const Eigen::Matrix4f& vp) {
    if (v.empty()) return;
    gl.UseProgram(flat_program);
    gl.UniformMatrix4fv(gl.GetUniformLocation(flat_program, "view_proj"), 1, GL_FALSE, vp.data());
    gl.BindVertexArray(flat_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, flat_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, v.size() * sizeof(FlatVertex), v.data(), GL_STREAM_DRAW);
    gl.DrawArrays(mode, 0, static_cast<GLsizei>(v.size()));
  }

  GLuint AtlasTexture(int size_px) {
    auto found = atlas_textures.find(size_px);
    if (found != atlas_textures.end()) return found->second;
    const GlyphAtlas& a = font->Atlas(size_px);
    GLuint tex = 0;
    gl.GenTextures(1, &tex);
    gl.BindTexture(GL_TEXTURE_2D, tex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, a.width, a.height, 0, GL_RED, GL_UNSIGNED_BYTE,
                  a.alpha.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    atlas_textures.emplace(size_px, tex);
    return tex;
  }

  void DrawTexts(const std::vector<OverlayText>& texts, const Eigen::Matrix4f& pixels) {
    if (texts.empty() || !font) return;
    std::map<int, std::vector<TextVertex>> by_size;
    for (const OverlayText& t : texts) {
      const GlyphAtlas& a = font->Atlas(t.size_px);
      const std::vector<unsigned char> cps = Latin1CodePoints(t.text);
      const float width = font->Width(t.text, t.size_px);
      float pen = std::round(t.anchor == Anchor::kLeft     ? t.x
                             : t.anchor == Anchor::kCentre ? t.x - width / 2
                                                           : t.x - width);
      const float base = std::round(t.y);
      std::vector<TextVertex>& v = by_size[a.size_px];
      for (const unsigned char cp : cps) {
        const Glyph& g = a.glyphs[cp];
        if (g.w > 0 && g.h > 0) {
          const float x0 = pen + g.left, y0 = base - g.top, x1 = x0 + g.w, y1 = y0 + g.h;
          const float u0 = static_cast<float>(g.x) / a.width,
                      v0 = static_cast<float>(g.y) / a.height,
                      u1 = static_cast<float>(g.x + g.w) / a.width,
                      v1 = static_cast<float>(g.y + g.h) / a.height;
          const TextVertex p00{x0, y0, u0, v0, t.colour.r, t.colour.g, t.colour.b},
              p10{x1, y0, u1, v0, t.colour.r, t.colour.g, t.colour.b},
              p11{x1, y1, u1, v1, t.colour.r, t.colour.g, t.colour.b},
              p01{x0, y1, u0, v1, t.colour.r, t.colour.g, t.colour.b};
          v.insert(v.end(), {p00, p10, p11, p00, p11, p01});
        }
        pen += g.advance;
      }
    }
    gl.UseProgram(text_program);
    gl.UniformMatrix4fv(gl.GetUniformLocation(text_program, "view_proj"), 1, GL_FALSE,
                        pixels.data());
    gl.Uniform1i(gl.GetUniformLocation(text_program, "atlas"), 0);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindVertexArray(text_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, text_vbo);
    for (const auto& [size, v] : by_size) {
      gl.BindTexture(GL_TEXTURE_2D, AtlasTexture(size));
      gl.BufferData(GL_ARRAY_BUFFER, v.size() * sizeof(TextVertex), v.data(), GL_STREAM_DRAW);
      gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(v.size()));
    }
  }

  // Colour and depth renderbuffers behind `fbo`, multisampled when samples > 1.
  bool MakeFramebuffer(int samples, GLuint& f, GLuint& c, GLuint& d) {
    const int w = config.width, h = config.height;
    gl.GenFramebuffers(1, &f);
    gl.BindFramebuffer(GL_FRAMEBUFFER, f);
    gl.GenRenderbuffers(1, &c);
    gl.BindRenderbuffer(GL_RENDERBUFFER, c);
    samples > 1 ? gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h)
                : gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c);
    gl.GenRenderbuffers(1, &d);
    gl.BindRenderbuffer(GL_RENDERBUFFER, d);
    samples > 1
        ? gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h)
        : gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, d);
    return gl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  }
};

core::Result<std::unique_ptr<Renderer>> Renderer::Create(const RendererConfig& config,
                                                         const Mesh& mesh) {
  if (config.width < 16 || config.height < 16 || config.width > 7680 || config.height > 4320) {
    return core::BadInput(
        fmt::format("{}x{} is outside 16x16..7680x4320", config.width, config.height),
        core::AtKey("size"));
  }
  if (config.msaa_samples != 1 && config.msaa_samples != 2 && config.msaa_samples != 4 &&
      config.msaa_samples != 8) {
    return core::BadInput("must be 1, 2, 4 or 8", core::AtKey("msaa"));
  }
  std::unique_ptr<Renderer> r(new Renderer());
  r->impl_ = std::make_unique<Impl>();
  Impl& m = *r->impl_;
  m.config = config;
  if (config.text) {
    auto font = Font::Load(config.font);
    if (!font.ok()) return font.error();
    m.font = std::move(*font);
  }
  auto context = GlContext::Create(config.backend);
  if (!context.ok()) return context.error();
  m.context = std::move(*context);
  if (const std::string missing = m.gl.Load(*m.context); !missing.empty()) {
    return core::RuntimeFailure(fmt::format("{}: no {}", m.context->name(), missing),
                                core::AtFlag("--gl"));
  }
  std::string log;
  m.mesh_program = m.Program(kMeshVs, kMeshFs, log);
  m.flat_program = m.Program(kFlatVs, kFlatFs, log);
  m.text_program = m.Program(kTextVs, kTextFs, log);
  if (!log.empty()) return core::RuntimeFailure("shader: " + log, core::AtStage("render"));
  m.body = m.MakeBatch(mesh);
  m.wheel = m.MakeBatch(CylinderMesh(CylinderAxis::kY));
  m.disc = m.MakeBatch(CylinderMesh(CylinderAxis::kZ));
  m.gl.GenVertexArrays(1, &m.flat_vao);
  m.gl.BindVertexArray(m.flat_vao);
  m.gl.GenBuffers(1, &m.flat_vbo);
  m.gl.BindBuffer(GL_ARRAY_BUFFER, m.flat_vbo);
  m.gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(FlatVertex), nullptr);
  m.gl.EnableVertexAttribArray(0);
  m.gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(FlatVertex),
                           reinterpret_cast<void*>(3 * sizeof(float)));
  m.gl.EnableVertexAttribArray(1);
  m.gl.GenVertexArrays(1, &m.text_vao);
  m.gl.BindVertexArray(m.text_vao);
  m.gl.GenBuffers(1, &m.text_vbo);
  m.gl.BindBuffer(GL_ARRAY_BUFFER, m.text_vbo);
  for (GLuint k = 0; k < 3; ++k) {  // pos, uv, colour
    m.gl.VertexAttribPointer(k, k == 2 ? 3 : 2, GL_FLOAT, GL_FALSE, sizeof(TextVertex),
                             reinterpret_cast<void*>(2 * k * sizeof(float)));
    m.gl.EnableVertexAttribArray(k);
  }
  if (!m.MakeFramebuffer(1, m.fbo, m.colour, m.depth) ||
      (config.msaa_samples > 1 &&
       !m.MakeFramebuffer(config.msaa_samples, m.msaa_fbo, m.msaa_colour, m.msaa_depth))) {
    return core::RuntimeFailure("framebuffer incomplete", core::AtStage("render"));
  }
  m.image.width = config.width;
  m.image.height = config.height;
  m.image.rgba.resize(static_cast<std::size_t>(config.width) * config.height * 4);
  return r;
}

Renderer::~Renderer() = default;

std::string Renderer::backend() const { return impl_->context->name(); }

float Renderer::TextWidth(const std::string& utf8, int size_px) {
  return impl_->font ? impl_->font->Width(utf8, size_px) : 0.0f;
}

const Image& Renderer::Draw(const RenderScene& s) {
  Impl& m = *impl_;
  Gl& gl = m.gl;
  const int wi = m.config.width, hi = m.config.height;
  const auto w = static_cast<float>(wi), h = static_cast<float>(hi);
  m.context->MakeCurrent();
  gl.BindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo ? m.msaa_fbo : m.fbo);
  gl.Viewport(0, 0, wi, hi);
  gl.ClearColor(s.background.r, s.background.g, s.background.b, 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_DEPTH_TEST);
  // Drawn upside down in GL terms, so that glReadPixels' first row is the image's top.
  Eigen::Matrix4f flip = Eigen::Matrix4f::Identity();
  flip(1, 1) = -1;
  const Eigen::Matrix4f vp = flip * ViewProjection(s.camera, wi, hi);
  // Floor grid: 1 m, or the power of ten that keeps it under 100 lines per axis on a large
  // scene (a 1 km scene: 10 m lines), every 5th darker.
  std::vector<FlatVertex> lines;
  const float cx = static_cast<float>(s.floor_centre.x), cy = static_cast<float>(s.floor_centre.y);
  const float e = static_cast<float>(std::max(s.floor_extent, 1.0));
  const float step = std::pow(10.0f, std::max(0.0f, std::ceil(std::log10(4 * e / 100))));
  const int half = static_cast<int>(std::ceil(2 * e / step));
  const float ox = std::round(cx / step) * step, oy = std::round(cy / step) * step;
  auto shade = [step](float g) { return std::lround(g / step) % 5 == 0 ? 0.62f : 0.82f; };
  for (int k = -half; k <= half; ++k) {
    const float gx = ox + k * step, gy = oy + k * step, reach = half * step;
    const float ax = shade(gx), ay = shade(gy);
    lines.push_back({gx, oy - reach, 0, ax, ax, ax, 1});
    lines.push_back({gx, oy + reach, 0, ax, ax, ax, 1});
    lines.push_back({ox - reach, gy, 0, ay, ay, ay, 1});
    lines.push_back({ox + reach, gy, 0, ay, ay, ay, 1});
  }
  for (const WorldLine& l : s.lines) {
    lines.push_back({l.x0, l.y0, l.z0, l.colour.r, l.colour.g, l.colour.b, 1});
    lines.push_back({l.x1, l.y1, l.z1, l.colour.r, l.colour.g, l.colour.b, 1});
  }
  m.DrawFlat(lines, GL_LINES, vp);
  gl.UseProgram(m.mesh_program);
  gl.UniformMatrix4fv(gl.GetUniformLocation(m.mesh_program, "view_proj"), 1, GL_FALSE, vp.data());
  m.DrawInstances(m.body, s.bodies);
  m.DrawInstances(m.wheel, s.wheels);
  m.DrawInstances(m.disc, s.discs);
  // The overlay in pixels, on top.
  gl.Disable(GL_DEPTH_TEST);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  Eigen::Matrix4f pixels = Eigen::Matrix4f::Identity();  // (px, py) -> NDC, then flipped
  pixels(0, 0) = 2 / w;
  pixels(0, 3) = -1;
  pixels(1, 1) = -2 / h;
  pixels(1, 3) = 1;
  pixels = flip * pixels;
  std::vector<FlatVertex> tri;
  auto quad = [&tri](float x0, float y0, float x1, float y1, float x2, float y2, float x3, float y3,
                     Rgb c, float alpha) {
    const FlatVertex a{x0, y0, 0, c.r, c.g, c.b, alpha}, b{x1, y1, 0, c.r, c.g, c.b, alpha},
        cc{x2, y2, 0, c.r, c.g, c.b, alpha}, d{x3, y3, 0, c.r, c.g, c.b, alpha};
    tri.insert(tri.end(), {a, b, cc, a, cc, d});
  };
  for (const OverlayRect& r : s.rects) {
    quad(r.x0, r.y0, r.x1, r.y0, r.x1, r.y1, r.x0, r.y1, r.colour, r.alpha);
  }
  for (const OverlayLine& l : s.overlay_lines) {  // a line as a quad `width` wide
    const float dx = l.x1 - l.x0, dy = l.y1 - l.y0, len = std::hypot(dx, dy);
    if (len <= 0) continue;
    const float nx = -dy / len * l.width / 2, ny = dx / len * l.width / 2;
    quad(l.x0 + nx, l.y0 + ny, l.x1 + nx, l.y1 + ny, l.x1 - nx, l.y1 - ny, l.x0 - nx, l.y0 - ny,
         l.colour, 1);
  }
  m.DrawFlat(tri, GL_TRIANGLES, pixels);
  m.DrawTexts(s.texts, pixels);
  gl.Disable(GL_BLEND);
  if (m.msaa_fbo) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, m.msaa_fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, m.fbo);
    gl.BlitFramebuffer(0, 0, wi, hi, 0, 0, wi, hi, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, wi, hi, GL_RGBA, GL_UNSIGNED_BYTE, m.image.rgba.data());
  return m.image;
}

}  // namespace qocsim::render
