#pragma once
// The GEMM shapes of alvinn's two models (cnn and mlp, nets/ architectures), per layer and
// batch size, as the layers issue them: convolution forward C[out × pixels·batch] =
// W·cols, its two backward products, and the dense layers' three products.

#include <string>
#include <vector>

#include "nets/gemm.h"

namespace alvinn::tools::bench {

// One product C[m×n] = op(A)·op(B) with the name of the layer and pass it comes from.
struct GemmShape {
  std::string name;  // e.g. "cnn.conv2.fwd/b64"
  nets::Trans ta;
  nets::Trans tb;
  int m;
  int n;
  int k;
  double flops() const { return 2.0 * m * n * k; }
};

// All products of one training step of both models at the given batch size.
inline std::vector<GemmShape> model_gemm_shapes(int batch) {
  using nets::Trans;
  struct Conv {
    const char* name;
    int out, k, pixels;  // out channels, C·kh·kw, output pixels per sample
  };
  // cnn on 3×30×32: conv5×5/24/s2 → 24×13×14, conv5×5/36/s2 → 36×5×5, conv3×3/48 → 48×3×3.
  const Conv convs[] = {{"cnn.conv1", 24, 3 * 25, 13 * 14},
                        {"cnn.conv2", 36, 24 * 25, 5 * 5},
                        {"cnn.conv3", 48, 36 * 9, 3 * 3}};
  struct Dense {
    const char* name;
    int in, out;
  };
  const Dense denses[] = {
      {"cnn.fc1", 48 * 9, 100}, {"cnn.fc2", 100, 30}, {"mlp.fc1", 960, 5}, {"mlp.fc2", 5, 30}};
  const std::string b = "/b" + std::to_string(batch);
  std::vector<GemmShape> shapes;
  for (const Conv& c : convs) {
    const int n = c.pixels * batch;
    shapes.push_back({std::string(c.name) + ".fwd" + b, Trans::kNo, Trans::kNo, c.out, n, c.k});
    shapes.push_back({std::string(c.name) + ".dW" + b, Trans::kNo, Trans::kYes, c.out, c.k, n});
    shapes.push_back({std::string(c.name) + ".dcols" + b, Trans::kYes, Trans::kNo, c.k, n, c.out});
  }
  for (const Dense& d : denses) {
    // Y[batch × out] = X·Wᵀ; dX = dY·W; dW = dYᵀ·X.
    shapes.push_back(
        {std::string(d.name) + ".fwd" + b, Trans::kNo, Trans::kYes, batch, d.out, d.in});
    shapes.push_back({std::string(d.name) + ".dX" + b, Trans::kNo, Trans::kNo, batch, d.in, d.out});
    shapes.push_back(
        {std::string(d.name) + ".dW" + b, Trans::kYes, Trans::kNo, d.out, d.in, batch});
  }
  return shapes;
}

}  // namespace alvinn::tools::bench
