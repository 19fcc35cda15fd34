#include "render/mesh.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/error.h"

namespace alvinn::render {
namespace {

std::filesystem::path temp_dir() {
  auto dir = std::filesystem::path(ALVINN_BINARY_DIR) / "tests_tmp" / "render_mesh";
  std::filesystem::create_directories(dir);
  return dir;
}

void expect_error_naming(const std::string& path, const std::string& fragment) {
  try {
    load_mesh(path);
    FAIL() << path << " loaded";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

TEST(Mesh, BuiltinCarFillsTheUnitBox) {
  const Mesh& car = builtin_car_mesh();
  EXPECT_EQ(car.source, "builtin:car");
  EXPECT_GT(car.triangle_count(), 50);
  EXPECT_EQ(car.vertices.size(), 3u * car.normals.size());
  float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
  for (const auto& v : car.vertices) {
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
  }
  EXPECT_NEAR(lo[0], -0.5f, 1e-5);
  EXPECT_NEAR(hi[0], 0.5f, 1e-5);
  EXPECT_NEAR(lo[1], -0.5f, 1e-5);
  EXPECT_NEAR(hi[1], 0.5f, 1e-5);
  EXPECT_NEAR(lo[2], 0.0f, 1e-5);
  EXPECT_NEAR(hi[2], 1.0f, 1e-5);
  for (const auto& n : car.normals) {
    EXPECT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0f, 1e-4);
  }
}

TEST(Mesh, ShippedObjFileMatchesTheCompiledInCar) {
  const std::string path = std::string(ALVINN_SOURCE_DIR) + "/render/data/car.obj";
  const Mesh from_file = load_mesh(path);
  EXPECT_EQ(from_file.triangle_count(), builtin_car_mesh().triangle_count());
  EXPECT_EQ(from_file.vertices, builtin_car_mesh().vertices);
}

TEST(Mesh, MissingFileErrorNamesTheFile) {
  expect_error_naming((temp_dir() / "no_such_car.obj").string(), "not found");
}

TEST(Mesh, CorruptFileErrorNamesTheFile) {
  const auto path = (temp_dir() / "corrupt.obj").string();
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 1 0 0\nf 1 2 7\nthis is not obj\n";
  }
  expect_error_naming(path, "");
}

TEST(Mesh, BinaryGarbageErrorNamesTheFile) {
  const auto path = (temp_dir() / "garbage.glb").string();
  {
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 256; ++i) out.put(static_cast<char>((i * 37) & 0xff));
  }
  expect_error_naming(path, "cannot read mesh");
}

TEST(Mesh, FlatMeshIsRejected) {
  const auto path = (temp_dir() / "flat.obj").string();
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  expect_error_naming(path, "flat");
}

TEST(Mesh, YUpUserMeshIsTurnedZUp) {
  // A y-up box twice as tall (y) as it is long (z): after conversion z is up.
  const auto path = (temp_dir() / "tall.obj").string();
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 1 0 0\nv 0 2 0\nv 0 0 3\nf 1 2 3\nf 1 3 4\nf 1 2 4\n";
  }
  const Mesh m = load_mesh(path, MeshAxes::kZForwardYUp);
  EXPECT_EQ(m.triangle_count(), 3);
  // The y-up apex (0, 2, 0) becomes the top (z = 1) of the unit box.
  bool has_top = false;
  for (const auto& v : m.vertices) has_top |= std::abs(v[2] - 1.0f) < 1e-6f;
  EXPECT_TRUE(has_top);
}

}  // namespace
}  // namespace alvinn::render
