#include "render/mesh.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace qocsim::render {
namespace {

namespace fs = std::filesystem;

// Assimp's file access, confined to regular files inside the mesh's directory: an OBJ's mtllib or
// a glTF buffer uri cannot name /etc/passwd, a FIFO or a device.
class ConfinedIOSystem : public Assimp::DefaultIOSystem {
 public:
  explicit ConfinedIOSystem(const fs::path& root) : root_(fs::weakly_canonical(root)) {}
  bool Exists(const char* file) const override {
    return Allowed(file) && DefaultIOSystem::Exists(file);
  }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    if (!Allowed(file) || std::string(mode).find_first_of("wa+") != std::string::npos) {
      return nullptr;
    }
    return DefaultIOSystem::Open(file, mode);
  }

 private:
  bool Allowed(const char* file) const {
    std::error_code ec;
    const fs::path p = fs::weakly_canonical(fs::path(file), ec);  // symlinks resolved
    if (ec) return false;
    const auto [r, q] = std::mismatch(root_.begin(), root_.end(), p.begin(), p.end());
    return r == root_.end() && fs::is_regular_file(p, ec);
  }
  fs::path root_;
};

// glTF declares its buffers' and accessors' sizes, and assimp allocates what they declare before
// reading a byte: a 540-byte file asking for a 3 GB buffer is refused here, before assimp.
core::Status CheckGltfSizes(const std::string& path, const std::string& ext) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  if (ext == ".glb") {  // 12-byte header, then the JSON chunk: length, type "JSON", data
    if (text.size() < 20) return core::Ok{};  // assimp reports it
    std::uint32_t length = 0;
    std::memcpy(&length, text.data() + 12, 4);
    text = text.substr(20, std::min<std::size_t>(length, text.size() - 20));
  }
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return core::Ok{};  // assimp reports it
  auto declared = [&](const char* array, const char* key, double limit) -> core::Status {
    if (!j.contains(array) || !j[array].is_array()) return core::Ok{};
    for (const auto& item : j[array]) {
      if (!item.is_object() || !item.contains(key)) continue;
      const auto& v = item[key];
      if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() <= limit)) {
        return core::BadInput(fmt::format("a glTF {} declares {} {}, over the limit of {}", array,
                                          key, v.dump(), limit),
                              core::AtFile(path));
      }
    }
    return core::Ok{};
  };
  QOCSIM_TRY(declared("buffers", "byteLength", static_cast<double>(kMaxMeshFileBytes)));
  QOCSIM_TRY(declared("bufferViews", "byteLength", static_cast<double>(kMaxMeshFileBytes)));
  return declared("accessors", "count", 3.0 * static_cast<double>(kMaxMeshVertices));
}

}  // namespace

core::Result<Mesh> LoadMesh(const std::string& path, double length, double width, double height) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return core::BadInput("no such mesh file", core::AtFile(path));
  const auto size = fs::file_size(path, ec);
  if (ec) return core::BadInput("cannot read the mesh file", core::AtFile(path));
  if (static_cast<long>(size) > kMaxMeshFileBytes) {
    return core::BadInput(fmt::format("mesh file of {} bytes is over the {} MiB limit", size,
                                      kMaxMeshFileBytes / (1024 * 1024)),
                          core::AtFile(path));
  }
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".obj" && ext != ".gltf" && ext != ".glb" && ext != ".stl") {
    return core::BadInput(fmt::format("'{}' meshes are not accepted (OBJ, glTF, STL only)", ext),
                          core::AtFile(path));
  }
  if (ext == ".gltf" || ext == ".glb") QOCSIM_TRY(CheckGltfSizes(path, ext));
  Assimp::Importer importer;
  importer.SetIOHandler(new ConfinedIOSystem(fs::absolute(path).parent_path()));  // owned by it
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_GenSmoothNormals | aiProcess_JoinIdenticalVertices |
                aiProcess_PreTransformVertices | aiProcess_ValidateDataStructure);
  if (!scene || !scene->HasMeshes() || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    return core::BadInput(fmt::format("corrupt or empty mesh: {}", importer.GetErrorString()),
                          core::AtFile(path));
  }
  Mesh out;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  long vertices = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) vertices += scene->mMeshes[m]->mNumVertices;
  if (vertices > kMaxMeshVertices) {
    return core::BadInput(
        fmt::format("{} vertices, over the limit of {}", vertices, kMaxMeshVertices),
        core::AtFile(path));
  }
  // glTF is Y-up: turn it to Z-up; OBJ and STL load as written (Z-up expected).
  const bool y_up = ext == ".gltf" || ext == ".glb";
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const unsigned base = static_cast<unsigned>(out.vertices.size() / 6);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      aiVector3D p = mesh->mVertices[v];
      aiVector3D n = mesh->HasNormals() ? mesh->mNormals[v] : aiVector3D(0, 0, 1);
      if (y_up) p = {p.x, -p.z, p.y}, n = {n.x, -n.z, n.y};
      const float xyz[6] = {p.x, p.y, p.z, n.x, n.y, n.z};
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        return core::BadInput(
            fmt::format("vertex {} of mesh {} is not finite ({}, {}, {})", v, m, p.x, p.y, p.z),
            core::AtFile(path));
      }
      for (int c = 0; c < 3; ++c)
        lo[c] = std::min(lo[c], double(xyz[c])), hi[c] = std::max(hi[c], double(xyz[c]));
      out.vertices.insert(out.vertices.end(), xyz, xyz + 6);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      if (mesh->mFaces[f].mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) out.indices.push_back(base + mesh->mFaces[f].mIndices[k]);
    }
  }
  if (out.indices.empty()) return core::BadInput("the mesh has no triangles", core::AtFile(path));
  const double scale[3] = {length / std::max(hi[0] - lo[0], 1e-9),
                           width / std::max(hi[1] - lo[1], 1e-9),
                           height / std::max(hi[2] - lo[2], 1e-9)};
  for (std::size_t v = 0; v < out.vertices.size(); v += 6) {
    out.vertices[v] = static_cast<float>((out.vertices[v] - (lo[0] + hi[0]) / 2) * scale[0]);
    out.vertices[v + 1] =
        static_cast<float>((out.vertices[v + 1] - (lo[1] + hi[1]) / 2) * scale[1]);
    out.vertices[v + 2] = static_cast<float>((out.vertices[v + 2] - lo[2]) * scale[2]);
  }
  return out;
}

Mesh BoxMesh(double length, double width, double height) {
  Mesh m;
  const float l = static_cast<float>(length / 2), w = static_cast<float>(width / 2),
              h = static_cast<float>(height);
  struct Face {
    float n[3];
    float v[4][3];
  };
  const Face faces[] = {
      {{0, 0, 1}, {{-l, -w, h}, {l, -w, h}, {l, w, h}, {-l, w, h}}},
      {{0, 0, -1}, {{-l, w, 0}, {l, w, 0}, {l, -w, 0}, {-l, -w, 0}}},
      {{1, 0, 0}, {{l, -w, 0}, {l, w, 0}, {l, w, h}, {l, -w, h}}},
      {{-1, 0, 0}, {{-l, w, 0}, {-l, -w, 0}, {-l, -w, h}, {-l, w, h}}},
      {{0, 1, 0}, {{l, w, 0}, {-l, w, 0}, {-l, w, h}, {l, w, h}}},
      {{0, -1, 0}, {{-l, -w, 0}, {l, -w, 0}, {l, -w, h}, {-l, -w, h}}},
  };
  for (const Face& f : faces) {
    const unsigned base = static_cast<unsigned>(m.vertices.size() / 6);
    for (const auto& v : f.v)
      m.vertices.insert(m.vertices.end(), {v[0], v[1], v[2], f.n[0], f.n[1], f.n[2]});
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

Mesh CylinderMesh(CylinderAxis axis, int segments) {
  Mesh m;
  // Built along z (radius r, z in [z0, z1]), then mapped to the axis: (x, y, z) -> (x, z, -y) is
  // a rotation taking z to y.
  const bool along_y = axis == CylinderAxis::kY;
  const float r = along_y ? 1.0f : 0.5f, z0 = along_y ? -0.5f : 0.0f, z1 = along_y ? 0.5f : 1.0f;
  auto add = [&](float x, float y, float z, float nx, float ny, float nz) {
    if (along_y) {
      m.vertices.insert(m.vertices.end(), {x, z, -y, nx, nz, -ny});
    } else {
      m.vertices.insert(m.vertices.end(), {x, y, z, nx, ny, nz});
    }
    return static_cast<unsigned>(m.vertices.size() / 6 - 1);
  };
  for (int k = 0; k < segments; ++k) {
    const float a0 = 2 * static_cast<float>(M_PI) * k / segments,
                a1 = 2 * static_cast<float>(M_PI) * (k + 1) / segments;
    const float c0 = std::cos(a0), s0 = std::sin(a0), c1 = std::cos(a1), s1 = std::sin(a1);
    // Side quad, outward normals.
    const unsigned a = add(r * c0, r * s0, z0, c0, s0, 0), b = add(r * c1, r * s1, z0, c1, s1, 0),
                   c = add(r * c1, r * s1, z1, c1, s1, 0), d = add(r * c0, r * s0, z1, c0, s0, 0);
    m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    // Caps.
    const unsigned t0 = add(0, 0, z1, 0, 0, 1), t1 = add(r * c0, r * s0, z1, 0, 0, 1),
                   t2 = add(r * c1, r * s1, z1, 0, 0, 1);
    m.indices.insert(m.indices.end(), {t0, t1, t2});
    const unsigned b0 = add(0, 0, z0, 0, 0, -1), b1 = add(r * c1, r * s1, z0, 0, 0, -1),
                   b2 = add(r * c0, r * s0, z0, 0, 0, -1);
    m.indices.insert(m.indices.end(), {b0, b1, b2});
  }
  return m;
}

}  // namespace qocsim::render
