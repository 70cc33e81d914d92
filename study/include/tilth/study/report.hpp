#pragma once
// A small report document (headings, paragraphs, tables, figures) rendered as Markdown (figures
// linked beside it) and as one self-contained HTML page (figures embedded as base64 data URIs),
// both written whole.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tilth/io/atomic_file.hpp"

namespace tilth::study {

inline std::string base64(const std::string& bytes) {
  static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += {alphabet[v >> 18], alphabet[(v >> 12) & 63], alphabet[(v >> 6) & 63], alphabet[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += {alphabet[v >> 18], alphabet[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += {alphabet[v >> 18], alphabet[(v >> 12) & 63], alphabet[(v >> 6) & 63], '='};
  }
  return out;
}

class report {
 public:
  explicit report(std::string title) : title_(std::move(title)) {}

  void heading(const std::string& text, int level = 2) { blocks_.push_back({kind::heading, text, {}, {}, level}); }
  void paragraph(const std::string& text) { blocks_.push_back({kind::paragraph, text, {}, {}, 0}); }
  void table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows,
             const std::string& caption = {}) {
    std::vector<std::vector<std::string>> all{std::move(header)};
    for (auto& r : rows) all.push_back(std::move(r));
    blocks_.push_back({kind::table, caption, std::move(all), {}, 0});
  }
  /// A figure: the PNG's path relative to the report's folder. Missing files (no gnuplot) are
  /// named in the text instead.
  void figure(const std::string& png, const std::string& caption) {
    blocks_.push_back({kind::figure, caption, {}, png, 0});
  }

  void write(const std::filesystem::path& folder, const std::string& stem) const {
    io::write_file_atomically(folder / (stem + ".md"), [&](std::ostream& out) { markdown(out, folder); });
    io::write_file_atomically(folder / (stem + ".html"), [&](std::ostream& out) { html(out, folder); });
  }

 private:
  enum class kind { heading, paragraph, table, figure };
  struct block {
    kind type;
    std::string text;
    std::vector<std::vector<std::string>> cells;
    std::string file;
    int level;
  };

  static std::string escape(const std::string& s) {
    std::string o;
    for (char c : s) {
      if (c == '<')
        o += "&lt;";
      else if (c == '>')
        o += "&gt;";
      else if (c == '&')
        o += "&amp;";
      else if (c == '"')
        o += "&quot;";
      else
        o += c;
    }
    return o;
  }

  void markdown(std::ostream& out, const std::filesystem::path& folder) const {
    out << "# " << title_ << "\n\n";
    for (const auto& b : blocks_) {
      switch (b.type) {
        case kind::heading:
          out << std::string(static_cast<std::size_t>(b.level), '#') << ' ' << b.text << "\n\n";
          break;
        case kind::paragraph:
          out << b.text << "\n\n";
          break;
        case kind::table:
          if (!b.text.empty()) out << "**" << b.text << "**\n\n";
          for (std::size_t r = 0; r < b.cells.size(); ++r) {
            out << '|';
            for (const auto& c : b.cells[r]) out << ' ' << c << " |";
            out << '\n';
            if (r == 0) {
              out << '|';
              for (std::size_t c = 0; c < b.cells[0].size(); ++c) out << "---|";
              out << '\n';
            }
          }
          out << '\n';
          break;
        case kind::figure:
          if (std::filesystem::exists(folder / b.file))
            out << "![" << b.text << "](" << b.file << ")\n\n*" << b.text << "*\n\n";
          else
            out << "*Figure not drawn (gnuplot missing): " << b.text << "; its script and data are `" << b.file
                << ".gp`.*\n\n";
          break;
      }
    }
  }

  void html(std::ostream& out, const std::filesystem::path& folder) const {
    out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape(title_)
        << "</title>\n<style>"
        << "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
        << "table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:3px "
           "7px;text-align:right}"
        << "th{background:#eee}caption{font-weight:bold;text-align:left;padding:4px "
           "0}img{max-width:100%}figure{margin:1em 0}"
        << "figcaption{font-style:italic}</style></head><body>\n<h1>" << escape(title_) << "</h1>\n";
    for (const auto& b : blocks_) {
      switch (b.type) {
        case kind::heading:
          out << "<h" << b.level << '>' << escape(b.text) << "</h" << b.level << ">\n";
          break;
        case kind::paragraph:
          out << "<p>" << escape(b.text) << "</p>\n";
          break;
        case kind::table:
          out << "<table>";
          if (!b.text.empty()) out << "<caption>" << escape(b.text) << "</caption>";
          for (std::size_t r = 0; r < b.cells.size(); ++r) {
            out << "<tr>";
            for (const auto& c : b.cells[r])
              out << (r == 0 ? "<th>" : "<td>") << escape(c) << (r == 0 ? "</th>" : "</td>");
            out << "</tr>\n";
          }
          out << "</table>\n";
          break;
        case kind::figure: {
          std::ifstream in(folder / b.file, std::ios::binary);
          if (in) {
            const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            out << "<figure><img alt=\"" << escape(b.text) << "\" src=\"data:image/png;base64," << base64(bytes)
                << "\"><figcaption>" << escape(b.text) << "</figcaption></figure>\n";
          } else {
            out << "<p><em>Figure not drawn (gnuplot missing): " << escape(b.text) << "</em></p>\n";
          }
          break;
        }
      }
    }
    out << "</body></html>\n";
  }

  std::string title_;
  std::vector<block> blocks_;
};

}  // namespace tilth::study
