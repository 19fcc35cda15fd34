#include "nets/model_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "common/error.h"
#include "common/problems.h"
#include "common/text_file.h"
#include "nets/arch.h"

namespace alvinn::nets {
namespace {

constexpr char kMagic[8] = {'A', 'L', 'V', 'N', 'M', 'O', 'D', 'L'};
// Largest file accepted [bytes]: the largest network the architecture grammar allows
// (nets/arch.h) with per-pixel normalisation of its largest input, plus the header. Far above
// any ALVINN-sized network; checked before the file is read into memory.
constexpr std::uintmax_t kMaxFileBytes =
    sizeof(float) * (kMaxParameters + 2 * kMaxSampleFloats) + (std::uintmax_t{1} << 20);
constexpr std::uint32_t kMaxArchBytes = 1u << 16;

class Writer {
 public:
  template <typename T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put_bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + n);
  }
  std::vector<std::uint8_t> bytes;
};

// Bounds-checked reader: every read past the end throws "truncated".
class Reader {
 public:
  Reader(std::span<const std::uint8_t> b, const std::string& source) : b_(b), source_(source) {}
  template <typename T>
  T get(const char* what) {
    T v;
    need(sizeof(T), what);
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::span<const std::uint8_t> take(std::size_t n, const char* what) {
    need(n, what);
    auto s = b_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t remaining() const { return b_.size() - pos_; }

 private:
  void need(std::size_t n, const char* what) {
    if (n > remaining())
      throw Error(source_, std::string("truncated model file (in ") + what + ")");
  }
  std::span<const std::uint8_t> b_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

const FileKind kModelFileKind = {"model file", [](const std::filesystem::path& p) {
                                   return file_head(p, sizeof kMagic) ==
                                          std::string_view(kMagic, sizeof kMagic);
                                 }};

std::vector<std::uint8_t> serialize_model(const Model& m) {
  static_assert(std::endian::native == std::endian::little, "model files are little-endian");
  Writer w;
  w.put_bytes(kMagic, sizeof kMagic);
  w.put<std::uint32_t>(kModelFormatVersion);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(m.head));
  w.put<std::int32_t>(m.bins.count);
  w.put<float>(m.bins.kappa_max_per_m);
  w.put<float>(m.bins.sigma_bins);
  w.put<float>(m.bins.warp_knee_per_m);  // kModelVersionBinWarp
  w.put<std::int32_t>(m.input.channels);
  w.put<std::int32_t>(m.input.height);
  w.put<std::int32_t>(m.input.width);
  w.put<float>(m.input.mean);
  w.put<float>(m.input.scale);
  // kModelVersionPixelNormalisation: the per-pixel normalisation (0 values = none), means
  // then scales.
  w.put<std::uint32_t>(static_cast<std::uint32_t>(m.input.pixel_mean.size()));
  if (m.input.per_pixel()) {
    w.put_bytes(m.input.pixel_mean.data(), m.input.pixel_mean.size() * sizeof(float));
    w.put_bytes(m.input.pixel_scale.data(), m.input.pixel_scale.size() * sizeof(float));
  }
  w.put<std::uint32_t>(static_cast<std::uint32_t>(m.architecture.size()));
  w.put_bytes(m.architecture.data(), m.architecture.size());
  const auto params = m.net.params();
  w.put<std::uint64_t>(params.size());
  w.put_bytes(params.data(), params.size() * sizeof(float));
  w.put<std::uint64_t>(fnv1a64(w.bytes));
  return std::move(w.bytes);
}

void save_model(const Model& model, const std::filesystem::path& path) {
  write_file_atomically(path, std::span<const std::uint8_t>(serialize_model(model)));
}

Model load_model(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(source, "cannot read model file: " + ec.message());
  if (size > kMaxFileBytes)
    throw Error(source, "model file is too large (" + std::to_string(size) + " bytes)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(source, "cannot open model file");
  std::vector<std::uint8_t> bytes(size);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (!in) throw Error(source, "cannot read model file");
  return parse_model(bytes, source);
}

Model parse_model(std::span<const std::uint8_t> bytes, const std::string& source) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw Error(source, "not an alvinn model file (wrong magic)");
  }
  Reader r(bytes, source);
  r.take(sizeof kMagic, "magic");
  const auto version = r.get<std::uint32_t>("format version");
  if (version > kModelFormatVersion) {
    throw Error(source, "model format version " + std::to_string(version) +
                            " is newer than this program supports (" +
                            std::to_string(kModelFormatVersion) + ")");
  }
  if (version == 0) throw Error(source, "invalid model format version 0");
  if (bytes.size() < 8 + 4 + 8) throw Error(source, "truncated model file (no checksum)");
  const auto body = bytes.first(bytes.size() - 8);
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body.size(), 8);
  if (fnv1a64(body) != stored) {
    throw Error(source, "checksum mismatch: the model file is corrupt or truncated");
  }
  Reader f(body, source);
  f.take(sizeof kMagic + 4, "header");
  const auto head = f.get<std::uint32_t>("head kind");
  BinLayout bins;
  bins.count = f.get<std::int32_t>("bin count");
  bins.kappa_max_per_m = f.get<float>("kappa max");
  bins.sigma_bins = f.get<float>("sigma");
  if (version >= kModelVersionBinWarp) bins.warp_knee_per_m = f.get<float>("bin warp knee");
  InputSpec input;
  input.channels = f.get<std::int32_t>("input channels");
  input.height = f.get<std::int32_t>("input height");
  input.width = f.get<std::int32_t>("input width");
  input.mean = f.get<float>("input mean");
  input.scale = f.get<float>("input scale");
  if (version >= kModelVersionPixelNormalisation) {
    // At most one value per input pixel of the largest frame model_problems accepts.
    const auto pixels = f.get<std::uint32_t>("per-pixel normalisation count");
    const std::uint64_t expected = static_cast<std::uint64_t>(std::max(input.channels, 0)) *
                                   std::max(input.height, 0) * std::max(input.width, 0);
    if (pixels != 0 && pixels != expected) {
      throw Error(source, "per-pixel normalisation has " + std::to_string(pixels) +
                              " values but the input has " + std::to_string(expected) + " pixels");
    }
    for (std::vector<float>* v : {&input.pixel_mean, &input.pixel_scale}) {
      if (pixels == 0) break;
      const auto bytes = f.take(std::size_t{pixels} * sizeof(float), "per-pixel normalisation");
      v->resize(pixels);
      std::memcpy(v->data(), bytes.data(), bytes.size());
    }
  }
  const auto arch_len = f.get<std::uint32_t>("architecture length");
  if (head > 2) throw Error(source, "unknown head kind " + std::to_string(head));
  if (arch_len == 0 || arch_len > kMaxArchBytes || arch_len > f.remaining()) {
    throw Error(source, "architecture length " + std::to_string(arch_len) + " is out of range");
  }
  const auto arch_bytes = f.take(arch_len, "architecture");
  const std::string arch(arch_bytes.begin(), arch_bytes.end());
  const auto count = f.get<std::uint64_t>("parameter count");
  // The sizes are compared before the network (and its parameters) is allocated: a short
  // file must not make the reader allocate what its architecture text asks for.
  if (count > f.remaining() / sizeof(float) || f.remaining() != count * sizeof(float)) {
    throw Error(source, "weight block is " + std::to_string(f.remaining()) +
                            " bytes, but the file says it holds " + std::to_string(count) +
                            " weights");
  }
  const std::size_t wanted = architecture_parameters(arch, source);
  if (count != wanted) {
    throw Error(source, "architecture mismatch: the file holds " + std::to_string(count) +
                            " weights but '" + arch + "' has " + std::to_string(wanted));
  }
  Network net = build_network(arch, source);
  // Conditioning stages came with version 3: an older file that has them is not one of ours.
  if (version < kModelVersionConditioning && net.condition_categories() > 0) {
    throw Error(source, "model format version " + std::to_string(version) +
                            " has a conditioning stage (cond/select need version 3)");
  }
  const auto problems = model_problems(static_cast<HeadKind>(head), bins, input, net);
  if (!problems.empty()) {
    Problems p;
    p.add_all(problems);
    p.throw_if_any(source);
  }
  ALVINN_CHECK(net.param_count() == count);
  const auto w = f.take(count * sizeof(float), "weights");
  std::memcpy(net.params().data(), w.data(), w.size());
  for (float v : net.params()) {
    if (!std::isfinite(v)) throw Error(source, "model weights contain NaN or infinity");
  }
  return Model{arch, static_cast<HeadKind>(head), bins, input, std::move(net)};
}

}  // namespace alvinn::nets
