#pragma once
// hinflow::report::Document — one description of a report, rendered as Markdown (summary.md)
// and as a static HTML page (index.html), so that every number and table of the two is
// written by the same code.
//
// Purpose
//   The report stage reads a results folder once and adds headings, paragraphs, lists, tables,
//   code blocks and figures to a Document; markdown() and html() write it out. Text is
//   Markdown inline text with three kinds of markup only: `code` spans, **strong** spans and
//   [text](target) links.
//   html() escapes everything else (&, <, >, quotes), so file names and messages from the
//   data appear literally.
// Rendering
//   markdown(): "#"-headings, "- " list items (two spaces per nesting level), pipe tables,
//     fenced code blocks, each block followed by a blank line (a list that ends the document
//     by its last line). Figures are not written (summary.md lists its figures itself).
//   html(title): one self-contained page (inline CSS, no scripts, nothing fetched from
//     elsewhere): the blocks in order, a table of contents of the level-2 headings before the
//     first of them, code blocks as collapsed <details>, figures as <figure> with the image
//     (linked to itself) and its caption. Paths are relative to the page, percent-encoded.
#include <deque>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace hinflow::report {

class Document {
 public:
  /// A bulleted list: item(depth) starts an item nested depth levels deep; its text is written
  /// to the returned stream.
  class List {
   public:
    std::ostream& item(int depth = 0);
    bool empty() const { return items_.empty(); }

   private:
    friend class Document;
    struct Item {
      int depth;
      std::ostringstream text;
    };
    std::deque<Item> items_;  // a deque: the streams handed out stay valid
  };
  /// A table; every cell is inline text (an empty cell is written as "| |").
  struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
  };

  std::ostream& heading(int level);
  std::ostream& paragraph();
  List& list();
  Table& table(std::vector<std::string> header);
  /// A code block; label is the line that opens it on the page (HTML only).
  std::ostream& code(const std::string& language, const std::string& label);
  /// A figure (HTML only): path relative to the page, caption as inline text.
  void figure(const std::string& path, const std::string& caption);
  /// Appends the blocks of another document (shared, not copied).
  void append(const Document& other);

  std::string markdown() const;
  std::string html(const std::string& title) const;

 private:
  enum class Kind { heading, paragraph, list, table, code, figure };
  struct Block;
  std::vector<std::shared_ptr<Block>> blocks_;
  Block& add(Kind kind);
};

/// Escapes &, <, >, " and ' for HTML text and attribute values.
std::string html_escape(const std::string& s);
/// Inline text (`code`, **strong**, [text](target)) as HTML.
std::string inline_html(const std::string& s);
/// A relative path as a URL path: every byte but letters, digits, "-._~/" percent-encoded.
std::string url_path(const std::string& path);

}  // namespace hinflow::report
