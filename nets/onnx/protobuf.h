#pragma once
// The few pieces of the protobuf wire format (protobuf.dev/programming-guides/encoding) that
// an ONNX file needs: varints, 32-bit floats, length-delimited fields (bytes, strings,
// nested messages, packed arrays). Hand-written so that nets/ writes and reads ONNX without
// a protobuf library or generated code; field numbers are the caller's (nets/onnx/onnx_ir.h).

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace alvinn::nets::onnx {

// Appends fields to a message image. Fields are written in the order called (protobuf allows
// any order; readers take the last value of a scalar field).
class ProtoWriter {
 public:
  // A varint field (wire type 0): int32, int64, enum, bool. Negative values are written as
  // their 64-bit two's complement, as protobuf does for int32/int64.
  void varint(int field, std::int64_t value);
  // A 32-bit float field (wire type 5).
  void fixed_float(int field, float value);
  // A length-delimited field (wire type 2): bytes, a string or a nested message's image.
  void bytes(int field, std::span<const std::uint8_t> data);
  void string(int field, std::string_view text);
  void message(int field, const ProtoWriter& nested) { bytes(field, nested.data()); }
  // Packed repeated fields (one length-delimited field of concatenated values).
  void packed_floats(int field, std::span<const float> values);
  void packed_int64(int field, std::span<const std::int64_t> values);

  const std::vector<std::uint8_t>& data() const { return data_; }

 private:
  void tag(int field, int wire_type);
  void raw_varint(std::uint64_t v);
  std::vector<std::uint8_t> data_;
};

// One field read from a message image: its number, wire type and value (a varint's value,
// a fixed field's raw bits, or a length-delimited field's bytes, which point into the image).
struct ProtoField {
  int number = 0;
  int wire_type = 0;
  std::uint64_t value = 0;
  std::span<const std::uint8_t> bytes;
  std::string_view text() const {
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
};

// Walks the fields of one message image. A malformed image (a truncated varint or field, a
// length past the end, a wire type protobuf does not define or that is deprecated: groups)
// throws alvinn::Error(source, problem); never reads out of bounds.
class ProtoReader {
 public:
  ProtoReader(std::span<const std::uint8_t> data, std::string source)
      : data_(data), source_(std::move(source)) {}
  // The next field into f; false at the end of the image.
  bool next(ProtoField& f);

 private:
  std::uint64_t read_varint();
  std::span<const std::uint8_t> data_;
  std::size_t pos_ = 0;
  std::string source_;
};

}  // namespace alvinn::nets::onnx
