#include "nets/arch.h"

#include <charconv>
#include <cstdint>
#include <map>
#include <vector>

#include "common/error.h"
#include "nets/activations.h"
#include "nets/conditioning.h"
#include "nets/conv2d.h"
#include "nets/dense.h"

namespace alvinn::nets {
namespace {

struct Word {
  std::string text;
  std::size_t pos;  // 1-based column in the description
};

[[noreturn]] void fail(const std::string& source, const Word& w, const std::string& problem) {
  throw Error(source, "architecture: " + problem + " at position " + std::to_string(w.pos) + " ('" +
                          w.text + "')");
}

bool parse_int(const std::string& s, int& out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end;
}

// "AxB" → a, b; "A" alone allowed when allow_single (then b = a).
bool parse_pair(const std::string& s, int& a, int& b, bool allow_single) {
  const auto x = s.find('x');
  if (x == std::string::npos) {
    if (!allow_single || !parse_int(s, a)) return false;
    b = a;
    return true;
  }
  return parse_int(s.substr(0, x), a) && parse_int(s.substr(x + 1), b);
}

bool parse_activation(const std::string& s, ActivationKind& kind) {
  if (s == "relu")
    kind = ActivationKind::kRelu;
  else if (s == "tanh")
    kind = ActivationKind::kTanh;
  else if (s == "sigmoid")
    kind = ActivationKind::kSigmoid;
  else
    return false;
  return true;
}

// Splits into stages of words, remembering each word's column.
std::vector<std::vector<Word>> tokenize(const std::string& text) {
  std::vector<std::vector<Word>> stages(1);
  std::size_t i = 0;
  while (i < text.size()) {
    const char ch = text[i];
    if (ch == '|') {
      stages.emplace_back();
      ++i;
    } else if (ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r') {
      ++i;
    } else {
      const std::size_t start = i;
      while (i < text.size() && text[i] != '|' && text[i] != ' ' && text[i] != '\t' &&
             text[i] != '\n' && text[i] != '\r') {
        ++i;
      }
      stages.back().push_back({text.substr(start, i - start), start + 1});
    }
  }
  return stages;
}

std::map<std::string, int> parse_options(const std::string& text, std::size_t colon,
                                         const std::string& source) {
  std::map<std::string, int> opts;
  std::size_t i = colon + 1;
  while (i <= text.size()) {
    std::size_t comma = text.find(',', i);
    if (comma == std::string::npos) comma = text.size();
    const std::string item = text.substr(i, comma - i);
    const auto eq = item.find('=');
    int v = 0;
    if (eq == std::string::npos || !parse_int(item.substr(eq + 1), v)) {
      throw Error(source, "architecture '" + text + "': option '" + item + "' is not KEY=INTEGER");
    }
    opts[item.substr(0, eq)] = v;
    i = comma + 1;
  }
  return opts;
}

// Kernel, stride and padding words above this are rejected before any arithmetic on them.
constexpr int kMaxConvWord = 4096;

// The layers of a description and its input, before a Network owns them (layers hold only
// their shapes: nothing large is allocated yet).
struct Parsed {
  SampleShape input;
  std::vector<std::unique_ptr<Layer>> layers;
  std::size_t params = 0;
  int categories = 0;  // of the conditioning stages (0: none)
};

// Throws unless a stage's activation (floats per sample) stays within kMaxSampleFloats.
void check_sample_size(const std::string& source, const Word& w, std::int64_t floats,
                       const char* what) {
  if (floats > static_cast<std::int64_t>(kMaxSampleFloats)) {
    fail(source, w,
         std::string(what) + " of " + std::to_string(floats) + " floats per sample exceeds the " +
             std::to_string(kMaxSampleFloats) + " a network may have");
  }
}

// Adds a layer's parameters to the total, throwing beyond kMaxParameters.
void add_params(const std::string& source, const Word& w, std::int64_t params, Parsed& p) {
  if (params > static_cast<std::int64_t>(kMaxParameters - p.params)) {
    fail(source, w,
         "the network would have more than " + std::to_string(kMaxParameters) + " parameters");
  }
  p.params += static_cast<std::size_t>(params);
}

Parsed parse_description(const std::string& text, const std::string& source);

}  // namespace

bool is_builtin_architecture(const std::string& text) {
  const std::string name = text.substr(0, text.find(':'));
  return name == "mlp" || name == "cnn";
}

std::string expand_architecture(const std::string& text, const std::string& source) {
  if (!is_builtin_architecture(text)) return text;
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  std::map<std::string, int> opts;
  if (colon != std::string::npos) opts = parse_options(text, colon, source);
  int hidden = 5, channels = 1, outputs = 30, concat = 0, branches = 0;
  std::vector<std::string> problems;
  for (const auto& [key, value] : opts) {
    if (key == "H" && name == "mlp") {
      hidden = value;
      if (value < 4 || value > 29)
        problems.push_back("H=" + std::to_string(value) + " is outside 4..29");
    } else if (key == "C") {
      channels = value;
      if (value != 1 && value != 3)
        problems.push_back("C=" + std::to_string(value) + " must be 1 or 3");
    } else if (key == "K") {
      concat = value;
      if (value < 1 || value > kMaxConditionCategories)
        problems.push_back("K=" + std::to_string(value) + " is outside 1.." +
                           std::to_string(kMaxConditionCategories));
    } else if (key == "B") {
      branches = value;
      if (value < 1 || value > kMaxConditionCategories)
        problems.push_back("B=" + std::to_string(value) + " is outside 1.." +
                           std::to_string(kMaxConditionCategories));
    } else if (key == "N") {
      outputs = value;
      if (value < 1 || value > 200)
        problems.push_back("N=" + std::to_string(value) + " is outside 1..200");
    } else {
      problems.push_back("unknown option '" + key + "' for " + name);
    }
  }
  if (concat > 0 && branches > 0 && concat != branches)
    problems.push_back("K and B must name the same number of categories");
  if (!problems.empty()) {
    std::string msg = "architecture '" + text + "':";
    for (const auto& p : problems) msg += " " + p + ";";
    msg.pop_back();
    throw Error(source, msg);
  }
  const std::string in = "in " + std::to_string(channels) + "x30x32";
  // The conditioning input: appended to the first dense layer's input (K), and/or one output
  // layer per category with the sample's selected (B).
  const std::string cond = concat > 0 ? "cond " + std::to_string(concat) + " | " : "";
  const std::string last =
      branches > 0 ? "fc " + std::to_string(outputs * branches) + " | select " +
                         std::to_string(branches)
                   : "fc " + std::to_string(outputs);
  if (name == "mlp") {
    return in + " | " + cond + "fc " + std::to_string(hidden) + " sigmoid | " + last;
  }
  return in + " | conv 5x5 24 s2 relu | conv 5x5 36 s2 relu | conv 3x3 48 relu | flatten | " +
         cond + "fc 100 relu | " + last;
}

Network build_network(const std::string& text, const std::string& source) {
  Parsed p = parse_description(text, source);
  return Network(p.input, std::move(p.layers));
}

std::size_t architecture_parameters(const std::string& text, const std::string& source) {
  return parse_description(text, source).params;
}

namespace {

Parsed parse_description(const std::string& text, const std::string& source) {
  const std::string desc = expand_architecture(text, source);
  const auto stages = tokenize(desc);
  Parsed parsed;
  std::vector<std::unique_ptr<Layer>>& layers = parsed.layers;
  SampleShape& input = parsed.input;
  SampleShape shape{};
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const auto& words = stages[s];
    if (words.empty()) {
      fail(source, Word{"|", desc.empty() ? 1 : desc.size()},
           "empty stage " + std::to_string(s + 1));
    }
    const Word& head = words[0];
    auto expect_count = [&](std::size_t lo, std::size_t hi) {
      if (words.size() < lo) fail(source, words.back(), "'" + head.text + "' needs more words");
      if (words.size() > hi) fail(source, words[hi], "unexpected word after '" + head.text + "'");
    };
    if (s == 0) {
      if (head.text != "in") fail(source, head, "a description must start with 'in CxHxW'");
      expect_count(2, 2);
      const auto& dims = words[1].text;
      const auto x1 = dims.find('x');
      int c = 0, hw_h = 0, hw_w = 0;
      if (x1 == std::string::npos || !parse_int(dims.substr(0, x1), c) ||
          !parse_pair(dims.substr(x1 + 1), hw_h, hw_w, false) || c < 1 || hw_h < 1 || hw_w < 1 ||
          c > 64 || hw_h > 4096 || hw_w > 4096) {
        fail(source, words[1], "input must be CxHxW with positive sizes");
      }
      check_sample_size(source, words[1], std::int64_t{c} * hw_h * hw_w, "an input");
      input = shape = SampleShape{c, hw_h, hw_w};
      continue;
    }
    ActivationKind act{};
    if (head.text == "in") fail(source, head, "'in' may only be the first stage");
    if (parse_activation(head.text, act)) {
      expect_count(1, 1);
      layers.push_back(std::make_unique<ActivationLayer>(shape, act));
    } else if (head.text == "flatten") {
      expect_count(1, 1);
      layers.push_back(std::make_unique<Flatten>(shape));
    } else if (head.text == "cond" || head.text == "select") {
      expect_count(2, 2);
      int k = 0;
      if (!parse_int(words[1].text, k) || k < 1 || k > kMaxConditionCategories) {
        fail(source, words[1],
             head.text + " needs a category count in 1.." + std::to_string(kMaxConditionCategories));
      }
      if (parsed.categories != 0 && parsed.categories != k) {
        fail(source, words[1],
             "every conditioning stage must name the same category count (an earlier one has " +
                 std::to_string(parsed.categories) + ")");
      }
      parsed.categories = k;
      if (head.text == "cond") {
        check_sample_size(source, words[1], std::int64_t{shape.size()} + k, "an output");
        layers.push_back(std::make_unique<ConditionConcat>(shape, k));
      } else {
        if (shape.size() % k != 0) {
          fail(source, words[1],
               "select " + std::to_string(k) + " needs an input of K blocks, but " +
                   shape.str() + " has " + std::to_string(shape.size()) +
                   " values (not a multiple of " + std::to_string(k) + ")");
        }
        layers.push_back(std::make_unique<ConditionSelect>(shape, k));
      }
    } else if (head.text == "fc") {
      expect_count(2, 3);
      int out = 0;
      if (!parse_int(words[1].text, out) || out < 1 || out > 100000) {
        fail(source, words[1], "fc needs a positive unit count");
      }
      bool have_act = false;
      if (words.size() == 3) {
        if (!parse_activation(words[2].text, act)) fail(source, words[2], "unknown activation");
        have_act = true;
      }
      add_params(source, words[1], (std::int64_t{shape.size()} + 1) * out, parsed);
      // A ReLU after a GEMM layer is fused into its epilogue; tanh/sigmoid stay layers.
      const bool fuse = have_act && act == ActivationKind::kRelu;
      layers.push_back(std::make_unique<Dense>(shape, out, fuse));
      if (have_act && !fuse) {
        layers.push_back(std::make_unique<ActivationLayer>(layers.back()->output_shape(), act));
      }
    } else if (head.text == "conv") {
      expect_count(3, 6);
      ConvGeometry g;
      g.in_c = shape.c;
      g.in_h = shape.h;
      g.in_w = shape.w;
      if (!parse_pair(words[1].text, g.kernel_h, g.kernel_w, false) || g.kernel_h < 1 ||
          g.kernel_w < 1 || g.kernel_h > kMaxConvWord || g.kernel_w > kMaxConvWord) {
        fail(source, words[1],
             "conv kernel must be KHxKW with sizes in 1.." + std::to_string(kMaxConvWord));
      }
      if (!parse_int(words[2].text, g.out_c) || g.out_c < 1 || g.out_c > 4096) {
        fail(source, words[2], "conv needs a positive channel count");
      }
      bool have_act = false;
      for (std::size_t k = 3; k < words.size(); ++k) {
        const Word& w = words[k];
        if (have_act) fail(source, w, "nothing may follow the activation");
        if (w.text.size() > 1 && w.text[0] == 's') {
          if (!parse_pair(w.text.substr(1), g.stride_h, g.stride_w, true) || g.stride_h < 1 ||
              g.stride_w < 1 || g.stride_h > kMaxConvWord || g.stride_w > kMaxConvWord) {
            fail(source, w, "stride must be sS or sSHxSW in 1.." + std::to_string(kMaxConvWord));
          }
        } else if (w.text.size() > 1 && w.text[0] == 'p') {
          if (!parse_pair(w.text.substr(1), g.pad_h, g.pad_w, true) || g.pad_h < 0 || g.pad_w < 0 ||
              g.pad_h > kMaxConvWord || g.pad_w > kMaxConvWord) {
            fail(source, w, "padding must be pP or pPHxPW in 0.." + std::to_string(kMaxConvWord));
          }
        } else if (parse_activation(w.text, act)) {
          have_act = true;
        } else {
          fail(source, w, "expected sS, pP or an activation");
        }
      }
      // Every size is bounded above, so these products fit in 64 bits; checked before the
      // geometry computes anything in int.
      const std::int64_t padded_h = std::int64_t{g.in_h} + 2 * g.pad_h;
      const std::int64_t padded_w = std::int64_t{g.in_w} + 2 * g.pad_w;
      if (g.pad_h >= g.kernel_h || g.pad_w >= g.kernel_w || padded_h < g.kernel_h ||
          padded_w < g.kernel_w) {
        fail(source, words[1],
             "conv does not fit its input " + shape.str() + " (kernel, stride or padding)");
      }
      const std::int64_t out_h = (padded_h - g.kernel_h) / g.stride_h + 1;
      const std::int64_t out_w = (padded_w - g.kernel_w) / g.stride_w + 1;
      const std::int64_t col_rows = std::int64_t{g.in_c} * g.kernel_h * g.kernel_w;
      add_params(source, words[1], (col_rows + 1) * g.out_c, parsed);
      check_sample_size(source, words[1], col_rows * out_h * out_w, "a column matrix");
      check_sample_size(source, words[1], std::int64_t{g.out_c} * out_h * out_w, "an output");
      if (!g.valid()) {
        fail(source, words[1],
             "conv does not fit its input " + shape.str() + " (kernel, stride or padding)");
      }
      const bool fuse = have_act && act == ActivationKind::kRelu;
      layers.push_back(std::make_unique<Conv2d>(g, fuse));
      if (have_act && !fuse) {
        layers.push_back(std::make_unique<ActivationLayer>(layers.back()->output_shape(), act));
      }
    } else {
      fail(source, head,
           "unknown stage (expected conv, fc, flatten, cond, select, relu, tanh, sigmoid)");
    }
    shape = layers.back()->output_shape();
  }
  if (layers.empty()) {
    throw Error(source, "architecture '" + desc + "' has no layers after 'in'");
  }
  return parsed;
}

}  // namespace

}  // namespace alvinn::nets
