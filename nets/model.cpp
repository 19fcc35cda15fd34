#include "nets/model.h"

#include <cmath>

#include "common/error.h"
#include "nets/arch.h"

namespace alvinn::nets {

std::vector<std::string> model_problems(HeadKind head, const BinLayout& bins,
                                        const InputSpec& input, const Network& net) {
  std::vector<std::string> p;
  if (!bins.valid()) {
    p.push_back("bin layout needs count 2.." + std::to_string(kMaxBins) +
                ", kappa_max > 0, sigma > 0 and warp knee ≥ 0 (got count " +
                std::to_string(bins.count) + ", kappa_max " + std::to_string(bins.kappa_max_per_m) +
                ", sigma " + std::to_string(bins.sigma_bins) + ", warp knee " +
                std::to_string(bins.warp_knee_per_m) + ")");
  }
  if (input.channels < 1 || input.height < 1 || input.width < 1 || input.channels > 64 ||
      input.height > 4096 || input.width > 4096) {
    p.push_back("input spec " + input.shape().str() + " is not a valid frame size");
  }
  if (!std::isfinite(input.mean) || !std::isfinite(input.scale) || input.scale == 0.0f) {
    p.push_back("input normalisation needs a finite mean and a finite non-zero scale");
  }
  if (!input.pixel_mean.empty() || !input.pixel_scale.empty()) {
    const auto n = static_cast<std::size_t>(input.shape().size());
    if (input.pixel_mean.size() != n || input.pixel_scale.size() != n) {
      p.push_back("per-pixel normalisation needs " + std::to_string(n) + " means and scales (got " +
                  std::to_string(input.pixel_mean.size()) + " and " +
                  std::to_string(input.pixel_scale.size()) + ")");
    } else {
      for (std::size_t j = 0; j < n; ++j) {
        if (!std::isfinite(input.pixel_mean[j]) || !std::isfinite(input.pixel_scale[j]) ||
            input.pixel_scale[j] == 0.0f) {
          p.push_back("per-pixel normalisation needs finite means and finite non-zero scales");
          break;
        }
      }
    }
  }
  if (net.input_shape() != input.shape()) {
    p.push_back("architecture takes " + net.input_shape().str() + " but the input spec is " +
                input.shape().str());
  }
  if (bins.valid() && net.output_shape().size() != head_outputs(head, bins)) {
    p.push_back("architecture has " + std::to_string(net.output_shape().size()) +
                " outputs but the " + head_name(head) + " head needs " +
                std::to_string(head_outputs(head, bins)));
  }
  return p;
}

Model make_model(const std::string& architecture, HeadKind head, const BinLayout& bins,
                 const InputSpec& input, std::uint64_t seed, const std::string& source) {
  const std::string desc = expand_architecture(architecture, source);
  Model m{desc, head, bins, input, build_network(desc, source)};
  const auto problems = model_problems(head, bins, input, m.net);
  if (!problems.empty()) {
    std::string msg;
    for (const auto& s : problems) msg += (msg.empty() ? "" : "; ") + s;
    throw Error(source, msg);
  }
  m.net.init(seed);
  return m;
}

void normalise_frames(const InputSpec& spec, const std::uint8_t* frames, int n, Tensor& x) {
  ALVINN_CHECK(x.shape() == spec.shape() && n <= x.capacity());
  x.set_batch(n);
  const std::size_t total = x.size();
  float* out = x.data();
  if (spec.per_pixel()) {
    const std::size_t per = spec.pixel_mean.size();
    const float* mean = spec.pixel_mean.data();
    const float* scale = spec.pixel_scale.data();
    for (std::size_t start = 0; start < total; start += per) {
      for (std::size_t j = 0; j < per; ++j) {
        out[start + j] = (frames[start + j] - mean[j]) * scale[j];
      }
    }
    return;
  }
  for (std::size_t i = 0; i < total; ++i) out[i] = (frames[i] - spec.mean) * spec.scale;
}

}  // namespace alvinn::nets
