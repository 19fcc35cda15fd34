// A DAgger run's report: charts drawn by real gnuplot (PNG read back with OpenCV, SVG with
// whole-number iteration ticks and headroom above a line at the maximum), and report.html
// loaded in real headless Chromium: no console errors, nothing fetched, tables and charts
// shown, and the same content as report.md.

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>
#include <string>

#include "common/error.h"
#include "tests/tools/suite_test_util.h"
#include "tools/report/dagger_report.h"
#include "tools/report/line_chart.h"
#include "tools/report/report_doc.h"

namespace alvinn::tools {
namespace {

using alvinn::testing::read_text;
using alvinn::testing::run_shell;
using alvinn::testing::TempDir;
using alvinn::testing::write_text;

// The texts of the SVG's <text> elements (gnuplot writes tick labels as such).
std::set<std::string> svg_texts(const std::string& svg) {
  std::set<std::string> out;
  const std::regex text("<text[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text); it != std::sregex_iterator();
       ++it) {
    std::string t = (*it)[1];
    while (!t.empty() && t.front() == ' ') t.erase(t.begin());
    while (!t.empty() && t.back() == ' ') t.pop_back();
    out.insert(t);
  }
  return out;
}

std::vector<ChartSeries> iteration_series() {
  ChartSeries dagger{"DAgger cnn held-out", {0, 1, 2, 3}, {80, 95, 100, 100}, 0x1f77b4};
  ChartSeries bc{"BC held-out (same labels)", {0, 3}, {100, 100}, 0xd62728, true, false};
  return {dagger, bc};
}

TEST(ReportChart, GnuplotDrawsPngAndSvgWithWholeIterationTicks) {
  TempDir dir;
  ChartSpec spec;
  spec.title = "Autonomy vs DAgger iteration";
  spec.x_label = "iteration";
  spec.y_label = "autonomy [%]";
  spec.y_from_zero = false;
  spec.integer_x = true;
  const std::string png = dir / "a.png", svg = dir / "a.svg";
  write_line_chart(png, spec, iteration_series(), svg);
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 450);
  const std::set<std::string> texts = svg_texts(read_text(svg));
  for (const char* t : {"0", "1", "2", "3", "iteration", "autonomy [%]",
                        "Autonomy vs DAgger iteration", "BC held-out (same labels)"})
    EXPECT_TRUE(texts.count(t)) << t;
  for (const char* t : {"0.5", "1.5", "2.5"}) EXPECT_FALSE(texts.count(t)) << t;
  // Headroom: the lines at 100 % are inside the frame, not on its edge.
  const auto [y0, y1] = chart_y_range(spec, iteration_series());
  EXPECT_LT(y0, 80.0);
  EXPECT_GT(y1, 100.0);
  ChartSpec from_zero;
  EXPECT_EQ(chart_y_range(from_zero, iteration_series()).first, 0.0);
  // Nothing is left beside the charts but the charts.
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    names.insert(e.path().filename());
  EXPECT_EQ(names, (std::set<std::string>{"a.png", "a.svg"}));
}

TEST(ReportChart, TitlesWithQuotesAndBackslashesAreDrawnAsWritten) {
  TempDir dir;
  ChartSpec spec;
  spec.title = "a \"quoted\" title with \\ and _under_ and ^caret";
  write_line_chart(dir / "q.png", spec, iteration_series(), dir / "q.svg");
  const std::string svg = read_text(dir / "q.svg");
  EXPECT_NE(svg.find("<text>a \"quoted\" title with \\ and _under_ and ^caret</text>"),
            std::string::npos)
      << svg.substr(0, 3000);
}

TEST(ReportChart, AnUnwritableFolderIsAnErrorNamingThePath) {
  EXPECT_THROW(write_line_chart("/proc/no-such/x.png", ChartSpec{}, iteration_series()),
               alvinn::Error);
}

TEST(ReportHtml, LoadsInHeadlessChromiumSelfContainedWithTheMarkdownsContent) {
  TempDir dir;
  ChartSpec spec;
  spec.integer_x = true;
  write_line_chart(dir / "c.png", spec, iteration_series(), dir / "c.svg");
  ReportDoc doc;
  doc.heading("DAgger run report", 1);
  doc.paragraph("Learner `cnn`, **best** iteration 2 <b>not bold</b> & more.");
  doc.list({"target one: met", "target two: **missed**"});
  doc.table({{"policy", "int/km"}, {{"BC", "9.99"}, {"DAgger cnn", "0.00"}}});
  doc.chart("interventions per km", "c.png", "c.svg");
  doc.pre("fixed  width\n");
  const std::string md = doc.markdown();
  EXPECT_NE(md.find("| BC | 9.99 |"), std::string::npos) << md;
  EXPECT_NE(md.find("![interventions per km](c.png)"), std::string::npos) << md;
  const std::string html_path = dir / "report.html";
  write_text(html_path, doc.html("DAgger run report", dir.path()));
  const std::string page = read_text(html_path);
  EXPECT_EQ(page.find("src="), std::string::npos);
  EXPECT_EQ(page.find("https:"), std::string::npos);
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_NE(page.find("&lt;b&gt;not bold&lt;/b&gt; &amp; more"), std::string::npos);

  std::string log;
  int code = -1;
  const std::string dom = alvinn::testing::chromium_dump_dom(dir.path(), html_path, log, code);
  ASSERT_EQ(code, 0) << log;
  EXPECT_EQ(log.find("CONSOLE"), std::string::npos) << log;
  EXPECT_NE(dom.find("<strong>best</strong>"), std::string::npos);
  EXPECT_NE(dom.find("<code>cnn</code>"), std::string::npos);
  EXPECT_NE(dom.find("<td class=\"num\">9.99</td>"), std::string::npos) << dom.substr(0, 3000);
  EXPECT_NE(dom.find("<svg"), std::string::npos);
  EXPECT_NE(dom.find("<li>target two: <strong>missed</strong></li>"), std::string::npos);
}

// A policy whose `events` of 4 episodes (1 km each) had their first intervention at 200 m
// steps (200, 400, ...), the others none.
drive::PolicyResult policy(const std::string& name, int events) {
  drive::PolicyResult p;
  p.name = name;
  for (drive::EvalSummary* e : {&p.validation, &p.heldout}) {
    drive::ScenarioEval sc;
    sc.scenario = "oval";
    for (int i = 0; i < 4; ++i) {
      drive::EpisodeMetrics m;
      m.distance_m = 1000;
      m.elapsed_s = 100;
      if (i < events) {
        m.interventions = 1;
        m.first_intervention_m = 200.0 * (i + 1);
      }
      sc.episodes.push_back(m);
      sc.seeds.push_back(static_cast<std::uint64_t>(i));
    }
    e->scenarios.push_back(sc);
  }
  return p;
}

// Held-out sets are charted and tabled one by one, never pooled (issue 16 item 4).
TEST(ReportSurvival, EachHeldOutSetGetsItsOwnChartAndRows) {
  TempDir dir;
  drive::DaggerConfig c;
  c.eval_length_m = 1000;
  drive::DaggerSummary s;
  drive::PolicyResult p = policy("BC", 4);
  drive::ScenarioEval other = p.heldout.scenarios.front();
  p.heldout.scenarios.front().set = "seeds";
  other.set = "unseen family";
  for (auto& m : other.episodes) {  // no intervention in this set
    m.interventions = 0;
    m.first_intervention_m = -1;
  }
  p.heldout.scenarios.push_back(other);
  s.policies = {p};
  write_survival_charts(dir.path(), c, s);
  EXPECT_GT(std::filesystem::file_size(dir / "dagger_survival_seeds.png"), 1000u);
  EXPECT_GT(std::filesystem::file_size(dir / "dagger_survival_unseen_family.svg"), 1000u);
  EXPECT_GT(std::filesystem::file_size(dir / "dagger_survival_validation.png"), 1000u);
  const ReportTable t = first_intervention_table(s, 1000);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[1][1], "held-out seeds");
  EXPECT_EQ(t.rows[1][4], "500");
  EXPECT_EQ(t.rows[2][1], "held-out unseen family");
  EXPECT_EQ(t.rows[2][4], "1000");
}

// Issue 16, item 5: the survival chart of the distance to the first intervention, per policy.
TEST(ReportSurvival, TheChartsAreWrittenAndTheTableHasTheKaplanMeierMeans) {
  TempDir dir;
  drive::DaggerConfig c;
  c.eval_length_m = 1000;
  drive::DaggerSummary s;
  s.policies = {policy("BC", 4), policy("BC + recovery", 2), policy("DAgger cnn", 0)};
  write_survival_charts(dir.path(), c, s);
  for (const char* f : {"dagger_survival.png", "dagger_survival.svg",
                        "dagger_survival_validation.png", "dagger_survival_validation.svg"}) {
    EXPECT_GT(std::filesystem::file_size(dir / f), 1000u) << f;
  }
  const cv::Mat png = cv::imread(dir / "dagger_survival.png");
  EXPECT_FALSE(png.empty());
  const auto texts = svg_texts(read_text(dir / "dagger_survival.svg"));
  EXPECT_TRUE(texts.count("BC + recovery"))
      << read_text(dir / "dagger_survival.svg").substr(0, 500);
  EXPECT_TRUE(texts.count("DAgger cnn"));

  // BC: events at 200..800, no censoring: mean 500, median 400 (S = 1/2 after the second).
  // BC + recovery: 200, 400 then 2 censored at 1000: 200 + 200*0.75 + 600*0.5 = 650.
  // DAgger: none, the whole 1000 m.
  const ReportTable t = first_intervention_table(s, 1000);
  ASSERT_EQ(t.rows.size(), 6u);
  EXPECT_EQ(t.rows[1],
            (std::vector<std::string>{"BC", "held-out", "4", "4", "500", "400", "500", "0"}));
  EXPECT_EQ(t.rows[3][4], "650");
  EXPECT_EQ(t.rows[3][6], "650");
  EXPECT_EQ(t.rows[5][4], "1000");
  EXPECT_EQ(t.rows[5][5], "—");

  // The step line: starts at 100 %, drops at each event, runs on to the horizon.
  const auto series =
      survival_series("BC + recovery", evaluation_survival(s.policies[1].heldout, 1000), 0);
  EXPECT_EQ(series.x, (std::vector<double>{0, 0.2, 0.2, 0.4, 0.4, 1.0}));
  EXPECT_EQ(series.y, (std::vector<double>{100, 100, 75, 75, 50, 50}));
}

}  // namespace
}  // namespace alvinn::tools
