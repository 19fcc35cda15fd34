#pragma once
// Field numbers and enum values of the ONNX IR (onnx/onnx.proto, IR version 7, the subset
// nets/onnx uses), written once here for the writer and the reader.

namespace alvinn::nets::onnx::ir {

// ModelProto
inline constexpr int kModelIrVersion = 1, kModelProducerName = 2, kModelProducerVersion = 3,
                     kModelDocString = 6, kModelGraph = 7, kModelOpsetImport = 8,
                     kModelMetadataProps = 14;
// OperatorSetIdProto
inline constexpr int kOpsetDomain = 1, kOpsetVersion = 2;
// StringStringEntryProto
inline constexpr int kEntryKey = 1, kEntryValue = 2;
// GraphProto
inline constexpr int kGraphNode = 1, kGraphName = 2, kGraphInitializer = 5, kGraphDocString = 10,
                     kGraphInput = 11, kGraphOutput = 12;
// NodeProto
inline constexpr int kNodeInput = 1, kNodeOutput = 2, kNodeName = 3, kNodeOpType = 4,
                     kNodeAttribute = 5;
// AttributeProto and its AttributeType values
inline constexpr int kAttrName = 1, kAttrI = 3, kAttrInts = 8, kAttrType = 20;
inline constexpr int kAttrTypeInt = 2, kAttrTypeInts = 7;
// TensorProto and its DataType values
inline constexpr int kTensorDims = 1, kTensorDataType = 2, kTensorName = 8, kTensorRawData = 9;
inline constexpr int kFloat = 1;
// ValueInfoProto, TypeProto, TypeProto.Tensor, TensorShapeProto, its Dimension
inline constexpr int kValueName = 1, kValueType = 2;
inline constexpr int kTypeTensor = 1;
inline constexpr int kTensorTypeElemType = 1, kTensorTypeShape = 2;
inline constexpr int kShapeDim = 1;
inline constexpr int kDimValue = 1, kDimParam = 2;

// What the writer declares: IR version 7 (ONNX 1.8) and the default domain's opset 13,
// which Debian's onnx 1.12 checker and OpenCV 4.6's importer both take.
inline constexpr int kIrVersion = 7;
inline constexpr int kOpsetVersionWritten = 13;

}  // namespace alvinn::nets::onnx::ir
