// Results files: round trip, every way a file is rejected, the tie rule, the Markdown page,
// and `alvinn leaderboard` flagging a tampered file.

#include <gtest/gtest.h>

#include <string>

#include "tests/tools/suite_test_util.h"
#include "tools/leaderboard/board.h"
#include "tools/leaderboard/results.h"

namespace alvinn::tools::leaderboard {
namespace {

using alvinn::testing::read_text;
using alvinn::testing::synthetic_outcomes;
using alvinn::testing::TempDir;
using alvinn::testing::write_text;

drive::Suite tiny() { return drive::resolve_suite("test-tiny-v1"); }

std::string write_results(const TempDir& dir, const std::string& name, const drive::Suite& suite,
                          int interventions, int collisions) {
  const std::string path = dir / (name + ".json");
  write_text(path, results_json(suite, {name, "expert", "", ""},
                                synthetic_outcomes(suite, interventions, collisions), 1,
                                "2026-01-01T00:00:00Z"));
  return path;
}

bool mentions(const Entry& e, const std::string& text) {
  for (const auto& p : e.problems) {
    if (p.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(Results, WrittenFileIsAcceptedWithScoresRederived) {
  TempDir dir;
  const Entry e = read_results(write_results(dir, "a", tiny(), 1, 1), tiny());
  ASSERT_TRUE(e.accepted()) << e.problems.front();
  EXPECT_EQ(e.who.name, "a");
  EXPECT_EQ(e.suite_full_name, "test-tiny-v1");
  EXPECT_EQ(e.created_utc, "2026-01-01T00:00:00Z");
  EXPECT_EQ(e.total.episodes, 2);
  EXPECT_EQ(e.total.interventions, 2);
  EXPECT_NEAR(e.total.driving_score, 0.60 * 0.70 * 0.95, 1e-12);
  ASSERT_EQ(e.conditions.size(), 2u);
  ASSERT_EQ(e.scenarios.size(), 1u);
  EXPECT_EQ(e.scenarios[0].id, "oval");
}

// A leader whose body overlapped the ego's along the lane (a car cutting in beside it) gives
// a negative closest gap: a measurement, and the board must take it (it rejected the MLP
// baseline's file of 2026-12-22 with -4.05 m).
TEST(Results, ANegativeClosestLeaderGapIsAccepted) {
  TempDir dir;
  auto outcomes = synthetic_outcomes(tiny(), 0, 0);
  outcomes[0].result.metrics.min_leader_gap_m = -4.05;
  const std::string path = dir / "cut-in.json";
  write_text(path, results_json(tiny(), {"cut-in", "expert", "", ""}, outcomes, 1,
                                "2026-01-01T00:00:00Z"));
  const Entry e = read_results(path, tiny());
  ASSERT_TRUE(e.accepted()) << e.problems.front();
}

TEST(Results, HandEditedNumberIsRejected) {
  TempDir dir;
  const std::string path = write_results(dir, "a", tiny(), 1, 0);
  std::string text = read_text(path);
  const std::string from = "\"interventions\": 1", to = "\"interventions\": 0";
  const auto pos = text.find(from);
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, from.size(), to);
  write_text(path, text);
  const Entry e = read_results(path, tiny());
  EXPECT_FALSE(e.accepted());
  EXPECT_TRUE(mentions(e, "results hash does not match")) << e.problems.front();
}

TEST(Results, AnotherSuiteVersionIsRejected) {
  TempDir dir;
  drive::Suite v2 = tiny();
  v2.version = 2;
  const Entry e = read_results(write_results(dir, "a", v2, 0, 0), tiny());
  EXPECT_FALSE(e.accepted());
  EXPECT_TRUE(mentions(e, "ran suite test-tiny-v2, this leaderboard is for test-tiny-v1"));
}

TEST(Results, ChangedSuiteUnderTheSameNameIsRejectedByItsHash) {
  TempDir dir;
  drive::Suite changed = tiny();
  changed.conditions[0].length_m = 10;  // an easier suite claiming to be test-tiny-v1
  const Entry e = read_results(write_results(dir, "a", changed, 0, 0), tiny());
  EXPECT_FALSE(e.accepted());
  EXPECT_TRUE(mentions(e, "suite hash")) << e.problems.front();
}

TEST(Results, BrokenFilesAreRejectedNotThrown) {
  TempDir dir;
  write_text(dir / "notjson.json", "{ nope");
  write_text(dir / "other.json", R"({"format": "something-else"})");
  write_text(dir / "partial.json", R"({"format": "alvinn-bench-results", "format_version": 1})");
  EXPECT_TRUE(mentions(read_results(dir / "missing.json", tiny()), "cannot read"));
  EXPECT_TRUE(mentions(read_results(dir / "notjson.json", tiny()), "not valid JSON"));
  EXPECT_TRUE(mentions(read_results(dir / "other.json", tiny()), "not an alvinn bench"));
  EXPECT_TRUE(mentions(read_results(dir / "partial.json", tiny()), "malformed"));
  // A version no int holds, or with a fraction, is named as it is written (get<int>() of 1e22
  // was undefined behaviour).
  write_text(dir / "v.json", R"({"format": "alvinn-bench-results", "format_version": 1e22})");
  EXPECT_TRUE(mentions(read_results(dir / "v.json", tiny()), "results format version 1e+22 is"));
  write_text(dir / "v.json", R"({"format": "alvinn-bench-results", "format_version": 1.5})");
  EXPECT_TRUE(mentions(read_results(dir / "v.json", tiny()), "results format version 1.5 is"));
}

// Issue 19, item 1: a results file's model file is looked up by name (leaderboard --verify),
// so it must be a plain name; a model entry needs a hash, and a policy is expert or model.
TEST(Results, AModelFileThatIsAPathOrAnUnknownPolicyIsRejected) {
  TempDir dir;
  const auto outcomes = synthetic_outcomes(tiny(), 0, 0);
  const std::string path = dir / "m.json";
  write_text(path, results_json(tiny(), {"m", "model", "../../etc/passwd", "0123456789abcdef"},
                                outcomes, 1, "2026-01-01T00:00:00Z"));
  EXPECT_TRUE(
      mentions(read_results(path, tiny()), "model_file '../../etc/passwd' is not a plain name"));
  write_text(path, results_json(tiny(), {"m", "model", "m.alv", "not-a-hash"}, outcomes, 1,
                                "2026-01-01T00:00:00Z"));
  EXPECT_TRUE(mentions(read_results(path, tiny()), "model_hash"));
  write_text(path,
             results_json(tiny(), {"m", "oracle", "", ""}, outcomes, 1, "2026-01-01T00:00:00Z"));
  EXPECT_TRUE(mentions(read_results(path, tiny()), "neither expert nor model"));
}

TEST(Leaderboard, RanksByDrivingScoreThenInterventionsThenName) {
  auto entry = [](const std::string& name, double ds, double ipk) {
    Entry e;
    e.who.name = name;
    e.total.driving_score = ds;
    e.total.interventions_per_km = ipk;
    return e;
  };
  std::vector<Entry> v = {entry("c", 0.5, 1.0), entry("b", 0.9, 2.0), entry("a", 0.5, 1.0),
                          entry("d", 0.50001, 0.5), entry("e", 0.2, 0.0)};
  Entry bad = entry("zz", 1.0, 0.0);
  bad.problems.push_back("edited");
  v.push_back(bad);
  const Leaderboard b = build_leaderboard(tiny(), v);
  ASSERT_EQ(b.ranked.size(), 5u);
  // 0.50001 ties 0.5 at 4 decimals and wins on interventions/km; a and c tie fully: by name.
  const char* want[] = {"b", "d", "a", "c", "e"};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(b.ranked[i].who.name, want[i]) << i;
  ASSERT_EQ(b.rejected.size(), 1u);
  EXPECT_EQ(b.rejected[0].who.name, "zz");
}

TEST(Leaderboard, MarkdownListsRankedEntriesInOrderAndFlagsRejected) {
  TempDir dir;
  std::vector<Entry> v = {read_results(write_results(dir, "worse", tiny(), 2, 0), tiny()),
                          read_results(write_results(dir, "better", tiny(), 0, 0), tiny())};
  drive::Suite v2 = tiny();
  v2.version = 2;
  v.push_back(read_results(write_results(dir, "alien", v2, 0, 0), tiny()));
  const std::string md = leaderboard_markdown(build_leaderboard(tiny(), v));
  const auto p1 = md.find("| 1 | better |"), p2 = md.find("| 2 | worse |");
  ASSERT_NE(p1, std::string::npos) << md;
  ASSERT_NE(p2, std::string::npos) << md;
  EXPECT_LT(p1, p2);
  EXPECT_NE(md.find("REJECTED"), std::string::npos);
  EXPECT_NE(md.find("alien"), std::string::npos);
  EXPECT_NE(md.find(drive::suite_hash(tiny())), std::string::npos);
}

// A suite of 40 one-condition episodes and results where episode i has interventions[i].
drive::Suite forty() {
  drive::Suite s = tiny();
  s.conditions.resize(1);
  s.conditions[0].seeds.clear();
  for (std::uint64_t k = 1; k <= 40; ++k) s.conditions[0].seeds.push_back(k);
  return s;
}

Entry forty_entry(const TempDir& dir, const std::string& name, int bad_episodes) {
  const drive::Suite s = forty();
  auto outcomes = synthetic_outcomes(s, 0, 0);
  for (int i = 0; i < bad_episodes; ++i) {
    auto& m = outcomes[static_cast<std::size_t>(i)].result.metrics;
    m.interventions = 2;
    m.first_intervention_m = 30.0 + i;
  }
  const std::string path = dir / (name + ".json");
  write_text(path, results_json(s, {name, "expert", "", ""}, outcomes, 1, "2026-01-01T00:00:00Z"));
  return read_results(path, s);
}

// Issue 16, item 6: every figure gets a seeded bootstrap interval, and the ranking says which
// entries cannot be told apart (paired over the shared episodes).
TEST(Leaderboard, IntervalsAndRankRangesShowWhatCannotBeToldApart) {
  TempDir dir;
  // clear: 2 bad episodes of 40; close1/close2: 30 and 31 bad (one episode apart).
  const std::vector<Entry> v = {forty_entry(dir, "close2", 31), forty_entry(dir, "clear", 2),
                                forty_entry(dir, "close1", 30)};
  for (const auto& e : v) ASSERT_TRUE(e.accepted()) << e.problems.front();
  const Leaderboard b = build_leaderboard(forty(), v);
  ASSERT_EQ(b.ranked.size(), 3u);
  EXPECT_EQ(b.ranked[0].who.name, "clear");
  ASSERT_EQ(b.ranks.size(), 3u);
  EXPECT_EQ(rank_text(b.ranks[0]), "1");
  EXPECT_EQ(rank_text(b.ranks[1]), "2\u20133");
  EXPECT_EQ(rank_text(b.ranks[2]), "2\u20133");
  // The first intervention's mean: 38 of 40 censored at 150 m (the episode length, the
  // horizon), 2 at 30 and 31 m.
  const drive::Interval& fim = b.intervals[0][5];
  EXPECT_NEAR(fim.value, (38 * 150.0 + 30 + 31) / 40, 1e-9);
  EXPECT_LT(fim.low, fim.value);
  EXPECT_DOUBLE_EQ(fim.high, 150.0);
  const std::string md = leaderboard_markdown(b);
  EXPECT_NE(md.find("| 2\u20133 | 2 | close1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("close1 \u2212 close2"), std::string::npos) << md;
  EXPECT_NE(md.find("**cannot be told apart**"), std::string::npos) << md;
  EXPECT_NE(md.find("clear \u2212 close1"), std::string::npos) << md;
  EXPECT_NE(md.find("2000 resamples, seed 16"), std::string::npos) << md;
  // Same inputs, same bytes (both pages).
  const Leaderboard again = build_leaderboard(forty(), v);
  EXPECT_EQ(md, leaderboard_markdown(again));
  EXPECT_EQ(leaderboard_html(b), leaderboard_html(again));
  EXPECT_NE(leaderboard_json(b).find("\"rank_text\":\"2\\u20133\""), std::string::npos);
}

// Issue 19, item 10: metric ranges were not checked, so a results file with -3 collisions
// (and a results hash made right, which anyone can do) ranked first with a Driving Score of
// 2.81. It is rejected, naming the file and the field.
TEST(LeaderboardCommand, ANegativeCountIsRejectedNamingTheFileAndTheField) {
  TempDir dir;
  const std::string good = write_results(dir, "good", tiny(), 1, 0);
  const std::string bad = write_results(dir, "negative", tiny(), 0, -3);
  const std::string cmd = alvinn::testing::alvinn_binary() + " leaderboard --suite test-tiny-v1 " +
                          good + " " + bad + " --out " + (dir / "board") + " > " + (dir / "log") +
                          " 2>&1";
  EXPECT_EQ(alvinn::testing::run_shell(cmd), 1);
  const std::string log = read_text(dir / "log");
  EXPECT_NE(log.find("REJECTED " + bad), std::string::npos) << log;
  EXPECT_NE(log.find("episodes[0].metrics.collisions: -3"), std::string::npos) << log;
  const std::string md = read_text(dir / "board/leaderboard.md");
  EXPECT_NE(md.find("| 1 | good |"), std::string::npos) << md;
  EXPECT_EQ(md.find("| 1 | negative |"), std::string::npos) << md;
}

// Issue 19, item 10: a `<script>` entry name was escaped in index.html but raw in
// leaderboard.md.
TEST(LeaderboardCommand, EntryNamesAreEscapedInTheMarkdownPageToo) {
  TempDir dir;
  const std::string name = "<script>alert(1)</script> *bold* [link](x) `code` | cell";
  const std::string path = dir / "odd.json";
  write_text(path, results_json(tiny(), {name, "expert", "", ""}, synthetic_outcomes(tiny(), 0, 0),
                                1, "2026-01-01T00:00:00Z"));
  const std::string cmd = alvinn::testing::alvinn_binary() + " leaderboard --suite test-tiny-v1 " +
                          path + " --out " + (dir / "board") + " > " + (dir / "log") + " 2>&1";
  ASSERT_EQ(alvinn::testing::run_shell(cmd), 0) << read_text(dir / "log");
  const std::string md = read_text(dir / "board/leaderboard.md");
  EXPECT_EQ(md.find("<script"), std::string::npos) << md;
  EXPECT_NE(md.find("&lt;script&gt;"), std::string::npos) << md;
  EXPECT_EQ(md.find("*bold*"), std::string::npos) << md;
  EXPECT_EQ(md.find("[link]"), std::string::npos) << md;
  EXPECT_EQ(md.find("`code`"), std::string::npos) << md;
  EXPECT_NE(md.find("\\| cell"), std::string::npos) << md;
}

// Issue 19, item 11: an output folder the leaderboard cannot make came out as "unexpected
// error" (exit 2, a std::filesystem message). It is an error naming the folder, before any
// results file is read.
TEST(LeaderboardCommand, AnOutputFolderThatCannotBeMadeIsAnErrorNamingIt) {
  TempDir dir;
  const std::string good = write_results(dir, "good", tiny(), 1, 0);
  write_text(dir / "file", "a file, not a folder\n");
  for (const std::string& out : {dir / "file/board", std::string("/proc/alvinn-test/board")}) {
    const std::string cmd = alvinn::testing::alvinn_binary() + " leaderboard --suite test-tiny-v1 " +
                            good + " --out " + out + " > " + (dir / "log") + " 2>&1";
    EXPECT_EQ(alvinn::testing::run_shell(cmd), 1) << out;
    const std::string log = read_text(dir / "log");
    EXPECT_NE(log.find(out), std::string::npos) << log;
    EXPECT_EQ(log.find("unexpected"), std::string::npos) << log;
  }
}

TEST(LeaderboardCommand, FlagsTamperedFileAndExitsNonZero) {
  TempDir dir;
  const std::string good = write_results(dir, "good", tiny(), 0, 0);
  const std::string bad = write_results(dir, "tampered", tiny(), 3, 0);
  std::string text = read_text(bad);
  const auto pos = text.find("\"collisions\": 0");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 15, "\"collisions\": 1");
  write_text(bad, text);
  const std::string cmd = alvinn::testing::alvinn_binary() + " leaderboard --suite test-tiny-v1 " +
                          good + " " + bad + " --out " + (dir / "board") + " > " + (dir / "log") +
                          " 2>&1";
  EXPECT_EQ(alvinn::testing::run_shell(cmd), 1);
  const std::string log = read_text(dir / "log");
  EXPECT_NE(log.find("REJECTED"), std::string::npos) << log;
  EXPECT_NE(log.find("tampered.json"), std::string::npos) << log;
  const std::string md = read_text(dir / "board/leaderboard.md");
  EXPECT_NE(md.find("| 1 | good |"), std::string::npos) << md;
  EXPECT_NE(md.find("REJECTED"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "board/index.html"));
}

}  // namespace
}  // namespace alvinn::tools::leaderboard
