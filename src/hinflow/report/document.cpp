#include "hinflow/report/document.hpp"

#include <algorithm>
#include <cctype>

namespace hinflow::report {

struct Document::Block {
  Kind kind;
  int level = 0;           // heading
  std::ostringstream text; // heading, paragraph, code
  std::string language, label;  // code
  std::string path, caption;    // figure
  List list;
  Table table;
};

Document::Block& Document::add(Kind kind) {
  blocks_.push_back(std::make_shared<Block>());
  blocks_.back()->kind = kind;
  return *blocks_.back();
}

std::ostream& Document::List::item(int depth) {
  items_.emplace_back();
  items_.back().depth = depth;
  return items_.back().text;
}

std::ostream& Document::heading(int level) {
  auto& b = add(Kind::heading);
  b.level = level;
  return b.text;
}

std::ostream& Document::paragraph() { return add(Kind::paragraph).text; }

Document::List& Document::list() { return add(Kind::list).list; }

Document::Table& Document::table(std::vector<std::string> header) {
  auto& t = add(Kind::table).table;
  t.header = std::move(header);
  return t;
}

std::ostream& Document::code(const std::string& language, const std::string& label) {
  auto& b = add(Kind::code);
  b.language = language;
  b.label = label;
  return b.text;
}

void Document::figure(const std::string& path, const std::string& caption) {
  auto& b = add(Kind::figure);
  b.path = path;
  b.caption = caption;
}

void Document::append(const Document& other) {
  blocks_.insert(blocks_.end(), other.blocks_.begin(), other.blocks_.end());
}

namespace {

std::string md_row(const std::vector<std::string>& cells) {
  std::string r = "|";
  for (const auto& c : cells) r += c.empty() ? " |" : " " + c + " |";
  return r + "\n";
}

}  // namespace

std::string Document::markdown() const {
  std::string md;
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    const Block& b = *blocks_[i];
    switch (b.kind) {
      case Kind::heading:
        md += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text.str() + "\n\n";
        break;
      case Kind::paragraph:
        md += b.text.str() + "\n\n";
        break;
      case Kind::list:
        for (const auto& it : b.list.items_)
          md += std::string(2 * static_cast<std::size_t>(it.depth), ' ') + "- " + it.text.str() + "\n";
        if (!b.list.empty() && i + 1 < blocks_.size()) md += "\n";
        break;
      case Kind::table: {
        md += md_row(b.table.header) + "|";
        for (std::size_t c = 0; c < b.table.header.size(); ++c) md += "---|";
        md += "\n";
        for (const auto& r : b.table.rows) md += md_row(r);
        md += "\n";
        break;
      }
      case Kind::code:
        md += "```" + b.language + "\n" + b.text.str() + "\n```\n\n";
        break;
      case Kind::figure:
        break;
    }
  }
  return md;
}

std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string inline_html(const std::string& s) {
  std::string o;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] == '`') {
      const auto e = s.find('`', i + 1);
      if (e != std::string::npos) {
        o += "<code>" + html_escape(s.substr(i + 1, e - i - 1)) + "</code>";
        i = e + 1;
        continue;
      }
    } else if (s.compare(i, 2, "**") == 0) {
      const auto e = s.find("**", i + 2);
      if (e != std::string::npos) {
        o += "<strong>" + inline_html(s.substr(i + 2, e - i - 2)) + "</strong>";
        i = e + 2;
        continue;
      }
    } else if (s[i] == '[') {
      const auto close = s.find(']', i + 1);
      if (close != std::string::npos && close + 1 < s.size() && s[close + 1] == '(') {
        const auto end = s.find(')', close + 2);
        if (end != std::string::npos) {
          o += "<a href=\"" + html_escape(s.substr(close + 2, end - close - 2)) + "\">" +
               inline_html(s.substr(i + 1, close - i - 1)) + "</a>";
          i = end + 1;
          continue;
        }
      }
    }
    o += html_escape(std::string(1, s[i]));
    ++i;
  }
  return o;
}

std::string url_path(const std::string& path) {
  static const char* hex = "0123456789ABCDEF";
  std::string o;
  for (unsigned char c : path) {
    if (std::isalnum(c) != 0 || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      o += static_cast<char>(c);
    } else {
      o += '%';
      o += hex[c >> 4];
      o += hex[c & 15];
    }
  }
  return o;
}

namespace {

const char* const kStyle = R"(
:root { color-scheme: light; }
body { font: 15px/1.45 "DejaVu Sans", "Liberation Sans", Arial, sans-serif; color: #1d232a; background: #fff; margin: 0; }
main { max-width: 1180px; margin: 0 auto; padding: 1.2em 1.6em 4em; }
h1 { font-size: 1.7em; margin: 0.4em 0 0.2em; }
h2 { font-size: 1.3em; margin: 2em 0 0.6em; padding-bottom: 0.2em; border-bottom: 2px solid #d5dbe3; }
code { font: 0.92em "DejaVu Sans Mono", "Liberation Mono", monospace; background: #f1f3f6; padding: 0 0.2em; border-radius: 3px; }
a { color: #0b5cad; }
nav.toc { background: #f6f8fa; border: 1px solid #d5dbe3; border-radius: 6px; padding: 0.6em 1.2em; margin: 1em 0; }
nav.toc ol { margin: 0.3em 0; padding-left: 1.6em; columns: 2; column-gap: 2.5em; }
nav.toc .title { font-weight: bold; }
div.table { overflow-x: auto; margin: 0.6em 0 1em; }
table { border-collapse: collapse; font-size: 0.92em; }
th, td { border: 1px solid #d5dbe3; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #eef2f6; }
tbody tr:nth-child(even) { background: #f8fafc; }
details { margin: 0.6em 0; }
details summary { cursor: pointer; color: #3a4654; }
pre { background: #f6f8fa; border: 1px solid #d5dbe3; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
div.figures { display: grid; grid-template-columns: repeat(auto-fill, minmax(540px, 1fr)); gap: 1.2em; margin: 1em 0; }
figure { margin: 0; padding: 0.6em; border: 1px solid #d5dbe3; border-radius: 6px; background: #fff; }
figure img { display: block; max-width: 100%; height: auto; margin: 0 auto; }
figcaption { font-size: 0.9em; margin-top: 0.5em; color: #27313b; }
figcaption .file { display: block; font-weight: bold; margin-bottom: 0.2em; }
)";

// items (depth, text) as nested <ul>; a depth deeper than one below the item before is taken as one below it
void html_list(std::ostream& o, const std::vector<std::pair<int, std::string>>& items) {
  o << "<ul>";
  int cur = -1;  // depth of the open item, -1: none
  for (const auto& [depth_in, text] : items) {
    const int d = std::min(std::max(depth_in, 0), cur + 1);
    if (d > cur) {
      if (cur >= 0) o << "<ul>";
    } else {
      o << "</li>";
      for (; cur > d; --cur) o << "</ul></li>";
    }
    o << "<li>" << inline_html(text);
    cur = d;
  }
  if (cur >= 0) o << "</li>";
  for (; cur > 0; --cur) o << "</ul></li>";
  o << "</ul>\n";
}

}  // namespace

std::string Document::html(const std::string& title) const {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" << html_escape(title)
    << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n<main>\n";
  // level-2 headings: numbered anchors and the table of contents before the first of them
  std::vector<std::string> toc;
  for (const auto& b : blocks_)
    if (b->kind == Kind::heading && b->level == 2) toc.push_back(b->text.str());
  int section = 0;
  bool in_figures = false;
  for (const auto& bp : blocks_) {
    const Block& b = *bp;
    if (in_figures && b.kind != Kind::figure) {
      o << "</div>\n";
      in_figures = false;
    }
    switch (b.kind) {
      case Kind::heading: {
        if (b.level == 2 && section == 0 && !toc.empty()) {
          o << "<nav class=\"toc\"><span class=\"title\">Contents</span>\n<ol>";
          for (std::size_t i = 0; i < toc.size(); ++i)
            o << "<li><a href=\"#s" << i + 1 << "\">" << inline_html(toc[i]) << "</a></li>";
          o << "</ol></nav>\n";
        }
        const int level = std::clamp(b.level, 1, 6);
        o << "<h" << level;
        if (b.level == 2) o << " id=\"s" << ++section << "\"";
        o << ">" << inline_html(b.text.str()) << "</h" << level << ">\n";
        break;
      }
      case Kind::paragraph:
        o << "<p>" << inline_html(b.text.str()) << "</p>\n";
        break;
      case Kind::list: {
        if (b.list.empty()) break;
        std::vector<std::pair<int, std::string>> items;
        for (const auto& it : b.list.items_) items.emplace_back(it.depth, it.text.str());
        html_list(o, items);
        break;
      }
      case Kind::table:
        o << "<div class=\"table\"><table>\n<thead><tr>";
        for (const auto& h : b.table.header) o << "<th>" << inline_html(h) << "</th>";
        o << "</tr></thead>\n<tbody>\n";
        for (const auto& r : b.table.rows) {
          o << "<tr>";
          for (const auto& c : r) o << "<td>" << inline_html(c) << "</td>";
          o << "</tr>\n";
        }
        o << "</tbody></table></div>\n";
        break;
      case Kind::code:
        o << "<details><summary>" << inline_html(b.label) << "</summary><pre><code>" << html_escape(b.text.str())
          << "</code></pre></details>\n";
        break;
      case Kind::figure: {
        if (!in_figures) o << "<div class=\"figures\">\n";
        in_figures = true;
        const std::string url = html_escape(url_path(b.path));
        o << "<figure><a href=\"" << url << "\"><img src=\"" << url << "\" alt=\"" << html_escape(b.path)
          << "\"></a>\n<figcaption><span class=\"file\"><code>" << html_escape(b.path) << "</code></span>"
          << inline_html(b.caption) << "</figcaption></figure>\n";
        break;
      }
    }
  }
  if (in_figures) o << "</div>\n";
  o << "</main>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace hinflow::report
