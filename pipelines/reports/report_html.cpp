// The report page as HTML (report.html beside report.md): the small Markdown subset the report
// kinds write — headings, paragraphs, tables, lists, **bold**, `code`, _italic_ and pictures —
// turned into one self-contained page.  A picture ![alt](report/NAME.png) becomes the inline SVG
// report/NAME.svg when gnuplot drew it, and a note saying it was not drawn otherwise; nothing is
// fetched from elsewhere, so the page can be mailed or archived alone.
#include <fmt/core.h>

#include <fstream>
#include <sstream>
#include <vector>

#include "formats/text_file.hpp"
#include "pipelines/reports/report_kinds.hpp"

namespace explica::pipelines {
namespace {

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else out += c;
  }
  return out;
}

// Replaces pairs of `marker` by <tag>..</tag>.
std::string pairs(const std::string& text, const std::string& marker, const std::string& tag) {
  std::string out;
  std::size_t at = 0;
  while (true) {
    const auto open = text.find(marker, at);
    if (open == std::string::npos) break;
    const auto close = text.find(marker, open + marker.size());
    if (close == std::string::npos) break;
    out += text.substr(at, open - at) + "<" + tag + ">" + text.substr(open + marker.size(), close - open - marker.size()) +
           "</" + tag + ">";
    at = close + marker.size();
  }
  return out + text.substr(at);
}

std::string inline_markup(const std::string& raw) {
  std::string text = pairs(pairs(escape(raw), "`", "code"), "**", "strong");
  if (text.size() > 2 && text.rfind("_(", 0) == 0 && text.back() == '_') text = "<em>" + text.substr(1, text.size() - 2) + "</em>";
  // [label](target) links (the SVG links beside pictures).
  std::string out;
  std::size_t at = 0;
  while (true) {
    const auto open = text.find('[', at);
    const auto mid = open == std::string::npos ? open : text.find("](", open);
    const auto close = mid == std::string::npos ? mid : text.find(')', mid);
    if (close == std::string::npos) break;
    out += text.substr(at, open - at) + "<a href=\"" + text.substr(mid + 2, close - mid - 2) + "\">" +
           text.substr(open + 1, mid - open - 1) + "</a>";
    at = close + 1;
  }
  return out + text.substr(at);
}

std::string svg_of(const std::filesystem::path& file) {
  std::string svg;
  try {  // a plot the report wrote: none (or not a file) leaves the figure out
    svg = formats::read_text_file(file.string(), "SVG plot");
  } catch (const formats::TextFileError&) {
    return {};
  }
  const auto start = svg.find("<svg");
  return start == std::string::npos ? std::string() : svg.substr(start);
}

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::size_t at = row.find('|');
  while (at != std::string::npos) {
    const auto next = row.find('|', at + 1);
    if (next == std::string::npos) break;
    std::string cell = row.substr(at + 1, next - at - 1);
    const auto first = cell.find_first_not_of(' '), last = cell.find_last_not_of(' ');
    out.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    at = next;
  }
  return out;
}

}  // namespace

std::string markdown_page_to_html(const std::string& markdown, const std::filesystem::path& page_directory,
                                  const std::string& title) {
  std::vector<std::string> lines;
  {
    std::istringstream in(markdown);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + escape(title) +
                     "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em}"
                     "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;"
                     "text-align:right}th{background:#eee}td:first-child,th:first-child{text-align:left}"
                     "svg{max-width:100%;height:auto}.missing{color:#a00}</style>\n</head>\n<body>\n";
  std::string paragraph;
  const auto flush = [&] {
    if (!paragraph.empty()) html += "<p>" + inline_markup(paragraph) + "</p>\n";
    paragraph.clear();
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    if (line.empty()) {
      flush();
    } else if (line[0] == '#') {
      flush();
      std::size_t level = line.find_first_not_of('#');
      html += fmt::format("<h{0}>{1}</h{0}>\n", level, inline_markup(line.substr(level + 1)));
    } else if (line[0] == '|') {
      flush();
      html += "<table>\n";
      bool header = i + 1 < lines.size() && lines[i + 1].rfind("|---", 0) == 0;
      for (; i < lines.size() && !lines[i].empty() && lines[i][0] == '|'; ++i) {
        if (lines[i].rfind("|---", 0) == 0) continue;
        html += "<tr>";
        for (const auto& cell : cells(lines[i])) html += (header ? "<th>" : "<td>") + inline_markup(cell) + (header ? "</th>" : "</td>");
        html += "</tr>\n";
        header = false;
      }
      --i;
      html += "</table>\n";
    } else if (line.rfind("- ", 0) == 0) {
      flush();
      html += "<ul>\n";
      for (; i < lines.size() && lines[i].rfind("- ", 0) == 0; ++i) html += "<li>" + inline_markup(lines[i].substr(2)) + "</li>\n";
      --i;
      html += "</ul>\n";
    } else if (line.rfind("![", 0) == 0) {
      flush();
      const auto open = line.find("](");
      const auto close = line.find(')', open);
      std::filesystem::path picture = line.substr(open + 2, close - open - 2);
      picture.replace_extension(".svg");
      const std::string svg = svg_of(page_directory / picture);
      html += svg.empty() ? "<p class=\"missing\">(figure " + escape(picture.string()) +
                                " not drawn: gnuplot is not installed or failed)</p>\n"
                          : "<figure>\n" + svg + "\n</figure>\n";
    } else if (line.rfind("_(plot not drawn", 0) == 0) {
      flush();
      html += "<p class=\"missing\">(figure not drawn: gnuplot is not installed or failed; install gnuplot and rerun "
              "the report)</p>\n";
    } else {
      if (!paragraph.empty()) paragraph += ' ';
      paragraph += line;
    }
  }
  flush();
  return html + "</body>\n</html>\n";
}

}  // namespace explica::pipelines
