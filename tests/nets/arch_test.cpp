#include "nets/arch.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace alvinn::nets {
namespace {

std::string error_of(const std::string& text) {
  try {
    build_network(text, "ARCH");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Arch, BuiltinMlpIsAlvinn) {
  Network n = build_network("mlp", "test");
  EXPECT_EQ(n.input_shape(), (SampleShape{1, 30, 32}));
  EXPECT_EQ(n.output_shape().size(), 30);
  EXPECT_EQ(n.param_count(), 960u * 5 + 5 + 5 * 30 + 30);
  EXPECT_EQ(build_network("mlp:H=29", "test").param_count(), 960u * 29 + 29 + 29 * 30 + 30);
  EXPECT_EQ(build_network("mlp:H=8,C=3", "test").input_shape(), (SampleShape{3, 30, 32}));
}

TEST(Arch, BuiltinCnnHasTheDocumentedShapes) {
  Network n = build_network("cnn", "test");
  // conv1 24×13×14, conv2 36×5×5, conv3 48×3×3 (ReLUs fused), flatten 432, fc 100 relu, fc 30
  ASSERT_EQ(n.layer_count(), 6u);
  EXPECT_EQ(n.layer(0).output_shape(), (SampleShape{24, 13, 14}));
  EXPECT_EQ(n.layer(0).describe(), "conv 5x5 24 s2 relu");
  EXPECT_EQ(n.layer(1).output_shape(), (SampleShape{36, 5, 5}));
  EXPECT_EQ(n.layer(2).output_shape(), (SampleShape{48, 3, 3}));
  EXPECT_EQ(n.layer(3).output_shape(), (SampleShape{432, 1, 1}));
  EXPECT_EQ(n.layer(4).describe(), "fc 100 relu");
  EXPECT_EQ(n.output_shape().size(), 30);
  EXPECT_EQ(n.param_count(), 624u + 21636 + 15600 + 43300 + 3030);
}

TEST(Arch, CustomDescription) {
  Network n = build_network("in 3x7x9 | conv 3x3 4 s2 p1 tanh | conv 1x1 2 | fc 3", "test");
  EXPECT_EQ(n.layer(0).output_shape(), (SampleShape{4, 4, 5}));
  EXPECT_EQ(n.layer(0).describe(), "conv 3x3 4 s2 p1");
  EXPECT_EQ(n.layer(1).describe(), "tanh");
  EXPECT_EQ(n.output_shape().size(), 3);
}

TEST(Arch, ErrorsNameTheSourceAndThePosition) {
  EXPECT_EQ(error_of("in 1x30x32 | fc 5 sigmod | fc 30"),
            "ARCH: architecture: unknown activation at position 19 ('sigmod')");
  EXPECT_NE(error_of("fc 5").find("must start with 'in CxHxW'"), std::string::npos);
  EXPECT_NE(error_of("in 1x30 | fc 5").find("position 4 ('1x30')"), std::string::npos);
  EXPECT_NE(error_of("in 1x30x32 | conv 40x5 8").find("does not fit"), std::string::npos);
  EXPECT_NE(error_of("in 1x30x32 | pool 2").find("unknown stage"), std::string::npos);
  EXPECT_NE(error_of("in 1x30x32 || fc 3").find("empty stage"), std::string::npos);
  EXPECT_NE(error_of("in 1x30x32 | fc -3").find("positive unit count"), std::string::npos);
  EXPECT_NE(error_of("in 1x30x32").find("no layers"), std::string::npos);
  EXPECT_NE(error_of("in 1x30x32 | conv 3x3 4 s0").find("stride"), std::string::npos);
}

// Issue 19, item 9: sizes are bounded while parsing, before anything is allocated or any
// int arithmetic on them can overflow; each is an error naming the source.
TEST(Arch, SizesBeyondTheLimitsAreErrorsNotAllocationsOrOverflows) {
  for (const char* text : {
           "in 64x4096x4096 | fc 100000",          // ~429 T parameters
           "in 1x30x32 | fc 100000 | fc 100000",   // 10^10 parameters
           "in 1x4096x4096 | conv 1x1 4096",       // 2^36 floats of output per sample
           "in 1x2048x2048 | conv 64x64 8",        // a 2^12 x 2^22 column matrix
           "in 1x30x32 | conv 5x5 4 p2147483647",  // 2 * pad overflowed int
           "in 1x30x32 | conv 2147483647x5 4 p2147483646",
           "in 1x30x32 | conv 5x5 4 s2147483647",
       }) {
    const std::string e = error_of(text);
    EXPECT_EQ(e.rfind("ARCH: architecture: ", 0), 0u) << text << ": " << e;
  }
  // Counted without allocating: a large network within the limits, and the built-in CNN.
  EXPECT_EQ(architecture_parameters("in 1x30x32 | fc 60000", "test"), 961u * 60000);
  EXPECT_EQ(architecture_parameters("cnn", "test"), build_network("cnn", "test").param_count());
}

TEST(Arch, BuiltinOptionsAreAllValidated) {
  const std::string e = error_of("mlp:H=3,C=2,Q=1");
  EXPECT_NE(e.find("H=3 is outside 4..29"), std::string::npos) << e;
  EXPECT_NE(e.find("C=2 must be 1 or 3"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown option 'Q'"), std::string::npos) << e;
  EXPECT_NE(error_of("cnn:H=8").find("unknown option 'H'"), std::string::npos);
  EXPECT_NE(error_of("mlp:H").find("not KEY=INTEGER"), std::string::npos);
}

}  // namespace
}  // namespace alvinn::nets
