#pragma once

/// @file
/// `riderless report`'s page: one self-contained HTML file (pictures inline as data: URIs,
/// no script, no outside request), each of the paper's figures as the paper describes it
/// beside the project's redrawn from this build's own run, then the table of every number
/// the paper prints with ours and why they differ.

#include <string>
#include <vector>

#include "paper_claims.h"

namespace riderless::tools {

/// One figure pair: what the paper shows (its caption and the numbers it states) and the
/// picture this build drew.
struct FigurePair {
  std::string id;          ///< the HTML anchor: "fig8"
  std::string title;       ///< "Fig. 8: the uncontrolled bicycle falls"
  std::string paper;       ///< the paper's caption, quoted
  std::string image_path;  ///< our picture (PNG), embedded
  std::string ours;        ///< one sentence: what our run shows
};

/// A table of its own after the figures (the slap's observables, say), with a paragraph.
struct ReportTable {
  std::string id, title;
  std::string intro;  ///< a paragraph above the table
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct ReportPage {
  std::string heading;               ///< "riderless 0.1.0: the paper's claims, checked"
  std::vector<std::string> facts;    ///< lines under the heading (when, vendors, schedule)
  std::vector<std::string> verdicts; ///< one line per experiment (riderless run's headline)
  std::vector<FigurePair> figures;
  std::vector<ReportTable> tables;
  std::vector<Claim> claims;
};

/// `bytes` in base64 (RFC 4648, with padding).
std::string Base64(const std::string& bytes);

/// `text` with &, <, >, " escaped.
std::string HtmlEscape(const std::string& text);

/// The page. Throws std::runtime_error if a picture cannot be read.
std::string ReportHtml(const ReportPage& page);

}  // namespace riderless::tools
