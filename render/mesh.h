#pragma once
// Vehicle meshes: triangle soups in the vehicle frame (x forward, y left, z up), normalised
// to the unit box so that a VehicleInstance scales them to its length, width and height.
// Files are read with assimp (OBJ, glTF, 3DS, MS3D, ... whatever it imports).

#include <array>
#include <string>
#include <vector>

namespace alvinn::render {

// A triangle soup normalised to x, y in [-0.5, 0.5] and z in [0, 1] (the unit box with its
// floor at z = 0); 3 vertices per triangle with one flat normal per triangle.
struct Mesh {
  std::string source;                          // file it came from, or "builtin:car"
  std::vector<std::array<float, 3>> vertices;  // 3 per triangle, unit box
  std::vector<std::array<float, 3>> normals;   // 1 per triangle, unit length
  int triangle_count() const { return static_cast<int>(normals.size()); }
};

// Axis convention of a mesh file. Ours is x forward, z up; many models are y up.
enum class MeshAxes {
  kXForwardZUp,  // our own vehicle frame (the built-in car)
  kZForwardYUp,  // glTF-style: +z forward, +y up, +x left
};

// Loads every mesh of `path` with assimp, flattens the node hierarchy and normalises it
// to the unit box. Throws alvinn::Error naming the file when it is missing, unreadable,
// corrupt or holds no triangles.
Mesh load_mesh(const std::string& path, MeshAxes axes = MeshAxes::kXForwardZUp);

// The low-poly car shipped with alvinn (render/data/car.obj, compiled into the library so
// it works from any working directory). Parsed by assimp on first use.
const Mesh& builtin_car_mesh();

// The text of render/data/car.obj as compiled into the library.
const std::string& builtin_car_obj();

}  // namespace alvinn::render
