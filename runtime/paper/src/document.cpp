#include "flexkane/paper/document.hpp"

#include <fstream>
#include <sstream>

namespace flexkane::paper {
namespace {

std::string markdown_cell(const std::string& s) {
  std::string r;
  for (char c : s) r += c == '|' ? std::string("\\|") : std::string(1, c);
  return r;
}

// `x` -> <code>x</code> (on text already escaped for HTML).
std::string inline_code(const std::string& s) {
  std::string r;
  bool open = false;
  for (char c : s) {
    if (c == '`') {
      r += open ? "</code>" : "<code>";
      open = !open;
    } else {
      r += c;
    }
  }
  return r;
}

std::string read_binary(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

}  // namespace

std::string html_escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '<') r += "&lt;";
    else if (c == '>') r += "&gt;";
    else if (c == '&') r += "&amp;";
    else if (c == '"') r += "&quot;";
    else r += c;
  }
  return r;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  auto byte = [&](std::size_t i) { return static_cast<unsigned>(static_cast<unsigned char>(in[i])); };
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (byte(i) << 16) | (byte(i + 1) << 8) | byte(i + 2);
    out += {t[(v >> 18) & 63], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = byte(i) << 16;
    out += {t[(v >> 18) & 63], t[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = (byte(i) << 16) | (byte(i + 1) << 8);
    out += {t[(v >> 18) & 63], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
  }
  return out;
}

void Document::heading(int level, std::string text) { blocks_.push_back({Block::Kind::heading, level, std::move(text), {}, {}}); }
void Document::paragraph(std::string text) { blocks_.push_back({Block::Kind::paragraph, 0, std::move(text), {}, {}}); }
void Document::table(std::vector<std::vector<std::string>> rows) {
  blocks_.push_back({Block::Kind::table, 0, {}, std::move(rows), {}});
}
void Document::figure(std::string file, std::string caption) {
  blocks_.push_back({Block::Kind::figure, 0, std::move(caption), {}, std::move(file)});
}

void Document::append(const Document& part) { blocks_.insert(blocks_.end(), part.blocks_.begin(), part.blocks_.end()); }

std::string Document::markdown() const {
  std::ostringstream o;
  for (const auto& b : blocks_) {
    switch (b.kind) {
      case Block::Kind::heading: o << std::string(b.level, '#') << " " << b.text << "\n\n"; break;
      case Block::Kind::paragraph: o << b.text << "\n\n"; break;
      case Block::Kind::figure: o << "![" << b.text << "](" << b.file << ")\n\n*" << b.text << "*\n\n"; break;
      case Block::Kind::table:
        for (std::size_t r = 0; r < b.rows.size(); ++r) {
          o << "|";
          for (const auto& c : b.rows[r]) o << " " << markdown_cell(c) << " |";
          o << "\n";
          if (r == 0) {
            o << "|";
            for (std::size_t c = 0; c < b.rows[0].size(); ++c) o << "---|";
            o << "\n";
          }
        }
        o << "\n";
        break;
    }
  }
  return o.str();
}

std::string Document::html(const std::string& directory) const {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html_escape(title_)
    << "</title>\n<style>body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.45;"
       "padding:0 1em}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.25em .6em;"
       "text-align:right}th{background:#eee}img{max-width:100%;border:1px solid #ddd}figcaption{font-style:italic;"
       "margin-bottom:1.5em}code{background:#f4f4f4}</style></head><body>\n";
  for (const auto& b : blocks_) {
    switch (b.kind) {
      case Block::Kind::heading: o << "<h" << b.level << ">" << html_escape(b.text) << "</h" << b.level << ">\n"; break;
      case Block::Kind::paragraph: o << "<p>" << inline_code(html_escape(b.text)) << "</p>\n"; break;
      case Block::Kind::figure:
        o << "<figure><img alt=\"" << html_escape(b.text) << "\" src=\"data:image/png;base64,"
          << base64(read_binary(directory + "/" + b.file)) << "\"><figcaption>" << html_escape(b.text)
          << "</figcaption></figure>\n";
        break;
      case Block::Kind::table:
        o << "<table>\n";
        for (std::size_t r = 0; r < b.rows.size(); ++r) {
          o << "<tr>";
          for (const auto& c : b.rows[r])
            o << (r == 0 ? "<th>" : "<td>") << inline_code(html_escape(c)) << (r == 0 ? "</th>" : "</td>");
          o << "</tr>\n";
        }
        o << "</table>\n";
        break;
    }
  }
  o << "</body></html>\n";
  return o.str();
}

}  // namespace flexkane::paper
