#include "common/error.h"

#include <gtest/gtest.h>

TEST(Error, NamesFileAndProblem) {
  alvinn::Error e("model.alv", "truncated after 12 bytes");
  EXPECT_STREQ(e.what(), "model.alv: truncated after 12 bytes");
}

TEST(Check, AbortsWithFileAndLine) {
  EXPECT_DEATH(ALVINN_CHECK(1 + 1 == 3), "error_test.cpp:[0-9]+: check failed: 1 \\+ 1 == 3");
}
