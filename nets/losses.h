#pragma once
// Losses of the three steering heads. Each takes the network output of a batch
// (n rows of k floats), targets in the same row-major layout, returns the loss averaged
// over the batch, and — when grad is non-null — writes dLoss/dOutput (same shape as the
// output, already divided by n). Optional per-sample weights (n floats, null = all 1)
// scale each sample's loss and gradient; the loss is then Σ w·loss / n. divide_by > 0
// replaces n in both (the trainer's shards of one batch divide by the whole batch, so each
// sample's gradient has the bits it has when the batch is one piece). No allocation.

#include "nets/tensor.h"

namespace alvinn::nets {

// Softmax cross-entropy against a soft target distribution (each target row sums to 1,
// e.g. a Gaussian hump over steering bins): −Σ_i t_i · log softmax(z)_i, computed with a
// log-sum-exp shifted by the row maximum. Gradient: softmax(z) − t.
double softmax_cross_entropy(const Tensor& logits, const float* targets, Tensor* grad,
                             const float* weights = nullptr, int divide_by = 0);

// Mean squared error, Σ_i (y_i − t_i)² per sample (a plain regression head).
double mean_squared_error(const Tensor& outputs, const float* targets, Tensor* grad,
                          const float* weights = nullptr, int divide_by = 0);

// Gaussian negative log-likelihood of a scalar target t under N(μ, σ²) where the output
// row is (μ, log σ²): ½·(log σ² + (t − μ)²/σ² + log 2π). log σ² is clamped to
// [−kMaxLogVar, kMaxLogVar] (gradient 0 beyond) so a wild output cannot overflow.
double gaussian_nll(const Tensor& outputs, const float* targets, Tensor* grad,
                    const float* weights = nullptr, int divide_by = 0);

// Clamp of the predicted log-variance in gaussian_nll (and in sampling) [log units].
inline constexpr float kMaxLogVar = 15.0f;

}  // namespace alvinn::nets
