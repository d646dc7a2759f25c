#include "io/report_html.hpp"

#include <cmath>
#include <cstdio>

#include "io/report_html_figures.hpp"
#include "io/svg_writer.hpp"

namespace ta::io {
namespace {

using json = nlohmann::ordered_json;

std::string esc(const std::string& s) {
  return SvgWriter::escape(s);
}

std::string text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "n/a";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v.get<double>());
    return b;
  }
  return v.dump();
}

std::string pct(const json& v) {
  if (!v.is_number()) return "n/a";
  char b[16];
  std::snprintf(b, sizeof b, "%.1f%%", 100 * v.get<double>());
  return b;
}

// A table: a header row and body rows of already escaped cells.
std::string table(const std::vector<std::string>& head,
                  const std::vector<std::vector<std::string>>& rows) {
  std::string t = "<table><tr>";
  for (const std::string& h : head)
    t += "<th>" + esc(h) + "</th>";
  t += "</tr>";
  for (const auto& r : rows) {
    t += "<tr>";
    for (const std::string& c : r)
      t += "<td>" + c + "</td>";
    t += "</tr>";
  }
  return t + "</table>";
}

std::string matrixTable(const json& m, const json& labels) {
  std::vector<std::string> head = {"true \\ decided"};
  for (const json& l : labels)
    head.push_back(text(l));
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < m.size(); ++i) {
    std::vector<std::string> r = {esc(i < labels.size() ? text(labels[i]) : std::to_string(i))};
    for (const json& v : m[i])
      r.push_back(text(v));
    rows.push_back(std::move(r));
  }
  return table(head, rows);
}

// A figure, its caption, and its numbers folded beneath it.
std::string figure(const std::string& svg, const std::string& caption, const std::string& numbers) {
  if (svg.empty()) return {};
  return "<figure>" + svg + "<figcaption>" + esc(caption) + "</figcaption><details><summary>" +
         "The figure's numbers</summary>" + numbers + "</details></figure>";
}

std::string section(const std::string& title, const std::string& body) {
  return body.empty() ? std::string()
                      : "<section><h2>" + esc(title) + "</h2>" + body + "</section>";
}

std::string absent(const json& reason) {
  return reason.is_string() ? "<p class=\"note\">" + esc(reason.get<std::string>()) + "</p>" : "";
}

std::string studySection(const json& r, const HtmlReportContext& c) {
  const json& s = r["study"];
  std::vector<std::vector<std::string>> rows = {{"name", esc(text(s["name"]))},
                                                {"participants", text(s["participants"])},
                                                {"trials", text(s["trials"])},
                                                {"samples analysed", text(s["samples_analysed"])},
                                                {"emotions analysed", esc(text(s["subset"]))}};
  for (const auto& [k, v] : c.studyFacts)
    rows.push_back({esc(k), esc(v)});
  std::string emotions;
  for (const json& e : r["emotions"])
    emotions += (emotions.empty() ? "" : ", ") + text(e["code"]) + " " + text(e["name"]);
  if (!emotions.empty()) rows.push_back({"emotions", esc(emotions)});
  std::string gestures;
  for (const json& g : r["gestures"])
    gestures += (gestures.empty() ? "" : ", ") + text(g);
  if (!gestures.empty()) rows.push_back({"gestures", esc(gestures)});
  std::string t = table({"", ""}, rows);
  t.insert(6, " class=\"facts\"");  // "<table" + class
  return "<p>" + esc(c.studyDescription) + "</p>" + t;
}

std::string optionsSection(const json& r, const HtmlReportContext& c) {
  std::vector<std::vector<std::string>> rows;
  for (auto it = r["options"].begin(); it != r["options"].end(); ++it)
    rows.push_back({esc(it.key()), esc(text(*it))});
  rows.push_back({"kernels", esc(text(r.value("isa", json())))});
  rows.push_back({"TouchAffect", esc(c.version)});
  rows.push_back({"command", "<code>" + esc(c.commandLine) + "</code>"});
  const json& t = r["timings_seconds"];
  rows.push_back({"analysis time", esc(text(t.value("total", json()))) + " s"});
  return table({"option", "value"}, rows);
}

std::string accuracySection(const json& r) {
  std::vector<std::vector<std::string>> rows;
  const double emotions = double(r["emotions"].size()), gestures = double(r["gestures"].size());
  auto add = [&](const std::string& what, const json& acc, double classes) {
    if (!acc.is_number()) return;
    rows.push_back({esc(what), pct(acc), classes > 0 ? pct(json(1.0 / classes)) : "n/a"});
  };
  const json& a = r["affect"];
  if (a["pooled"].is_object()) add("affect, pooled", a["pooled"]["accuracy"], emotions);
  if (a["individual"].is_object())
    add("affect, individual participants (mean)", a["individual"]["accuracy"], emotions);
  if (r["gesture"]["pooled"].is_object())
    add("gestures, pooled", r["gesture"]["pooled"]["accuracy"], gestures);
  const json& f = r["fusion"];
  if (f.is_object()) {
    add("fusion, best alpha " + text(f["best_alpha_rf_gestures"]) + " (RF gestures)",
        f["best_accuracy_rf_gestures"], emotions);
    add("fusion, best alpha " + text(f["best_alpha_oracle_gestures"]) + " (gesture oracle)",
        f["best_accuracy_oracle_gestures"], emotions);
  }
  return table({"recogniser", "accuracy", "chance"}, rows) + absent(a["absent_reason"]) +
         absent(r["gesture"]["absent_reason"]);
}

std::string perClassTable(const json& cv) {
  std::vector<std::vector<std::string>> rows;
  for (const json& c : cv["per_class"])
    rows.push_back({esc(text(c["class"])), text(c["samples"]), pct(c["accuracy"]),
                    text(c["precision"]), text(c["recall"]), text(c["f1"])});
  return table({"class", "samples", "accuracy", "precision", "recall", "F1"}, rows);
}

std::string affectSection(const json& r) {
  const json& a = r["affect"];
  if (!a["pooled"].is_object()) return {};
  std::string body;
  const json& g = r["grid"];
  if (g.is_object()) {
    const json& grids = g["confusion_grid"];
    for (const char* k : {"pooled", "individual", "perfect"})
      if (grids[k].is_object())
        body += figure(confusionGridSvg(grids[k], r["emotions"]),
                       "Fig. 10, " + std::string(k) +
                           ": each block a true emotion at its place on the affect grid, each cell "
                           "the share decided as the emotion at that place",
                       matrixTable(grids[k]["cells"], json::array()));
  } else {
    body += figure(confusionMatrixSvg(a["pooled"]["row_normalised"], a["pooled"]["classes"],
                                      "Emotions, pooled"),
                   "P(decided | true), pooled",
                   matrixTable(a["pooled"]["confusion"], a["pooled"]["classes"]));
  }
  body += "<h3>Per emotion, pooled</h3>" + perClassTable(a["pooled"]);
  if (a["individual"].is_object()) {
    const double chance = r["emotions"].empty() ? 0 : 1.0 / double(r["emotions"].size());
    body +=
        figure(participantSvg(a["individual"]["participant_accuracy"], chance,
                              "Affect accuracy per participant (individual models)"),
               "Each participant's own 10-fold accuracy; chance dashed",
               matrixTable(json::array({a["individual"]["participant_accuracy"]}), json::array()));
  }
  return body + absent(a["individual_absent_reason"]);
}

std::string lossSection(const json& r) {
  const json& g = r["grid"];
  if (!g.is_object()) return absent(r["grid_absent_reason"]);
  std::string body;
  for (const char* k : {"pooled", "individual"}) {
    const json& nm = g["near_miss"][k];
    if (!nm.is_object()) continue;
    std::vector<std::vector<std::string>> rows;
    for (auto it = nm.begin(); it != nm.end(); ++it)
      for (const json& e : *it)
        rows.push_back({esc(it.key()), esc(text(e["emotion"])),
                        text(e["classifier_decrease_percent"]),
                        text(e["class_frequency_decrease_percent"]), text(e["bar"])});
    body += figure(
        nearMissSvg(nm, std::string("Near misses, ") + k),
        "Fig. 11: per emotion, how much more the forest's loss falls than class "
        "frequency's when near misses are credited",
        table({"loss", "emotion", "RF decrease %", "class-frequency decrease %", "bar"}, rows));
  }
  std::vector<std::vector<std::string>> rows;
  const json& pooled = g["losses"]["pooled"];
  for (auto it = pooled.begin(); it != pooled.end(); ++it) {
    const json& av = (*it)["average"];
    rows.push_back({esc(it.key()), esc(text((*it)["name"])), text(av["classifier"]),
                    text(av["class_frequency"]), text(av["chance"]), text(av["worst_case"])});
  }
  body += "<h3>Average expected loss, pooled</h3>" +
          table({"loss", "name", "RF", "class frequency", "chance", "worst case"}, rows);
  return body;
}

std::string gestureSection(const json& r) {
  const json& g = r["gesture"];
  if (!g["pooled"].is_object()) return {};
  std::string body = figure(
      confusionMatrixSvg(g["pooled"]["row_normalised"], g["pooled"]["classes"], "Gestures, pooled"),
      "P(decided gesture | true gesture), pooled",
      matrixTable(g["pooled"]["confusion"], g["pooled"]["classes"]));
  std::vector<std::vector<std::string>> rows;
  for (const json& c : g["top_confusions"])
    rows.push_back({esc(text(c["truth"])), esc(text(c["decided"])), text(c["count"]),
                    pct(c["fraction_of_truth"])});
  if (!rows.empty())
    body += "<h3>Most confused gestures</h3>" +
            table({"true", "decided", "count", "of the true"}, rows);
  return body + "<h3>Per gesture</h3>" + perClassTable(g["pooled"]);
}

std::string fusionSection(const json& r) {
  const json& f = r["fusion"];
  if (!f.is_object()) return absent(r["fusion_absent_reason"]);
  std::vector<std::vector<std::string>> rows;
  for (const json& p : f["sweep"])
    rows.push_back(
        {text(p["alpha"]), pct(p["accuracy_rf_gestures"]), pct(p["accuracy_oracle_gestures"])});
  return figure(fusionSvg(f),
                "Fig. 12: affect accuracy when the direct recogniser is fused with affect inferred "
                "from the gesture through the survey priors; direct accuracy " +
                    pct(f["direct_accuracy"]),
                table({"alpha", "RF gestures", "gesture oracle"}, rows));
}

const char* kStyle =
    "body{font:14px/1.45 'DejaVu Sans',sans-serif;color:#222;max-width:1100px;margin:24px auto;"
    "padding:0 16px}h1{font-size:22px}h2{font-size:18px;border-bottom:1px solid #ccc;"
    "padding-bottom:4px;margin-top:32px}h3{font-size:15px}table{border-collapse:collapse;"
    "margin:8px 0;font-size:12px}td,th{border:1px solid #ddd;padding:2px 6px;text-align:right}"
    "td:first-child,th:first-child{text-align:left}th{background:#f3f3f3}figure{margin:16px 0;"
    "display:inline-block;vertical-align:top;margin-right:24px}figcaption{font-size:12px;"
    "color:#555;max-width:520px}details{font-size:12px;max-width:100%;overflow-x:auto}"
    ".note{color:#8a5a00}code{font-size:12px}table.facts td{text-align:left}";

}  // namespace

std::string reportHtml(const json& r, const HtmlReportContext& c) {
  const std::string name = text(r["study"]["name"]);
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
      "style-src 'unsafe-inline'\">"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
      "<title>TouchAffect report: " +
      esc(name) + "</title><style>" + kStyle + "</style></head><body>";
  h += "<h1>TouchAffect report: " + esc(name) + "</h1>";
  h += "<p>Affect and gestures recognised from touch (Altun &amp; MacLean 2015): Random Forests "
       "over " +
       std::to_string(r["features"].size()) +
       " features, cross-validated, with losses that credit near misses on the arousal-valence "
       "grid and fusion with gestures through survey priors. Hover a figure's cells, bars and "
       "points for their values; each figure's numbers are folded beneath it.</p>";
  h += section("Study", studySection(r, c));
  h += section("Options and seeds", optionsSection(r, c));
  h += section("Accuracy", accuracySection(r));
  h += section("Affect recognition", affectSection(r));
  h += section("Losses and near misses", lossSection(r));
  h += section("Gesture recognition", gestureSection(r));
  h += section("Fusion", fusionSection(r));
  return h + "</body></html>\n";
}

}  // namespace ta::io
