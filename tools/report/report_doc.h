#pragma once
// A report as a short list of blocks (headings, paragraphs, lists, tables, charts, fixed-width
// text), written once and rendered twice: Markdown (report.md) and a self-contained HTML page
// (report.html, the charts' SVG inlined, no scripts, no outside requests). Inline marks in
// text: **bold** and `code`.

#include <filesystem>
#include <string>
#include <vector>

namespace alvinn::tools {

struct ReportTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct ReportBlock {
  enum class Kind { kHeading, kParagraph, kList, kTable, kChart, kPre } kind = Kind::kParagraph;
  std::string text;                // heading, paragraph, pre; chart: alt text
  int level = 2;                   // heading level
  std::vector<std::string> items;  // list
  ReportTable table;
  std::string png, svg;  // chart files, relative to the report's folder
};

class ReportDoc {
 public:
  void heading(std::string text, int level = 2);
  void paragraph(std::string text);
  void list(std::vector<std::string> items);
  void table(ReportTable t);
  void chart(std::string alt, std::string png, std::string svg);
  void pre(std::string text);

  std::string markdown() const;
  // `dir` is where the chart files are (their SVG is read and inlined). Throws alvinn::Error
  // naming an SVG file that cannot be read.
  std::string html(const std::string& title, const std::filesystem::path& dir) const;

 private:
  std::vector<ReportBlock> blocks_;
};

// `text` with &, <, > and " escaped for HTML.
std::string html_escape(const std::string& text);

}  // namespace alvinn::tools
