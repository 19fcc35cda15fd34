#include "nets/onnx/protobuf.h"

#include <cstring>

#include "common/error.h"

namespace alvinn::nets::onnx {

void ProtoWriter::raw_varint(std::uint64_t v) {
  while (v >= 0x80) {
    data_.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  data_.push_back(static_cast<std::uint8_t>(v));
}

void ProtoWriter::tag(int field, int wire_type) {
  raw_varint((static_cast<std::uint64_t>(field) << 3) | static_cast<std::uint64_t>(wire_type));
}

void ProtoWriter::varint(int field, std::int64_t value) {
  tag(field, 0);
  raw_varint(static_cast<std::uint64_t>(value));
}

void ProtoWriter::fixed_float(int field, float value) {
  tag(field, 5);
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  for (int i = 0; i < 4; ++i) data_.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}

void ProtoWriter::bytes(int field, std::span<const std::uint8_t> data) {
  tag(field, 2);
  raw_varint(data.size());
  data_.insert(data_.end(), data.begin(), data.end());
}

void ProtoWriter::string(int field, std::string_view text) {
  bytes(field, {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
}

void ProtoWriter::packed_floats(int field, std::span<const float> values) {
  tag(field, 2);
  raw_varint(values.size() * 4);
  for (float v : values) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 4; ++i) data_.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
  }
}

void ProtoWriter::packed_int64(int field, std::span<const std::int64_t> values) {
  ProtoWriter body;
  for (std::int64_t v : values) body.raw_varint(static_cast<std::uint64_t>(v));
  bytes(field, body.data());
}

std::uint64_t ProtoReader::read_varint() {
  std::uint64_t v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (pos_ >= data_.size()) throw Error(source_, "not an ONNX file (a truncated varint)");
    const std::uint8_t b = data_[pos_++];
    v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
    if (!(b & 0x80)) return v;
  }
  throw Error(source_, "not an ONNX file (a varint longer than 10 bytes)");
}

bool ProtoReader::next(ProtoField& f) {
  if (pos_ >= data_.size()) return false;
  const std::uint64_t key = read_varint();
  f = ProtoField{};
  f.wire_type = static_cast<int>(key & 7);
  if (key >> 3 == 0 || key >> 3 > 0x1fffffff)
    throw Error(source_, "not an ONNX file (field number 0 or out of range)");
  f.number = static_cast<int>(key >> 3);
  switch (f.wire_type) {
    case 0:
      f.value = read_varint();
      return true;
    case 1:
    case 5: {
      const std::size_t n = f.wire_type == 1 ? 8 : 4;
      if (data_.size() - pos_ < n) throw Error(source_, "not an ONNX file (a truncated field)");
      for (std::size_t i = 0; i < n; ++i) f.value |= std::uint64_t{data_[pos_ + i]} << (8 * i);
      pos_ += n;
      return true;
    }
    case 2: {
      const std::uint64_t n = read_varint();
      if (n > data_.size() - pos_)
        throw Error(source_, "not an ONNX file (a field longer than the rest of the file)");
      f.bytes = data_.subspan(pos_, static_cast<std::size_t>(n));
      pos_ += static_cast<std::size_t>(n);
      return true;
    }
    default:
      throw Error(source_, "not an ONNX file (protobuf wire type " +
                               std::to_string(f.wire_type) + ")");
  }
}

}  // namespace alvinn::nets::onnx
