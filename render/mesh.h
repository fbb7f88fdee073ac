#pragma once
// AGV meshes from files (assimp): OBJ, glTF and STL only, with size limits, every file treated
// as untrusted input. Meshes are re-centred on their footprint and scaled to the physics body.
#include <string>
#include <vector>

#include "core/result.h"

namespace qocsim::render {

struct Mesh {
  std::vector<float> vertices;  // x y z nx ny nz per vertex, metres, z up, +x forward
  std::vector<unsigned> indices;
};

inline constexpr long kMaxMeshFileBytes = 32L * 1024 * 1024;
inline constexpr long kMaxMeshVertices = 2'000'000;

// Loads and fits the mesh to length x width x height (its bounding box, footprint centred on
// the origin, resting on z = 0).
core::Result<Mesh> LoadMesh(const std::string& path, double length, double width, double height);

// A box with bevelled top, when no mesh file is wanted.
Mesh BoxMesh(double length, double width, double height);

// A closed cylinder of `segments` sides: along y, radius 1, y in [-0.5, 0.5] (a wheel), or along
// z, radius 0.5, z in [0, 1] (a disc on the floor).
enum class CylinderAxis { kY, kZ };
Mesh CylinderMesh(CylinderAxis axis, int segments = 24);

}  // namespace qocsim::render
