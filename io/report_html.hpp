#pragma once
// `touchaffect report --html OUT.html`: the whole analysis in one self-contained page — the
// study's description, the options and seeds, the headline accuracies, the paper's figures as
// inline SVG (io/report_html_figures) each with its numbers in a table beside it, the per-class
// and loss tables — readable offline in any browser. The page makes no request: no script, no
// external style, font or image, and a Content-Security-Policy (default-src 'none') that forbids
// them. Drawn from the `report --json` result, so the page and the JSON hold the same numbers.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ta::io {

// What the JSON does not carry: where the study came from and how the report was made.
struct HtmlReportContext {
  std::string studyDescription;
  std::vector<std::pair<std::string, std::string>> studyFacts;  // e.g. {"channels", "56"}
  std::string commandLine;
  std::string version;
};

std::string reportHtml(const nlohmann::ordered_json& report, const HtmlReportContext& context);

}  // namespace ta::io
