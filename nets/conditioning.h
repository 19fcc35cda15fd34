#pragma once
// Layers that take a conditioning input: one category per sample (0 .. K-1, e.g. which of K
// tasks the sample belongs to), given beside the frames (Workspace::condition()). Two ways
// in (Codevilla et al. 2018, conditional imitation learning):
// - ConditionConcat ("cond K"): flattens its input and appends the one-hot of the sample's
//   category (K floats), so the dense layer after it sees the category as K extra inputs;
// - ConditionSelect ("select K"): takes K blocks of M features (K heads side by side, e.g.
//   one dense layer of K·M units) and passes on the M of the sample's category only, so the
//   loss reaches only that head and inference reads only that head.
// A category outside 0..K-1 is a caller's bug (the policies and training sets check theirs):
// ConditionConcat then appends zeros, ConditionSelect passes on zeros; neither reads outside
// its buffers.

#include "nets/layer.h"

namespace alvinn::nets {

// [x flattened (NCHW), one-hot(category, K)]: in.size() + K outputs. No parameters.
class ConditionConcat final : public Layer {
 public:
  ConditionConcat(SampleShape in, int categories);
  std::string describe() const override { return "cond " + std::to_string(k_); }
  SampleShape output_shape() const override { return {features_ + k_, 1, 1}; }
  int condition_categories() const override { return k_; }
  void forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const override;
  void backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy,
                Tensor* dx) const override;

 private:
  int features_;
  int k_;
};

// The category's block of M = in.size() / K features (in.size() must be a multiple of K,
// checked). dx is dy in that block and zero elsewhere. No parameters.
class ConditionSelect final : public Layer {
 public:
  ConditionSelect(SampleShape in, int categories);
  std::string describe() const override { return "select " + std::to_string(k_); }
  SampleShape output_shape() const override { return {block_, 1, 1}; }
  int condition_categories() const override { return k_; }
  void forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const override;
  void backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy,
                Tensor* dx) const override;

 private:
  int block_;
  int k_;
};

}  // namespace alvinn::nets
