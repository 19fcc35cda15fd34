#include "tools/saliency/saliency.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "common/error.h"
#include "common/problems.h"
#include "nets/bins.h"
#include "nets/model_file.h"

namespace alvinn::tools {

namespace {

// Start offsets of patches of `patch` px every `stride` px along `n` px; the last one
// ends at the border, so every pixel is covered.
std::vector<int> patch_starts(int n, int patch, int stride) {
  std::vector<int> s;
  for (int v = 0; v + patch <= n; v += stride) s.push_back(v);
  if (s.empty() || s.back() != n - patch) s.push_back(n - patch);
  return s;
}

}  // namespace

SaliencyMethod parse_saliency_method(const std::string& text, const std::string& source) {
  if (text == "occlusion") return SaliencyMethod::kOcclusion;
  if (text == "gradient") return SaliencyMethod::kGradient;
  throw Error(source, "unknown saliency method '" + text + "' (occlusion or gradient)");
}

struct Saliency::State {
  nets::Model model;
  std::string source;
  SaliencyOptions opt;
  int rows, cols, channels, plane, batch, desc_size;
  nets::Workspace ws;
  nets::Tensor base;              // the normalised frame (1 sample)
  std::vector<std::uint8_t> chw;  // the frame reordered to planes
  std::vector<float> base_desc;   // description of the unperturbed output
  std::vector<float> desc;        // batch descriptions of perturbed outputs
  std::vector<float> probs;       // softmax scratch
  std::vector<int> ys, xs;        // occlusion patch origins
  std::vector<float> scores;      // one per perturbation
  std::vector<float> coverage;    // occlusion: patches covering each pixel
  float peak = 0;

  State(nets::Model m, std::string src, const SaliencyOptions& o)
      : model(std::move(m)), source(std::move(src)), opt(o) {
    const nets::InputSpec& in = model.input;
    rows = in.height;
    cols = in.width;
    channels = in.channels;
    plane = rows * cols;
    Problems problems;
    problems.need(opt.patch >= 1 && opt.patch <= std::min(rows, cols),
                  "saliency patch must lie in 1.." + std::to_string(std::min(rows, cols)));
    problems.need(opt.stride >= 1, "saliency stride must be at least 1");
    problems.need(opt.delta >= 1 && opt.delta <= 127, "saliency delta must lie in 1..127");
    problems.need(opt.batch >= 2, "saliency batch must be at least 2");
    problems.throw_if_any(source);
    batch = opt.batch & ~1;  // gradient pairs (+, -) never straddle two batches
    desc_size = model.head == nets::HeadKind::kBins ? model.net.output_shape().size() : 1;
    ws.prepare(model.net, batch);
    base.reset(1, in.shape());
    chw.resize(std::size_t(plane) * channels);
    base_desc.resize(std::size_t(desc_size));
    desc.resize(std::size_t(desc_size) * batch);
    probs.resize(std::size_t(model.net.output_shape().size()));
    ys = patch_starts(rows, opt.patch, opt.stride);
    xs = patch_starts(cols, opt.patch, opt.stride);
    scores.resize(opt.method == SaliencyMethod::kOcclusion ? ys.size() * xs.size()
                                                           : std::size_t(plane));
    coverage.assign(std::size_t(plane), 0.0f);
    for (int y0 : ys)
      for (int x0 : xs)
        for (int y = y0; y < y0 + opt.patch; ++y)
          for (int x = x0; x < x0 + opt.patch; ++x) coverage[std::size_t(y) * cols + x] += 1;
  }

  // What is compared between outputs: the bin distribution, or the decoded curvature.
  void describe(const float* out, float* d) {
    const std::size_t n = probs.size();
    if (model.head == nets::HeadKind::kBins) {
      nets::softmax(std::span<const float>(out, n), std::span<float>(d, n));
    } else {
      d[0] = nets::decode_curvature(model.head, model.bins, std::span<const float>(out, n));
    }
  }

  // In [0, 1]: total-variation distance of two distributions, or the curvature change
  // as a fraction of the whole range [-kappa_max, +kappa_max].
  float distance(const float* a, const float* b) const {
    if (model.head != nets::HeadKind::kBins)
      return std::min(1.0f, std::fabs(a[0] - b[0]) / (2.0f * model.bins.kappa_max_per_m));
    float s = 0;
    for (int i = 0; i < desc_size; ++i) s += std::fabs(a[i] - b[i]);
    return 0.5f * s;
  }

  // Writes perturbation k of the frame into input slot j.
  void perturb(std::size_t k, int j) {
    float* x = ws.input().sample(j);
    std::copy(base.sample(0), base.sample(0) + std::size_t(plane) * channels, x);
    if (opt.method == SaliencyMethod::kOcclusion) {
      // 0 after normalisation is the input's mean grey.
      const int y0 = ys[k / xs.size()], x0 = xs[k % xs.size()];
      for (int c = 0; c < channels; ++c)
        for (int y = y0; y < y0 + opt.patch; ++y)
          std::fill_n(x + std::size_t(c) * plane + std::size_t(y) * cols + x0, opt.patch, 0.0f);
    } else {
      const std::size_t p = k / 2;
      const float d = float(opt.delta) * model.input.scale * (k % 2 == 0 ? 1.0f : -1.0f);
      for (int c = 0; c < channels; ++c) x[std::size_t(c) * plane + p] += d;
    }
  }

  void run(const std::uint8_t* frame, std::vector<float>& heat) {
    // Frames interleave channels (HWC); the model takes planes (CHW).
    for (int p = 0; p < plane; ++p)
      for (int c = 0; c < channels; ++c)
        chw[std::size_t(c) * plane + p] = frame[std::size_t(p) * channels + c];
    nets::normalise_frames(model.input, chw.data(), 1, base);
    nets::Tensor& in = ws.input();
    in.set_batch(1);
    std::copy(base.sample(0), base.sample(0) + std::size_t(plane) * channels, in.sample(0));
    model.net.forward(ws);
    describe(ws.output().sample(0), base_desc.data());

    const bool occl = opt.method == SaliencyMethod::kOcclusion;
    const std::size_t total = occl ? scores.size() : 2 * scores.size();
    for (std::size_t k0 = 0; k0 < total; k0 += std::size_t(batch)) {
      const int m = int(std::min<std::size_t>(std::size_t(batch), total - k0));
      in.set_batch(m);
      for (int j = 0; j < m; ++j) perturb(k0 + std::size_t(j), j);
      model.net.forward(ws);
      for (int j = 0; j < m; ++j)
        describe(ws.output().sample(j), &desc[std::size_t(j) * desc_size]);
      if (occl) {
        for (int j = 0; j < m; ++j)
          scores[k0 + j] = distance(base_desc.data(), &desc[std::size_t(j) * desc_size]);
      } else {
        for (int j = 0; j + 1 < m; j += 2)
          scores[(k0 + j) / 2] =
              distance(&desc[std::size_t(j) * desc_size], &desc[std::size_t(j + 1) * desc_size]);
      }
    }

    heat.assign(std::size_t(plane), 0.0f);
    if (occl) {
      for (std::size_t k = 0; k < scores.size(); ++k) {
        const int y0 = ys[k / xs.size()], x0 = xs[k % xs.size()];
        for (int y = y0; y < y0 + opt.patch; ++y)
          for (int x = x0; x < x0 + opt.patch; ++x) heat[std::size_t(y) * cols + x] += scores[k];
      }
      for (std::size_t p = 0; p < heat.size(); ++p) heat[p] /= coverage[p];
    } else {
      std::copy(scores.begin(), scores.end(), heat.begin());
    }
    peak = *std::max_element(heat.begin(), heat.end());
    if (peak > 0)
      for (float& h : heat) h /= peak;
  }
};

Saliency::Saliency(nets::Model model, std::string source, const SaliencyOptions& options)
    : state_(std::make_unique<State>(std::move(model), std::move(source), options)) {}

Saliency::Saliency(const std::filesystem::path& model_file, const SaliencyOptions& options)
    : Saliency(nets::load_model(model_file), model_file.string(), options) {}

Saliency::~Saliency() = default;
Saliency::Saliency(Saliency&&) noexcept = default;

void Saliency::compute(const std::uint8_t* frame, int rows, int cols, int channels,
                       std::vector<float>& heat) {
  State& s = *state_;
  if (rows != s.rows || cols != s.cols || channels != s.channels) {
    throw Error(s.source, "saliency: the frames are " + std::to_string(rows) + "x" +
                              std::to_string(cols) + "x" + std::to_string(channels) +
                              " but the model takes " + std::to_string(s.rows) + "x" +
                              std::to_string(s.cols) + "x" + std::to_string(s.channels));
  }
  s.run(frame, heat);
}

float Saliency::last_peak() const { return state_->peak; }

datasets::SaliencyFn saliency_function(std::shared_ptr<Saliency> saliency) {
  return [saliency](const datasets::Episode& e, std::size_t step, std::vector<float>& heat) {
    saliency->compute(e.frame(step), e.rows, e.cols, e.channels, heat);
    return true;
  };
}

}  // namespace alvinn::tools
