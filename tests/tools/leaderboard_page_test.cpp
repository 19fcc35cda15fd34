// The HTML page in real headless Chromium: it must load with no console errors, render every
// ranked entry in rank order, flag rejected files, and need no network.

#include <gtest/gtest.h>

#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "tests/tools/suite_test_util.h"
#include "tools/leaderboard/board.h"
#include "tools/leaderboard/results.h"

namespace alvinn::tools::leaderboard {
namespace {

using alvinn::testing::read_text;
using alvinn::testing::run_shell;
using alvinn::testing::TempDir;
using alvinn::testing::write_text;

std::string unescape(std::string s) {
  const std::pair<const char*, const char*> table[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}};
  for (const auto& [from, to] : table) {
    for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + 1)) {
      s.replace(p, std::string(from).size(), to);
    }
  }
  return s;
}

// Loads `html` in headless Chromium; returns the DOM after the page's scripts ran and puts
// Chromium's log (console messages included) into `log`.
std::string dump_dom(const TempDir& dir, const std::string& html, std::string& log) {
  int code = -1;
  const std::string dom = alvinn::testing::chromium_dump_dom(dir.path(), html, log, code);
  EXPECT_EQ(code, 0) << log;
  return dom;
}

TEST(LeaderboardPage, LoadsInHeadlessChromiumWithoutErrorsAndShowsEntriesInRankOrder) {
  TempDir dir;
  const drive::Suite suite = drive::resolve_suite("test-tiny-v1");
  // Names that would break a page that pasted data into HTML or a script unescaped.
  const std::vector<std::pair<std::string, int>> who = {{"BC-MLP", 3},
                                                        {"expert", 0},
                                                        {"DAgger-CNN </script><b>x", 1},
                                                        {"A&B \"quoted\"", 2},
                                                        {"BC-CNN", 5}};
  std::vector<std::string> files;
  for (const auto& [name, interventions] : who) {
    const std::string f = dir / ("r" + std::to_string(files.size()) + ".json");
    write_text(f, results_json(suite, {name, "model", "m.alv", "0123456789abcdef"},
                               alvinn::testing::synthetic_outcomes(suite, interventions, 0), 2,
                               "2026-01-01T00:00:00Z"));
    files.push_back(f);
  }
  drive::Suite other = suite;
  other.version = 9;
  write_text(dir / "alien.json", results_json(other, {"alien", "expert", "", ""},
                                              alvinn::testing::synthetic_outcomes(other, 0, 0), 1,
                                              "2026-01-01T00:00:00Z"));
  files.push_back(dir / "alien.json");

  std::vector<Entry> entries;
  for (const auto& f : files) entries.push_back(read_results(f, suite));
  const Leaderboard board = build_leaderboard(suite, entries);
  ASSERT_EQ(board.ranked.size(), who.size());
  const std::string html = dir / "index.html";
  write_text(html, leaderboard_html(board));

  // Self-contained: nothing is fetched (the only URL is the SVG namespace name).
  const std::string page = read_text(html);
  EXPECT_EQ(page.find("src="), std::string::npos);
  EXPECT_EQ(page.find("href="), std::string::npos);
  EXPECT_EQ(page.find("https:"), std::string::npos);

  std::string log;
  const std::string dom = dump_dom(dir, html, log);
  EXPECT_NE(dom.find("data-ready=\"ok\""), std::string::npos) << dom.substr(0, 2000);
  EXPECT_EQ(dom.find("data-error=\""), std::string::npos) << dom.substr(0, 2000);
  EXPECT_EQ(log.find("CONSOLE"), std::string::npos) << log;
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;

  const std::regex row("<tr data-rank=\"([0-9]+)\" data-name=\"([^\"]*)\">");
  std::vector<std::pair<int, std::string>> shown;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), row); it != std::sregex_iterator();
       ++it) {
    shown.emplace_back(std::stoi((*it)[1]), unescape((*it)[2]));
  }
  // Fewer interventions, higher Driving Score: expert, DAgger, BC-MLP... in that order.
  const std::vector<std::string> want = {"expert", "DAgger-CNN </script><b>x", "A&B \"quoted\"",
                                         "BC-MLP", "BC-CNN"};
  ASSERT_EQ(shown.size(), want.size()) << dom.substr(0, 3000);
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(shown[i].first, static_cast<int>(i + 1));
    EXPECT_EQ(shown[i].second, want[i]);
    EXPECT_EQ(board.ranked[i].who.name, want[i]);
  }
  // The ranking table fits the page in a 1280-px window (its last columns used to scroll off).
  std::smatch right, body;
  ASSERT_TRUE(std::regex_search(dom, right, std::regex("data-ranking-right=\"([0-9]+)\"")));
  ASSERT_TRUE(std::regex_search(dom, body, std::regex("data-body-right=\"([0-9]+)\"")));
  EXPECT_LE(std::stoi(right[1]), std::stoi(body[1]));
  EXPECT_LE(std::stoi(body[1]), 1280);
  // The rejected file is flagged on the page, and the charts and breakdown were drawn.
  EXPECT_NE(dom.find("id=\"rejected\""), std::string::npos);
  EXPECT_NE(dom.find("REJECTED"), std::string::npos);
  EXPECT_NE(dom.find("alien.json"), std::string::npos);
  EXPECT_NE(dom.find("<svg"), std::string::npos);
  EXPECT_NE(dom.find("<rect"), std::string::npos);
  EXPECT_EQ(dom.find("<b>x</b>"), std::string::npos) << "a name was injected as markup";
  // Issue 16, item 6: intervals under the figures and each neighbour pair's verdict, once.
  EXPECT_NE(dom.find("<span class=\"ci\">["), std::string::npos);
  const std::regex pair("<li( class=\"tied\")?>[^<]*Driving Score [^<]*told apart</li>");
  const auto pairs = std::distance(std::sregex_iterator(dom.begin(), dom.end(), pair),
                                   std::sregex_iterator());
  EXPECT_EQ(pairs, static_cast<long>(want.size()) - 1) << dom.substr(0, 4000);
}

}  // namespace
}  // namespace alvinn::tools::leaderboard
