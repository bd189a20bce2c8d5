// A small document model for reports: headings, paragraphs, tables and PNG figures, written as
// Markdown (figures by file name) and as one self-contained HTML page (figures inlined as
// base64 data URIs, so the page can be mailed or archived alone).
//
// Inline markup is one convention only: text between backticks is code (`x` -> <code>x</code>).
#pragma once

#include <string>
#include <vector>

namespace flexkane::paper {

class Document {
 public:
  explicit Document(std::string title) : title_(std::move(title)) {}

  void heading(int level, std::string text);
  void paragraph(std::string text);
  // A table; the first row is the header.
  void table(std::vector<std::vector<std::string>> rows);
  // A figure: `file` is a PNG relative to the directory the document is written to.
  void figure(std::string file, std::string caption);
  // Another document's blocks after this one's (its title is not used): a section's part.
  void append(const Document& part);

  std::string markdown() const;
  // The HTML page; reads every figure from `directory` (a missing file gives an empty image).
  std::string html(const std::string& directory) const;

 private:
  struct Block {
    enum class Kind { heading, paragraph, table, figure } kind;
    int level = 0;
    std::string text;                            // heading, paragraph, figure caption
    std::vector<std::vector<std::string>> rows;  // table
    std::string file;                            // figure
  };
  std::string title_;
  std::vector<Block> blocks_;
};

// RFC 4648 base64 of bytes (no line breaks).
std::string base64(const std::string& bytes);
// Text with <, >, & and " escaped for HTML.
std::string html_escape(const std::string& text);

}  // namespace flexkane::paper
