// Config-key tables: ranges and their words, range problems, TOML written back in the
// shortest form that reads back the same, help comments.
#include "common/config_keys.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "common/number_text.h"

namespace alvinn {
namespace {

struct Settings {
  int workers = 2;
  double fraction = 0.2;
  bool mirror = true;
  std::string name = "a \"b\"";
  std::vector<double> shifts = {-0.6, 0.6};
  std::uint64_t seed = 7;
};

const ConfigKey<Settings> kKeys[] = {
    {"run", "workers",
     static_cast<int& (*)(Settings&)>([](Settings& s) -> int& { return s.workers; }),
     Range::integers(1, 64), "worker processes"},
    {"run", "seed", static_cast<std::uint64_t& (*)(Settings&)>([](Settings& s) -> std::uint64_t& {
       return s.seed;
     }),
     Range::any(), ""},
    {"training", "fraction",
     static_cast<double& (*)(Settings&)>([](Settings& s) -> double& { return s.fraction; }),
     Range::half_open(0, 1), "share held out"},
    {"training", "mirror",
     static_cast<bool& (*)(Settings&)>([](Settings& s) -> bool& { return s.mirror; }), Range::any(),
     "mirrored copies"},
    {"training", "name",
     static_cast<std::string& (*)(Settings&)>([](Settings& s) -> std::string& { return s.name; }),
     Range::any(), "a name"},
    {"recovery", "shift_m",
     static_cast<std::vector<double>& (*)(Settings&)>(
         [](Settings& s) -> std::vector<double>& { return s.shifts; }),
     Range::closed(-3, 3), "[m]"},
};

TEST(Range, ContainsAndDescribes) {
  EXPECT_TRUE(Range::integers(1, 64).contains(64));
  EXPECT_FALSE(Range::integers(1, 64).contains(0));
  EXPECT_EQ(Range::integers(1, 64).describe(), "in 1..64");
  EXPECT_EQ(Range::integers(1).describe(), "at least 1");
  EXPECT_FALSE(Range::half_open(0, 1).contains(1));
  EXPECT_TRUE(Range::half_open(0, 1).contains(0));
  EXPECT_EQ(Range::half_open(0, 1).describe(), "in [0, 1)");
  EXPECT_EQ(Range::open(0, 1).describe(), "in (0, 1)");
  EXPECT_EQ(Range::closed(50, 1e5).describe(), "in [50, 100000]");
  EXPECT_FALSE(Range::closed(0, 1).contains(std::nan("")));
  EXPECT_TRUE(Range::any().contains(-1e300));
}

TEST(ConfigKeys, RangeProblemsNameTheKey) {
  Settings s;
  s.workers = 0;
  s.fraction = 1;
  s.shifts = {0, 4};
  Problems p;
  check_ranges<Settings>(kKeys, s, p);
  ASSERT_EQ(p.list().size(), 3u) << p.message();
  EXPECT_EQ(p.list()[0], "run.workers must be in 1..64");
  EXPECT_EQ(p.list()[1], "training.fraction must be in [0, 1)");
  EXPECT_EQ(p.list()[2], "recovery.shift_m values must be in [-3, 3]");
}

TEST(ConfigKeys, WritesShortestNumbersAndHelp) {
  const std::string toml = write_toml<Settings>(kKeys, Settings{}, "# head\n", false);
  EXPECT_EQ(toml,
            "# head\n[run]\nworkers = 2\nseed = 7\n\n[training]\nfraction = 0.2\nmirror = true\n"
            "name = \"a \\\"b\\\"\"\n\n[recovery]\nshift_m = [-0.6, 0.6]\n");
  const std::string help = write_toml<Settings>(kKeys, Settings{}, "", true);
  EXPECT_NE(help.find("# share held out\nfraction = 0.2\n"), std::string::npos) << help;
  EXPECT_NE(help.find("[run]\n# worker processes\nworkers = 2\nseed = 7\n"), std::string::npos)
      << help;
}

TEST(ConfigKeys, QuotedStringsEscapeControlCharacters) {
  // Found by the scenario and DAgger-config fuzzers: a route edge "$\f" (read from an
  // escaped "\f") was written back raw, and TOML refuses raw control characters.
  EXPECT_EQ(toml_quoted(std::string("a\fb\tc\x7f\x01\"\\\xc3\xa9", 11)),
            "\"a\\u000Cb\\u0009c\\u007F\\u0001\\\"\\\\\xc3\xa9\"");
  EXPECT_EQ(toml_quoted(std::string(1, '\0')), "\"\\u0000\"");
}

TEST(ShortestText, ReadsBackToTheSameDouble) {
  EXPECT_EQ(shortest_text(0.2), "0.2");
  EXPECT_EQ(shortest_text(0.003), "0.003");
  EXPECT_EQ(shortest_text(800), "800");
  EXPECT_EQ(shortest_text(-6), "-6");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int i = 0; i < 1000; ++i) {
    const double v = u(rng) * std::pow(10.0, static_cast<int>(rng() % 40) - 20);
    EXPECT_EQ(std::strtod(shortest_text(v).c_str(), nullptr), v) << shortest_text(v);
  }
}

}  // namespace
}  // namespace alvinn
