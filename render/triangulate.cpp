#include "render/triangulate.h"

#include <cmath>

namespace alvinn::render {

namespace {

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

bool inside_triangle(const Point2& p, const Point2& a, const Point2& b, const Point2& c) {
  return cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0;
}

}  // namespace

std::vector<std::array<int, 3>> triangulate(const std::vector<Point2>& outline) {
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(outline.size()); ++i) {
    if (!idx.empty()) {
      const Point2& q = outline[idx.back()];
      if (std::hypot(outline[i].x - q.x, outline[i].y - q.y) < 1e-9) continue;
    }
    idx.push_back(i);
  }
  if (idx.size() > 1) {
    const Point2 &f = outline[idx.front()], &l = outline[idx.back()];
    if (std::hypot(f.x - l.x, f.y - l.y) < 1e-9) idx.pop_back();
  }
  std::vector<std::array<int, 3>> out;
  if (idx.size() < 3) return out;

  double area2 = 0;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const Point2& a = outline[idx[i]];
    const Point2& b = outline[idx[(i + 1) % idx.size()]];
    area2 += a.x * b.y - b.x * a.y;
  }
  if (area2 < 0) std::vector<int>(idx.rbegin(), idx.rend()).swap(idx);

  // Ear clipping: repeatedly cut off a convex corner that contains no other vertex.
  while (idx.size() > 3) {
    const std::size_t n = idx.size();
    bool clipped = false;
    for (std::size_t i = 0; i < n && !clipped; ++i) {
      const int ia = idx[(i + n - 1) % n], ib = idx[i], ic = idx[(i + 1) % n];
      const Point2 &a = outline[ia], &b = outline[ib], &c = outline[ic];
      if (cross(a, b, c) <= 1e-12) continue;  // reflex or collinear corner
      bool empty = true;
      for (std::size_t j = 0; j < n && empty; ++j) {
        const int ij = idx[j];
        if (ij == ia || ij == ib || ij == ic) continue;
        if (inside_triangle(outline[ij], a, b, c)) empty = false;
      }
      if (!empty) continue;
      out.push_back({ia, ib, ic});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) break;  // not simple: fan the rest
  }
  for (std::size_t i = 1; i + 1 < idx.size(); ++i) out.push_back({idx[0], idx[i], idx[i + 1]});
  return out;
}

}  // namespace alvinn::render
