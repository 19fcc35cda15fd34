#include "render/rasteriser.h"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace alvinn::render {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
// Beyond this distance a car covers a few pixels of the supersampled image: draw a box.
constexpr double kBoxLod_m = 30.0;

// The unit box (x, y in [-0.5, 0.5], z in [0, 1]) without its floor, outward normals.
Mesh unit_box() {
  Mesh m;
  m.source = "builtin:box";
  const float lo = -0.5f, hi = 0.5f;
  auto quad = [&](std::array<float, 3> a, std::array<float, 3> b, std::array<float, 3> c,
                  std::array<float, 3> d, std::array<float, 3> n) {
    m.vertices.insert(m.vertices.end(), {a, b, c, a, c, d});
    m.normals.insert(m.normals.end(), {n, n});
  };
  quad({lo, lo, 1}, {hi, lo, 1}, {hi, hi, 1}, {lo, hi, 1}, {0, 0, 1});
  quad({hi, lo, 0}, {hi, hi, 0}, {hi, hi, 1}, {hi, lo, 1}, {1, 0, 0});
  quad({lo, lo, 0}, {lo, hi, 0}, {lo, hi, 1}, {lo, lo, 1}, {-1, 0, 0});
  quad({lo, hi, 0}, {hi, hi, 0}, {hi, hi, 1}, {lo, hi, 1}, {0, 1, 0});
  quad({lo, lo, 0}, {hi, lo, 0}, {hi, lo, 1}, {lo, lo, 1}, {0, -1, 0});
  return m;
}

void check_gl(const char* what) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    throw Error("OpenGL", std::string(what) + " failed with GL error " + std::to_string(e));
  }
}

// Squared distance from p to the axis-aligned box [lo, hi].
double box_distance2(const Point2& p, const Point2& lo, const Point2& hi) {
  const double dx = std::max({lo.x - p.x, 0.0, p.x - hi.x});
  const double dy = std::max({lo.y - p.y, 0.0, p.y - hi.y});
  return dx * dx + dy * dy;
}

}  // namespace

Rasteriser::Rasteriser(int width_px, int height_px)
    : context_(width_px, height_px), far_box_(unit_box()) {}

// The display lists die with the context, which is a member.
Rasteriser::~Rasteriser() = default;

void Rasteriser::release_lists() {
  context_.make_current();
  if (ground_lists_)
    glDeleteLists(ground_lists_, static_cast<GLsizei>(ground_.tiles.size()) * kLayerCount);
  if (grass_list_) glDeleteLists(grass_list_, 1);
  ground_lists_ = grass_list_ = 0;
}

void Rasteriser::set_scene(const Scene& scene, const Appearance& appearance) {
  release_lists();
  ground_ = tessellate(scene, appearance);
  ground_triangles_ = 0;

  grass_list_ = glGenLists(1);
  glNewList(grass_list_, GL_COMPILE);
  glBegin(GL_TRIANGLES);
  glColor3f(ground_.grass[0], ground_.grass[1], ground_.grass[2]);
  const Point2 lo = ground_.grass_min, hi = ground_.grass_max;
  glVertex2d(lo.x, lo.y), glVertex2d(hi.x, lo.y), glVertex2d(hi.x, hi.y);
  glVertex2d(lo.x, lo.y), glVertex2d(hi.x, hi.y), glVertex2d(lo.x, hi.y);
  glEnd();
  glEndList();

  if (!ground_.tiles.empty()) {
    ground_lists_ = glGenLists(static_cast<GLsizei>(ground_.tiles.size()) * kLayerCount);
    for (std::size_t t = 0; t < ground_.tiles.size(); ++t) {
      for (int layer = 0; layer < kLayerCount; ++layer) {
        const auto& verts = ground_.tiles[t].layers[layer];
        glNewList(ground_lists_ + static_cast<GLuint>(t * kLayerCount + layer), GL_COMPILE);
        glBegin(GL_TRIANGLES);
        for (const auto& v : verts) {
          glColor3f(v.r, v.g, v.b);
          glVertex2f(v.x, v.y);
        }
        glEnd();
        glEndList();
        ground_triangles_ += static_cast<long>(verts.size() / 3);
      }
    }
  }

  meshes_ = scene.meshes;
  // Room for 64 cars of the largest mesh; grows (once) only if a frame needs more.
  std::size_t largest = 0;
  for (const auto& m : meshes_) largest = std::max(largest, m.vertices.size());
  car_xyz_.reserve(64 * 3 * largest);
  car_rgb_.reserve(64 * 3 * largest);

  // Fixed state shared by every draw: colours are computed on the CPU, no GL lighting.
  glDisable(GL_CULL_FACE);
  glDisable(GL_LIGHTING);
  glShadeModel(GL_FLAT);
  glDisable(GL_DITHER);
  glClearColor(ground_.sky[0], ground_.sky[1], ground_.sky[2], 1);
  glViewport(0, 0, context_.width(), context_.height());
  check_gl("uploading the scene");
}

void Rasteriser::draw_ground(const Point2& eye, const Point2& forward, double cos_half_wedge,
                             double range_m, bool cull) {
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_LIGHTING);
  glCallList(grass_list_);
  const double range2 = range_m * range_m;
  // Layer-major so markings of one tile are never painted over by the road of the next.
  for (int layer = 0; layer < kLayerCount; ++layer) {
    for (std::size_t t = 0; t < ground_.tiles.size(); ++t) {
      const GroundTile& tile = ground_.tiles[t];
      if (tile.layers[layer].empty()) continue;
      if (cull) {
        if (box_distance2(eye, tile.min, tile.max) > range2) continue;
        // Skip tiles whose corners all lie outside the horizontal view wedge; the wedge's
        // apex sits a few metres behind the eye so nearby ground is never lost.
        bool visible = box_distance2(eye, tile.min, tile.max) < 1.0;
        const Point2 apex{eye.x - 5 * forward.x, eye.y - 5 * forward.y};
        for (int c = 0; c < 4 && !visible; ++c) {
          const double px = (c & 1 ? tile.max.x : tile.min.x) - apex.x;
          const double py = (c & 2 ? tile.max.y : tile.min.y) - apex.y;
          const double len = std::hypot(px, py);
          if (len < 1e-6 || (px * forward.x + py * forward.y) / len > cos_half_wedge)
            visible = true;
        }
        // A large tile can straddle the wedge with all corners outside it: keep tiles
        // whose corners lie on both sides of the view axis and ahead of the apex.
        if (!visible) {
          int left = 0, right = 0, ahead = 0;
          for (int c = 0; c < 4; ++c) {
            const double px = (c & 1 ? tile.max.x : tile.min.x) - apex.x;
            const double py = (c & 2 ? tile.max.y : tile.min.y) - apex.y;
            const double side = forward.x * py - forward.y * px;
            (side > 0 ? left : right)++;
            if (px * forward.x + py * forward.y > 0) ahead++;
          }
          visible = left > 0 && right > 0 && ahead > 0;
        }
        if (!visible) continue;
      }
      glCallList(ground_lists_ + static_cast<GLuint>(t * kLayerCount + layer));
    }
  }
}

void Rasteriser::draw_vehicles(const Point2& eye, const Point2& forward, double cos_half_wedge,
                               double range_m, bool cull,
                               std::span<const VehicleInstance> vehicles) {
  if (vehicles.empty() || meshes_.empty()) return;
  car_xyz_.clear();
  car_rgb_.clear();
  const float lx = ground_.light_dir[0], ly = ground_.light_dir[1], lz = ground_.light_dir[2];
  const Point2 apex{eye.x - 5 * forward.x, eye.y - 5 * forward.y};
  for (const auto& v : vehicles) {
    bool far = false;
    if (cull) {
      const double dx = v.x - eye.x, dy = v.y - eye.y;
      if (dx * dx + dy * dy > range_m * range_m) continue;
      far = dx * dx + dy * dy > kBoxLod_m * kBoxLod_m;
      // Outside the horizontal view wedge by more than the car's half-diagonal: invisible.
      const double ax = v.x - apex.x, ay = v.y - apex.y;
      const double dist = std::hypot(ax, ay);
      const double radius = 0.5 * std::hypot(v.length_m, v.width_m);
      if (dist > radius) {
        const double cos_angle = (ax * forward.x + ay * forward.y) / dist;
        const double angle = std::acos(std::clamp(cos_angle, -1.0, 1.0));
        if (angle - std::asin(std::min(1.0, radius / dist)) > std::acos(cos_half_wedge)) continue;
      }
    }
    const Mesh& mesh =
        far ? far_box_
            : meshes_[v.mesh >= 0 && v.mesh < static_cast<int>(meshes_.size()) ? v.mesh : 0];
    const float c = static_cast<float>(std::cos(v.heading_rad));
    const float s = static_cast<float>(std::sin(v.heading_rad));
    const float L = static_cast<float>(v.length_m), W = static_cast<float>(v.width_m),
                H = static_cast<float>(v.height_m);
    const float px = static_cast<float>(v.x), py = static_cast<float>(v.y);
    for (int t = 0; t < mesh.triangle_count(); ++t) {
      // Normals transform with the inverse scale, then rotate.
      const auto& n = mesh.normals[t];
      const float sx = n[0] / L, sy = n[1] / W, sz = n[2] / H;
      const float inv = 1.0f / std::sqrt(sx * sx + sy * sy + sz * sz);
      const float wx = (c * sx - s * sy) * inv, wy = (s * sx + c * sy) * inv, wz = sz * inv;
      const float shade =
          ground_.ambient + ground_.diffuse * std::max(0.0f, wx * lx + wy * ly + wz * lz);
      const float r = std::min(1.0f, v.colour[0] * shade), g = std::min(1.0f, v.colour[1] * shade),
                  b = std::min(1.0f, v.colour[2] * shade);
      for (int k = 0; k < 3; ++k) {
        const auto& p = mesh.vertices[3 * t + k];
        const float x = p[0] * L, y = p[1] * W;
        car_xyz_.insert(car_xyz_.end(), {px + c * x - s * y, py + s * x + c * y, p[2] * H});
        car_rgb_.insert(car_rgb_.end(), {r, g, b});
      }
    }
  }
  if (car_xyz_.empty()) return;
  glEnable(GL_DEPTH_TEST);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, car_xyz_.data());
  glColorPointer(3, GL_FLOAT, 0, car_rgb_.data());
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(car_xyz_.size() / 3));
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
}

void Rasteriser::draw_perspective(const CameraPose& pose, const CameraConfig& config,
                                  std::span<const VehicleInstance> vehicles) {
  ALVINN_CHECK_MSG(grass_list_ != 0, "draw before set_scene");
  context_.make_current();
  const double aspect = static_cast<double>(context_.height()) / context_.width();
  const double tx = std::tan(0.5 * config.hfov_deg / kDeg);
  const double ty = tx * aspect;
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glFrustum(-config.near_m * tx, config.near_m * tx, -config.near_m * ty, config.near_m * ty,
            config.near_m, config.far_m);

  // View matrix: rows are the camera's right, up and backward axes in world coordinates.
  const double ch = std::cos(pose.heading_rad), sh = std::sin(pose.heading_rad);
  const double cp = std::cos(pose.pitch_down_rad), sp = std::sin(pose.pitch_down_rad);
  const double f[3] = {ch * cp, sh * cp, -sp};
  const double u[3] = {ch * sp, sh * sp, cp};
  const double s[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2],
                       f[0] * u[1] - f[1] * u[0]};
  const double e[3] = {pose.x, pose.y, pose.z};
  auto dot = [](const double* a, const double* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  const GLdouble m[16] = {s[0], u[0], -f[0], 0, s[1],       u[1],       -f[1],     0,
                          s[2], u[2], -f[2], 0, -dot(s, e), -dot(u, e), dot(f, e), 1};
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(m);

  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const Point2 eye{pose.x, pose.y}, fwd{ch, sh};
  // Half-angle of the ground wedge: the horizontal half-FOV widened for the tilt and a margin.
  const double half = std::min(std::atan(tx / std::max(0.2, cp - sp * ty)) + 0.25, 3.0);
  draw_ground(eye, fwd, std::cos(half), config.road_draw_m, /*cull=*/true);
  draw_vehicles(eye, fwd, std::cos(half), config.road_draw_m, /*cull=*/true, vehicles);
  glFinish();
}

void Rasteriser::draw_top_down(const Point2& centre, double width_m,
                               std::span<const VehicleInstance> vehicles) {
  ALVINN_CHECK_MSG(grass_list_ != 0, "draw before set_scene");
  context_.make_current();
  const double half_w = 0.5 * width_m;
  const double half_h = half_w * context_.height() / context_.width();
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(centre.x - half_w, centre.x + half_w, centre.y - half_h, centre.y + half_h, -100, 100);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  draw_ground(centre, {1, 0}, -1, 0, /*cull=*/false);
  draw_vehicles(centre, {1, 0}, -1, 0, /*cull=*/false, vehicles);
  glFinish();
}

}  // namespace alvinn::render
