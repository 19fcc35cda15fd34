#include "render/context.h"

#include <gtest/gtest.h>

#include <string>

#include "common/error.h"

namespace alvinn::render {
namespace {

TEST(GlContext, RendererIsLlvmpipe) {
  GlContext ctx(32, 30);
  EXPECT_NE(ctx.renderer_name().find("llvmpipe"), std::string::npos) << ctx.renderer_name();
  EXPECT_FALSE(ctx.version().empty());
  EXPECT_EQ(ctx.width(), 32);
  EXPECT_EQ(ctx.height(), 30);
}

TEST(GlContext, ImpossibleSizeThrowsInsteadOfBlackFrames) {
  try {
    GlContext ctx(1 << 20, 4);
    FAIL() << "a 1048576-pixel-wide context was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("maximum"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1048576x4"), std::string::npos) << e.what();
  }
}

TEST(GlContext, NonPositiveSizeThrows) {
  EXPECT_THROW(GlContext(0, 30), Error);
  EXPECT_THROW(GlContext(32, -1), Error);
}

}  // namespace
}  // namespace alvinn::render
