// Reads what an ONNX graph declares (nets/onnx/onnx_model.h): enough of the ModelProto to check
// a policy's contract before OpenCV loads it, and the metadata OpenCV does not give.

#include <fstream>
#include <set>
#include <string>

#include "common/error.h"
#include "nets/onnx/onnx_ir.h"
#include "nets/onnx/onnx_model.h"
#include "nets/onnx/protobuf.h"

namespace alvinn::nets::onnx {
namespace {

// Largest ONNX file read [bytes]: far beyond any ALVINN-sized network (nets/arch.h's limit
// is 256 MiB of parameters).
constexpr std::uintmax_t kMaxOnnxBytes = std::uintmax_t{1} << 30;

ValueInfo read_value_info(std::span<const std::uint8_t> bytes, const std::string& source) {
  ValueInfo v;
  ProtoReader r(bytes, source);
  ProtoField f;
  while (r.next(f)) {
    if (f.number == ir::kValueName && f.wire_type == 2) v.name = std::string(f.text());
    if (f.number != ir::kValueType || f.wire_type != 2) continue;
    ProtoReader type(f.bytes, source);
    ProtoField t;
    while (type.next(t)) {
      if (t.number != ir::kTypeTensor || t.wire_type != 2) continue;
      ProtoReader tensor(t.bytes, source);
      ProtoField tf;
      while (tensor.next(tf)) {
        if (tf.number == ir::kTensorTypeElemType && tf.wire_type == 0)
          v.elem_type = static_cast<int>(tf.value);
        if (tf.number != ir::kTensorTypeShape || tf.wire_type != 2) continue;
        v.has_shape = true;
        v.dims.clear();
        ProtoReader shape(tf.bytes, source);
        ProtoField sf;
        while (shape.next(sf)) {
          if (sf.number != ir::kShapeDim || sf.wire_type != 2) continue;
          std::int64_t d = -1;
          ProtoReader dim(sf.bytes, source);
          ProtoField df;
          while (dim.next(df)) {
            if (df.number == ir::kDimValue && df.wire_type == 0)
              d = static_cast<std::int64_t>(df.value);
          }
          v.dims.push_back(d < 0 ? -1 : d);
        }
      }
    }
  }
  return v;
}

}  // namespace

const std::string* GraphInfo::find(const std::string& key) const {
  const std::string* found = nullptr;
  for (const auto& [k, v] : metadata)
    if (k == key) found = &v;
  return found;
}

GraphInfo read_graph_info(std::span<const std::uint8_t> bytes, const std::string& source) {
  GraphInfo info;
  bool has_graph = false;
  ProtoReader model(bytes, source);
  ProtoField f;
  while (model.next(f)) {
    if (f.number == ir::kModelIrVersion && f.wire_type == 0) {
      info.ir_version = static_cast<std::int64_t>(f.value);
    } else if (f.number == ir::kModelOpsetImport && f.wire_type == 2) {
      std::string domain;
      std::int64_t version = 0;
      ProtoReader r(f.bytes, source);
      ProtoField o;
      while (r.next(o)) {
        if (o.number == ir::kOpsetDomain && o.wire_type == 2) domain = std::string(o.text());
        if (o.number == ir::kOpsetVersion && o.wire_type == 0)
          version = static_cast<std::int64_t>(o.value);
      }
      if (domain.empty() || domain == "ai.onnx") info.opset = version;
    } else if (f.number == ir::kModelMetadataProps && f.wire_type == 2) {
      std::string key, value;
      ProtoReader r(f.bytes, source);
      ProtoField e;
      while (r.next(e)) {
        if (e.number == ir::kEntryKey && e.wire_type == 2) key = std::string(e.text());
        if (e.number == ir::kEntryValue && e.wire_type == 2) value = std::string(e.text());
      }
      info.metadata.emplace_back(std::move(key), std::move(value));
    } else if (f.number == ir::kModelGraph && f.wire_type == 2) {
      has_graph = true;
      std::set<std::string> initializers;
      std::vector<ValueInfo> inputs;
      ProtoReader g(f.bytes, source);
      ProtoField gf;
      while (g.next(gf)) {
        if (gf.wire_type != 2) continue;
        if (gf.number == ir::kGraphNode) {
          ++info.node_count;
        } else if (gf.number == ir::kGraphInitializer) {
          ProtoReader t(gf.bytes, source);
          ProtoField tf;
          while (t.next(tf))
            if (tf.number == ir::kTensorName && tf.wire_type == 2)
              initializers.insert(std::string(tf.text()));
        } else if (gf.number == ir::kGraphInput) {
          inputs.push_back(read_value_info(gf.bytes, source));
        } else if (gf.number == ir::kGraphOutput) {
          info.outputs.push_back(read_value_info(gf.bytes, source));
        }
      }
      // Before IR version 4 initializers were listed among the inputs too.
      for (auto& in : inputs)
        if (!initializers.count(in.name)) info.inputs.push_back(std::move(in));
    }
  }
  if (!has_graph || info.ir_version <= 0)
    throw Error(source, "not an ONNX file (no ir_version or no graph in it)");
  return info;
}

GraphInfo read_graph_info_file(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(source, "cannot read ONNX file: " + ec.message());
  if (size > kMaxOnnxBytes)
    throw Error(source, "ONNX file is too large (" + std::to_string(size) + " bytes)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(source, "cannot open ONNX file");
  std::vector<std::uint8_t> bytes(size);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (!in) throw Error(source, "cannot read ONNX file");
  return read_graph_info(bytes, source);
}

}  // namespace alvinn::nets::onnx
