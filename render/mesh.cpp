#include "render/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <limits>

#include "common/error.h"

namespace alvinn::render {

namespace detail {
extern const char* const kBuiltinCarObj;  // generated from render/data/car.obj
}

namespace {

constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                  aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;

// Collects the triangles of an imported scene (already pre-transformed into one frame),
// converts them into our axes and normalises them to the unit box.
Mesh to_unit_mesh(const aiScene* scene, const std::string& source, MeshAxes axes) {
  Mesh mesh;
  mesh.source = source;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (unsigned k = 0; k < 3; ++k) {
        const aiVector3D& p = am->mVertices[face.mIndices[k]];
        if (axes == MeshAxes::kXForwardZUp) {
          mesh.vertices.push_back({p.x, p.y, p.z});
        } else {  // +z forward, +x left, +y up
          mesh.vertices.push_back({p.z, p.x, p.y});
        }
      }
    }
  }
  if (mesh.vertices.empty()) throw Error(source, "mesh holds no triangles");

  std::array<float, 3> lo, hi;
  lo.fill(std::numeric_limits<float>::max());
  hi.fill(std::numeric_limits<float>::lowest());
  for (const auto& v : mesh.vertices) {
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(v[a])) throw Error(source, "mesh has a non-finite vertex");
      lo[a] = std::min(lo[a], v[a]);
      hi[a] = std::max(hi[a], v[a]);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!(hi[a] - lo[a] > 1e-6f)) throw Error(source, "mesh is flat along one axis");
  }
  for (auto& v : mesh.vertices) {
    v[0] = (v[0] - lo[0]) / (hi[0] - lo[0]) - 0.5f;
    v[1] = (v[1] - lo[1]) / (hi[1] - lo[1]) - 0.5f;
    v[2] = (v[2] - lo[2]) / (hi[2] - lo[2]);
  }
  // Flat normals from the normalised triangles, turned to point away from the box centre
  // (0, 0, 0.5), so the winding of a user's file does not matter for vehicle-like shapes.
  const std::size_t n = mesh.vertices.size() / 3;
  mesh.normals.reserve(n);
  for (std::size_t t = 0; t < n; ++t) {
    const auto& a = mesh.vertices[3 * t];
    const auto& b = mesh.vertices[3 * t + 1];
    const auto& c = mesh.vertices[3 * t + 2];
    const float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const float w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    float nx = u[1] * w[2] - u[2] * w[1], ny = u[2] * w[0] - u[0] * w[2],
          nz = u[0] * w[1] - u[1] * w[0];
    const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (len > 0) {
      nx /= len, ny /= len, nz /= len;
    } else {
      nx = 0, ny = 0, nz = 1;
    }
    const float cx = (a[0] + b[0] + c[0]) / 3, cy = (a[1] + b[1] + c[1]) / 3,
                cz = (a[2] + b[2] + c[2]) / 3 - 0.5f;
    if (nx * cx + ny * cy + nz * cz < 0) nx = -nx, ny = -ny, nz = -nz;
    mesh.normals.push_back({nx, ny, nz});
  }
  return mesh;
}

}  // namespace

Mesh load_mesh(const std::string& path, MeshAxes axes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path, "mesh file not found");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, kImportFlags);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode) {
    throw Error(path, std::string("cannot read mesh: ") + importer.GetErrorString());
  }
  return to_unit_mesh(scene, path, axes);
}

const std::string& builtin_car_obj() {
  static const std::string text(detail::kBuiltinCarObj);
  return text;
}

const Mesh& builtin_car_mesh() {
  static const Mesh mesh = [] {
    Assimp::Importer importer;
    const std::string& text = builtin_car_obj();
    const aiScene* scene =
        importer.ReadFileFromMemory(text.data(), text.size(), kImportFlags, "obj");
    if (!scene || !scene->mRootNode) {
      throw Error("builtin:car", std::string("cannot parse: ") + importer.GetErrorString());
    }
    return to_unit_mesh(scene, "builtin:car", MeshAxes::kXForwardZUp);
  }();
  return mesh;
}

}  // namespace alvinn::render
