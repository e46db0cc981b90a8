#include "report_html.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace riderless::tools {
namespace {

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("report: cannot read the picture " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr const char* kStyle = R"(
body{font-family:'DejaVu Sans',sans-serif;margin:2em auto;max-width:1500px;color:#222;padding:0 1em}
h1{font-size:1.6em;margin-bottom:.2em} h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px solid #ccc}
.facts{color:#555;margin:.2em 0} .verdict{font-family:'DejaVu Sans Mono',monospace;margin:.15em 0}
.ok{color:#1a7f37} .bad{color:#b42318}
.pair{display:grid;grid-template-columns:1fr 2.6fr;gap:1.2em;align-items:start;margin:1em 0}
.paper{background:#f6f6f6;border-left:4px solid #999;padding:.8em 1em;font-size:.95em}
.paper .tag,.ours .tag{font-weight:bold;display:block;margin-bottom:.4em}
.ours img{width:100%;border:1px solid #ddd}
table{border-collapse:collapse;width:100%;font-size:.92em} th,td{border:1px solid #ccc;padding:.35em .6em;vertical-align:top}
th{background:#eee;text-align:left} td.agrees{color:#1a7f37;font-weight:bold} td.differs{color:#9a6700;font-weight:bold}
)";

}  // namespace

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned n = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) | static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += kAlphabet[(n >> 6) & 63];
    out += kAlphabet[n & 63];
  }
  if (i < bytes.size()) {
    unsigned n = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string HtmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string ReportHtml(const ReportPage& page) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
    << HtmlEscape(page.heading) << "</title>\n<style>" << kStyle << "</style></head>\n<body>\n<h1>"
    << HtmlEscape(page.heading) << "</h1>\n";
  for (const auto& f : page.facts) h << "<p class=\"facts\">" << HtmlEscape(f) << "</p>\n";
  h << "<h2>The experiments</h2>\n";
  for (const auto& v : page.verdicts) {
    const bool ok = v.find("NOT as expected") == std::string::npos;
    h << "<p class=\"verdict " << (ok ? "ok" : "bad") << "\">" << HtmlEscape(v) << "</p>\n";
  }
  h << "<h2>The paper's figures and ours</h2>\n";
  for (const auto& f : page.figures) {
    h << "<section class=\"pair\" id=\"" << HtmlEscape(f.id) << "\">\n<div class=\"paper\"><span class=\"tag\">"
      << HtmlEscape(f.title) << " — the paper</span>" << HtmlEscape(f.paper) << "</div>\n"
      << "<div class=\"ours\"><span class=\"tag\">this build: " << HtmlEscape(f.ours) << "</span>"
      << "<img alt=\"" << HtmlEscape(f.title) << "\" src=\"data:image/png;base64," << Base64(ReadBytes(f.image_path))
      << "\"></div>\n</section>\n";
  }
  for (const auto& t : page.tables) {
    h << "<h2 id=\"" << HtmlEscape(t.id) << "\">" << HtmlEscape(t.title) << "</h2>\n<p>" << HtmlEscape(t.intro)
      << "</p>\n<table>\n<tr>";
    for (const auto& c : t.header) h << "<th>" << HtmlEscape(c) << "</th>";
    h << "</tr>\n";
    for (const auto& r : t.rows) {
      h << "<tr>";
      for (const auto& c : r) h << "<td>" << HtmlEscape(c) << "</td>";
      h << "</tr>\n";
    }
    h << "</table>\n";
  }
  h << "<h2 id=\"claims\">Every number the paper prints, checked</h2>\n<table>\n"
       "<tr><th>where</th><th>what</th><th>paper</th><th>this build</th><th></th><th>the difference explained</th></tr>\n";
  for (const auto& c : page.claims) {
    h << "<tr><td>" << HtmlEscape(c.figure) << "</td><td>" << HtmlEscape(c.what) << "</td><td>"
      << HtmlEscape(c.paper) << "</td><td>" << HtmlEscape(c.ours) << "</td><td class=\""
      << (c.agrees ? "agrees\">agrees" : "differs\">differs") << "</td><td>" << HtmlEscape(c.why)
      << "</td></tr>\n";
  }
  h << "</table>\n</body></html>\n";
  return h.str();
}

}  // namespace riderless::tools
