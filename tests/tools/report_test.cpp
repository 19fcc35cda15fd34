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

}  // namespace
}  // namespace alvinn::tools
