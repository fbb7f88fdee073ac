#include "render/gl_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace qocsim::render {
namespace {

constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 pose;     // x, y, yaw
layout(location = 3) in vec3 colour;
uniform mat4 view_proj;
out vec3 v_colour;
out vec3 v_normal;
void main() {
  float c = cos(pose.z), s = sin(pose.z);
  vec3 p = vec3(c * pos.x - s * pos.y + pose.x, s * pos.x + c * pos.y + pose.y, pos.z);
  v_normal = vec3(c * normal.x - s * normal.y, s * normal.x + c * normal.y, normal.z);
  v_colour = colour;
  gl_Position = view_proj * vec4(p, 1.0);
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

GLuint Compile(GLenum type, const char* src, std::string& log) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buf[2048];
    glGetShaderInfoLog(s, sizeof buf, nullptr, buf);
    log += buf;
  }
  return s;
}

GLuint Program(const char* vs, const char* fs, std::string& log) {
  GLuint p = glCreateProgram();
  GLuint a = Compile(GL_VERTEX_SHADER, vs, log), b = Compile(GL_FRAGMENT_SHADER, fs, log);
  glAttachShader(p, a);
  glAttachShader(p, b);
  glLinkProgram(p);
  glDeleteShader(a);
  glDeleteShader(b);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) log += "link failed";
  return p;
}

Eigen::Matrix4f LookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                       const Eigen::Vector3f& up) {
  const Eigen::Vector3f f = (target - eye).normalized();
  const Eigen::Vector3f s = f.cross(up).normalized();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4f Perspective(float fovy, float aspect, float near, float far) {
  const float t = 1.0f / std::tan(fovy / 2);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2 * far * near / (near - far);
  m(3, 2) = -1;
  return m;
}

Eigen::Matrix4f Ortho(float l, float r, float b, float t, float n, float f) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m(0, 0) = 2 / (r - l);
  m(1, 1) = 2 / (t - b);
  m(2, 2) = -2 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

struct FlatVertex {
  float x, y, z, r, g, b, a;
};

}  // namespace

struct Renderer::Impl {
  RendererConfig config;
  OSMesaContext ctx = nullptr;
  std::vector<std::uint8_t> buffer;
  Image image;
  GLuint mesh_program = 0, flat_program = 0;
  GLuint mesh_vao = 0, mesh_vbo = 0, mesh_ebo = 0, instance_vbo = 0;
  GLuint flat_vao = 0, flat_vbo = 0;
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0;
  GLsizei mesh_indices = 0;

  void DrawFlat(const std::vector<FlatVertex>& v, GLenum mode, const Eigen::Matrix4f& vp) {
    if (v.empty()) return;
    glUseProgram(flat_program);
    glUniformMatrix4fv(glGetUniformLocation(flat_program, "view_proj"), 1, GL_FALSE, vp.data());
    glBindVertexArray(flat_vao);
    glBindBuffer(GL_ARRAY_BUFFER, flat_vbo);
    glBufferData(GL_ARRAY_BUFFER, v.size() * sizeof(FlatVertex), v.data(), GL_STREAM_DRAW);
    glDrawArrays(mode, 0, static_cast<GLsizei>(v.size()));
  }
};

core::Result<std::unique_ptr<Renderer>> Renderer::Create(const RendererConfig& config,
                                                         const Mesh& mesh) {
  if (config.width < 16 || config.height < 16 || config.width > 7680 || config.height > 4320) {
    return core::BadInput(
        fmt::format("{}x{} is outside 16x16..7680x4320", config.width, config.height), "size");
  }
  if (config.msaa_samples != 1 && config.msaa_samples != 2 && config.msaa_samples != 4 &&
      config.msaa_samples != 8) {
    return core::BadInput("must be 1, 2, 4 or 8", "msaa");
  }
  std::unique_ptr<Renderer> r(new Renderer());
  r->impl_ = std::make_unique<Impl>();
  Impl& m = *r->impl_;
  m.config = config;
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  m.ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!m.ctx)
    return core::RuntimeFailure("OSMesa could not create a GL 3.3 core context", "render");
  m.buffer.resize(static_cast<std::size_t>(config.width) * config.height * 4);
  if (!OSMesaMakeCurrent(m.ctx, m.buffer.data(), GL_UNSIGNED_BYTE, config.width, config.height)) {
    return core::RuntimeFailure("OSMesaMakeCurrent failed", "render");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 at the top
  std::string log;
  m.mesh_program = Program(kMeshVs, kMeshFs, log);
  m.flat_program = Program(kFlatVs, kFlatFs, log);
  if (!log.empty()) return core::RuntimeFailure("shader: " + log, "render");
  // The AGV mesh, instanced: per-instance pose and colour.
  glGenVertexArrays(1, &m.mesh_vao);
  glBindVertexArray(m.mesh_vao);
  glGenBuffers(1, &m.mesh_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.mesh_vbo);
  glBufferData(GL_ARRAY_BUFFER, mesh.vertices.size() * sizeof(float), mesh.vertices.data(),
               GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(1);
  glGenBuffers(1, &m.mesh_ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.mesh_ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, mesh.indices.size() * sizeof(unsigned), mesh.indices.data(),
               GL_STATIC_DRAW);
  m.mesh_indices = static_cast<GLsizei>(mesh.indices.size());
  glGenBuffers(1, &m.instance_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.instance_vbo);
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(2);
  glVertexAttribDivisor(2, 1);
  glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(3);
  glVertexAttribDivisor(3, 1);
  // Lines and overlays.
  glGenVertexArrays(1, &m.flat_vao);
  glBindVertexArray(m.flat_vao);
  glGenBuffers(1, &m.flat_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.flat_vbo);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(FlatVertex), nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(FlatVertex),
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(1);
  if (config.msaa_samples > 1) {
    glGenFramebuffers(1, &m.msaa_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo);
    glGenRenderbuffers(1, &m.msaa_colour);
    glBindRenderbuffer(GL_RENDERBUFFER, m.msaa_colour);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, config.msaa_samples, GL_RGBA8, config.width,
                                     config.height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.msaa_colour);
    glGenRenderbuffers(1, &m.msaa_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, m.msaa_depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, config.msaa_samples, GL_DEPTH_COMPONENT24,
                                     config.width, config.height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.msaa_depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      return core::RuntimeFailure("multisampled framebuffer incomplete", "render");
    }
  }
  m.image.width = config.width;
  m.image.height = config.height;
  return r;
}

Renderer::~Renderer() {
  if (impl_ && impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

const Image& Renderer::Draw(const RenderScene& s) {
  Impl& m = *impl_;
  const float w = static_cast<float>(m.config.width), h = static_cast<float>(m.config.height);
  OSMesaMakeCurrent(m.ctx, m.buffer.data(), GL_UNSIGNED_BYTE, m.config.width, m.config.height);
  glBindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo);
  glViewport(0, 0, m.config.width, m.config.height);
  glClearColor(0.93f, 0.94f, 0.96f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  // Camera.
  const float cx = static_cast<float>(s.centre.x), cy = static_cast<float>(s.centre.y);
  const float e = static_cast<float>(std::max(s.extent, 1.0));
  Eigen::Matrix4f vp;
  if (s.camera == CameraPreset::kTop) {
    vp = Ortho(cx - e * w / h, cx + e * w / h, cy - e, cy + e, -50, 50) *
         LookAt({cx, cy, 10}, {cx, cy, 0}, {0, 1, 0});
  } else {
    const float d = s.camera == CameraPreset::kFollow ? 0.9f * e : 1.6f * e;
    vp = Perspective(0.8f, w / h, 0.1f, 20 * e) *
         LookAt({cx - 0.2f * d, cy - d, 0.9f * d}, {cx, cy, 0}, {0, 0, 1});
  }
  // Floor grid and the meeting point. The grid step is 1 m, or the power of ten that keeps it
  // under 100 lines per axis on a large scene (a 1 km scene: 10 m lines), every 5th darker.
  std::vector<FlatVertex> lines;
  const float step = std::pow(10.0f, std::max(0.0f, std::ceil(std::log10(4 * e / 100))));
  const int half = static_cast<int>(std::ceil(2 * e / step));
  const float ox = std::round(cx / step) * step, oy = std::round(cy / step) * step;
  auto shade = [step](float g) {  // darker on world multiples of 5 steps
    return std::lround(g / step) % 5 == 0 ? 0.55f : 0.78f;
  };
  for (int k = -half; k <= half; ++k) {
    const float gx = ox + k * step, gy = oy + k * step, reach = half * step;
    const float ax = shade(gx), ay = shade(gy);
    lines.push_back({gx, cy - reach, 0, ax, ax, ax, 1});
    lines.push_back({gx, cy + reach, 0, ax, ax, ax, 1});
    lines.push_back({cx - reach, gy, 0, ay, ay, ay, 1});
    lines.push_back({cx + reach, gy, 0, ay, ay, ay, 1});
  }
  const float mx = static_cast<float>(s.meeting_point.x),
              my = static_cast<float>(s.meeting_point.y);
  for (int k = 0; k < 32; ++k) {  // a red ring of 0.6 m
    const float a0 = 2 * static_cast<float>(M_PI) * k / 32,
                a1 = 2 * static_cast<float>(M_PI) * (k + 1) / 32;
    lines.push_back(
        {mx + 0.6f * std::cos(a0), my + 0.6f * std::sin(a0), 0.01f, 0.85f, 0.1f, 0.1f, 1});
    lines.push_back(
        {mx + 0.6f * std::cos(a1), my + 0.6f * std::sin(a1), 0.01f, 0.85f, 0.1f, 0.1f, 1});
  }
  for (const auto& trail : s.trails) {
    for (std::size_t k = 1; k < trail.size(); ++k) {
      lines.push_back({static_cast<float>(trail[k - 1].x), static_cast<float>(trail[k - 1].y),
                       0.02f, 0.3f, 0.4f, 0.6f, 1});
      lines.push_back({static_cast<float>(trail[k].x), static_cast<float>(trail[k].y), 0.02f, 0.3f,
                       0.4f, 0.6f, 1});
    }
  }
  m.DrawFlat(lines, GL_LINES, vp);
  // AGVs, one instanced draw.
  std::vector<float> inst;
  inst.reserve(s.agvs.size() * 6);
  for (const AgvInstance& a : s.agvs) {
    Rgb c = a.colour;
    if (a.flash) c = {1.0f, 1.0f, 0.2f};
    inst.insert(inst.end(), {static_cast<float>(a.x), static_cast<float>(a.y),
                             static_cast<float>(a.yaw), c.r, c.g, c.b});
  }
  glUseProgram(m.mesh_program);
  glUniformMatrix4fv(glGetUniformLocation(m.mesh_program, "view_proj"), 1, GL_FALSE, vp.data());
  glBindVertexArray(m.mesh_vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.instance_vbo);
  glBufferData(GL_ARRAY_BUFFER, inst.size() * sizeof(float), inst.data(), GL_STREAM_DRAW);
  glDrawElementsInstanced(GL_TRIANGLES, m.mesh_indices, GL_UNSIGNED_INT, nullptr,
                          static_cast<GLsizei>(s.agvs.size()));
  // Overlays in normalised device coordinates, on top.
  glDisable(GL_DEPTH_TEST);
  const Eigen::Matrix4f id = Eigen::Matrix4f::Identity();
  std::vector<FlatVertex> tri, ov;
  auto quad = [&](float x0, float y0, float x1, float y1, Rgb c, float alpha) {
    const FlatVertex a{x0, y0, 0, c.r, c.g, c.b, alpha}, b{x1, y0, 0, c.r, c.g, c.b, alpha},
        cc{x1, y1, 0, c.r, c.g, c.b, alpha}, d{x0, y1, 0, c.r, c.g, c.b, alpha};
    tri.insert(tri.end(), {a, b, cc, a, cc, d});
  };
  // Disagreement curve panel, bottom left.
  const float px0 = -0.97f, px1 = -0.42f, py0 = -0.97f, py1 = -0.57f;
  quad(px0, py0, px1, py1, {1, 1, 1}, 1.0f);
  if (!s.slot_pattern.empty()) {  // slot timeline, bottom right
    const float tx0 = -0.35f, tx1 = 0.97f, ty0 = -0.97f, ty1 = -0.90f;
    const float slot_w = (tx1 - tx0) / static_cast<float>(s.slot_pattern.size());
    for (std::size_t j = 0; j < s.slot_pattern.size(); ++j) {
      const char t = s.slot_pattern[j];
      Rgb c = t == 'U'   ? Rgb{0.2f, 0.45f, 0.8f}
              : t == 'D' ? Rgb{0.95f, 0.55f, 0.15f}
                         : Rgb{0.6f, 0.6f, 0.6f};
      if (static_cast<int>(j) == s.current_slot) c = {0.1f, 0.75f, 0.2f};
      quad(tx0 + j * slot_w + 0.002f, ty0, tx0 + (j + 1) * slot_w - 0.002f, ty1, c, 1.0f);
    }
  }
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  m.DrawFlat(tri, GL_TRIANGLES, id);
  for (std::size_t k = 1; k < s.curve_t.size(); ++k) {
    auto pt = [&](std::size_t i) {
      const float x =
          px0 + 0.02f + (px1 - px0 - 0.04f) * static_cast<float>(s.curve_t[i] / s.curve_t_max);
      const float y = py0 + 0.02f +
                      (py1 - py0 - 0.04f) *
                          static_cast<float>(std::min(1.0, s.curve_value[i] / s.curve_value_max));
      return FlatVertex{x, y, 0, 0.12f, 0.47f, 0.71f, 1};
    };
    ov.push_back(pt(k - 1));
    ov.push_back(pt(k));
  }
  const FlatVertex frame[] = {{px0, py0, 0, 0.2f, 0.2f, 0.2f, 1},
                              {px1, py0, 0, 0.2f, 0.2f, 0.2f, 1},
                              {px1, py1, 0, 0.2f, 0.2f, 0.2f, 1},
                              {px0, py1, 0, 0.2f, 0.2f, 0.2f, 1}};
  for (int k = 0; k < 4; ++k) ov.push_back(frame[k]), ov.push_back(frame[(k + 1) % 4]);
  m.DrawFlat(ov, GL_LINES, id);
  glDisable(GL_BLEND);
  if (m.msaa_fbo) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, m.config.width, m.config.height, 0, 0, m.config.width, m.config.height,
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glFinish();
  // OSMesa's buffer is bottom-up in GL terms; with Y_UP = 0 row 0 is the top.
  m.image.rgba = m.buffer;
  return m.image;
}

}  // namespace qocsim::render
