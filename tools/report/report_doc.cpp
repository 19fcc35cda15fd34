#include "tools/report/report_doc.h"

#include <sstream>
#include <utility>

#include "common/text_file.h"

namespace alvinn::tools {

namespace {

// Inline marks to HTML: **bold** and `code`, the rest escaped.
std::string inline_html(const std::string& text) {
  std::string out;
  bool bold = false, code = false;
  for (size_t i = 0; i < text.size(); ++i) {
    if (!code && text.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else if (text[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else {
      out += html_escape(std::string(1, text[i]));
    }
  }
  if (code) out += "</code>";
  if (bold) out += "</strong>";
  return out;
}

// A cell that reads as a number is right-aligned.
bool numeric(const std::string& cell) {
  return !cell.empty() && cell.find_first_not_of("0123456789.-+% ") == std::string::npos &&
         cell.find_first_of("0123456789") != std::string::npos;
}

// The SVG file's <svg> element (gnuplot writes an XML declaration and a DOCTYPE first).
std::string svg_element(const std::filesystem::path& file) {
  const std::string text = read_text_file(file);
  const size_t at = text.find("<svg");
  return at == std::string::npos ? text : text.substr(at);
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void ReportDoc::heading(std::string text, int level) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kHeading;
  b.text = std::move(text);
  b.level = level;
  blocks_.push_back(std::move(b));
}
void ReportDoc::paragraph(std::string text) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kParagraph;
  b.text = std::move(text);
  blocks_.push_back(std::move(b));
}
void ReportDoc::list(std::vector<std::string> items) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kList;
  b.items = std::move(items);
  blocks_.push_back(std::move(b));
}
void ReportDoc::table(ReportTable t) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kTable;
  b.table = std::move(t);
  blocks_.push_back(std::move(b));
}
void ReportDoc::chart(std::string alt, std::string png, std::string svg) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kChart;
  b.text = std::move(alt);
  b.png = std::move(png);
  b.svg = std::move(svg);
  blocks_.push_back(std::move(b));
}
void ReportDoc::pre(std::string text) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kPre;
  b.text = std::move(text);
  blocks_.push_back(std::move(b));
}

std::string ReportDoc::markdown() const {
  std::ostringstream md;
  for (const ReportBlock& b : blocks_) {
    switch (b.kind) {
      case ReportBlock::Kind::kHeading:
        md << std::string(b.level, '#') << " " << b.text;
        break;
      case ReportBlock::Kind::kParagraph:
        md << b.text;
        break;
      case ReportBlock::Kind::kList:
        for (size_t i = 0; i < b.items.size(); ++i) md << (i ? "\n" : "") << "- " << b.items[i];
        break;
      case ReportBlock::Kind::kTable: {
        auto row = [&](const std::vector<std::string>& cells) {
          md << "|";
          for (const auto& c : cells) md << " " << c << " |";
          md << "\n";
        };
        row(b.table.header);
        md << "|";
        for (size_t i = 0; i < b.table.header.size(); ++i) md << "---|";
        md << "\n";
        for (const auto& r : b.table.rows) row(r);
        break;
      }
      case ReportBlock::Kind::kChart:
        md << "![" << b.text << "](" << b.png << ")";
        break;
      case ReportBlock::Kind::kPre:
        md << "```\n" << b.text << "```";
        break;
    }
    md << "\n\n";
  }
  return md.str();
}

std::string ReportDoc::html(const std::string& title, const std::filesystem::path& dir) const {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << html_escape(title) << "</title>\n<style>\n"
    << "body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px;"
       " padding: 0 1em; color: #222; line-height: 1.45; }\n"
    << "table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }\n"
    << "th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; }\n"
    << "th { background: #f3f3f3; } td.num { text-align: right;"
       " font-variant-numeric: tabular-nums; }\n"
    << "figure { margin: 1em 0; } figure svg { max-width: 100%; height: auto; }\n"
    << "figcaption { color: #555; font-size: 0.9em; }\n"
    << "pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; }\n"
    << "</style>\n</head>\n<body>\n";
  for (const ReportBlock& b : blocks_) {
    switch (b.kind) {
      case ReportBlock::Kind::kHeading:
        h << "<h" << b.level << ">" << inline_html(b.text) << "</h" << b.level << ">\n";
        break;
      case ReportBlock::Kind::kParagraph:
        h << "<p>" << inline_html(b.text) << "</p>\n";
        break;
      case ReportBlock::Kind::kList:
        h << "<ul>\n";
        for (const auto& i : b.items) h << "<li>" << inline_html(i) << "</li>\n";
        h << "</ul>\n";
        break;
      case ReportBlock::Kind::kTable:
        h << "<table>\n<thead><tr>";
        for (const auto& c : b.table.header) h << "<th>" << inline_html(c) << "</th>";
        h << "</tr></thead>\n<tbody>\n";
        for (const auto& r : b.table.rows) {
          h << "<tr>";
          for (const auto& c : r)
            h << (numeric(c) ? "<td class=\"num\">" : "<td>") << inline_html(c) << "</td>";
          h << "</tr>\n";
        }
        h << "</tbody>\n</table>\n";
        break;
      case ReportBlock::Kind::kChart:
        h << "<figure>\n"
          << svg_element(dir / b.svg) << "\n<figcaption>" << inline_html(b.text)
          << " (also <a href=\"" << html_escape(b.png)
          << "\">as PNG</a>)</figcaption>\n</figure>\n";
        break;
      case ReportBlock::Kind::kPre:
        h << "<pre>" << html_escape(b.text) << "</pre>\n";
        break;
    }
  }
  h << "</body>\n</html>\n";
  return h.str();
}

}  // namespace alvinn::tools
