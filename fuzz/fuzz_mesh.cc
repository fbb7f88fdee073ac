// The mesh import path (assimp behind a confined IO system): the first byte picks the format.
#include "fuzz/fuzz_input.h"
#include "render/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* kNames[] = {"agv.obj", "agv.gltf", "agv.stl"};
  const std::string path = qocsim::fuzz::WriteInput(
      kNames[data[0] % 3], std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  (void)qocsim::render::LoadMesh(path, 0.89, 0.58, 0.35);
  return 0;
}
