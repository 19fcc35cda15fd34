// The one problem format: one problem after the source, several as a counted list.
#include "common/problems.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace alvinn {
namespace {

std::string thrown(const Problems& p) {
  try {
    p.throw_if_any("cfg.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Problems, NoneThrowsNothing) {
  Problems p;
  EXPECT_TRUE(p.need(true, "never"));
  EXPECT_TRUE(p.empty());
  EXPECT_EQ(thrown(p), "");
}

TEST(Problems, OneIsSaidAfterTheSource) {
  Problems p;
  EXPECT_FALSE(p.need(false, "run.workers must be in 1..64"));
  EXPECT_EQ(thrown(p), "cfg.toml: run.workers must be in 1..64");
}

TEST(Problems, SeveralAreCountedAndListed) {
  Problems p;
  p.add("first");
  p.add_all({"second", "third"});
  EXPECT_EQ(p.list().size(), 3u);
  EXPECT_EQ(thrown(p), "cfg.toml: 3 problems:\n  - first\n  - second\n  - third");
}

}  // namespace
}  // namespace alvinn
