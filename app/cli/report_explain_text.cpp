#include "app/cli/report_explain_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/cli/report_text.hpp"
#include "app/cli/text_format.hpp"

namespace ta::app {
namespace {

std::string summaryTable(const Explanation& e) {
  std::string out =
      "recogniser                                   accuracy  macro-F1  balanced  kappa\n";
  for (const RecogniserMetrics& r : e.recognisers)
    out += fmt("%-44s", r.title.c_str()) + pct(r.metrics.accuracy, 9) +
           num(r.metrics.macroF1, 10, 3) + pct(r.metrics.balancedAccuracy, 10) +
           num(r.metrics.kappa, 7, 3) + "\n";
  return out;
}

// " [lo, hi]" of an interval in percent (or F1's 3 decimals), padded to `width`; blank when the
// interval is undefined.
std::string bracket(const Interval& i, bool percent, int width) {
  if (!std::isfinite(i.lower) || !std::isfinite(i.upper)) return fmt("%*s", width, "");
  const std::string b = percent ? fmt(" [%.1f, %.1f]", 100 * i.lower, 100 * i.upper)
                                : fmt(" [%.3f, %.3f]", i.lower, i.upper);
  return fmt("%-*s", width, b.c_str());
}

std::string classTable(const RecogniserMetrics& r, const ClassIntervals* ci) {
  std::string out = "\n" + r.title + "\n";
  const ClassMetrics& m = r.metrics;
  if (!ci) {
    out += "class          samples  precision  recall      F1\n";
    for (size_t c = 0; c < r.classes.size(); ++c)
      out += fmt("%-14s %7.0f", r.classes[c].c_str(), m.support[c]) + pct(m.precision[c], 11) +
             pct(m.recall[c], 8) + num(m.f1[c], 8, 3) + "\n";
    return out;
  }
  out +=
      "class          samples  precision [95% interval]  recall [95% interval]     F1 [95% "
      "interval]\n";
  for (size_t c = 0; c < r.classes.size(); ++c)
    out += fmt("%-14s %7.0f", r.classes[c].c_str(), m.support[c]) + pct(m.precision[c], 11) +
           bracket(ci->precision[c], true, 15) + pct(m.recall[c], 8) +
           bracket(ci->recall[c], true, 15) + num(m.f1[c], 8, 3) + bracket(ci->f1[c], false, 0) +
           "\n";
  return out;
}

std::string pairsTable(const RecogniserMetrics& r, size_t top) {
  if (r.confusedPairs.empty()) return {};
  std::string out = "\n" + r.title + " (a <-> b: a as b + b as a, share of all errors)\n";
  for (size_t k = 0; k < r.confusedPairs.size() && k < top; ++k) {
    const ConfusedPair& p = r.confusedPairs[k];
    out +=
        fmt("  %-12s <-> %-12s %5.0f  (%3.0f + %3.0f)  %5.1f%%\n", r.classes[size_t(p.a)].c_str(),
            r.classes[size_t(p.b)].c_str(), p.count, p.aAsB, p.bAsA, 100 * p.shareOfErrors);
  }
  return out;
}

std::string participantSection(const Analysis& a) {
  const Explanation& e = a.explanation;
  std::string out = heading("Accuracy per participant (affect)");
  out += fmt("Pooled CV accuracy over everyone: %.1f%%", 100 * e.pooledAccuracy);
  if (a.affectLopo)
    out += fmt("; leave-one-participant-out mean %.1f%%", 100 * a.affectLopo->accuracy);
  out += "\n";
  if (!a.affectLopoAbsentReason.empty())
    out += "Leave-one-participant-out: not available: " + a.affectLopoAbsentReason + "\n";
  out += "participant  samples   pooled  individual    LOPO\n";
  for (const ParticipantResult& p : e.participants)
    if (p.samples > 0)
      out += fmt("%-12s %7d", p.id.c_str(), p.samples) + pct(p.pooled, 9) + pct(p.individual, 12) +
             pct(p.lopo, 8) + "\n";
  return out;
}

std::string groupLine(const std::vector<FeatureInfo>& features, const FeatureImportance& imp,
                      FeatureGrouping by, const char* title) {
  std::string out = fmt("  by %-10s", title);
  for (const GroupImportance& g : groupImportance(features, imp, by))
    out += fmt(" %s %.3f;", g.name.c_str(), g.permutation);
  out.pop_back();
  return out + "\n";
}

std::string importanceTable(const Explanation& e, const FeatureImportance& imp,
                            const char* recogniser, int top) {
  std::string out = fmt("\n%s: %d forests of %d trees (one per fold, on the other folds)\n",
                        recogniser, imp.forests, imp.trees);
  out += "rank  feature                      permutation (sd)      impurity\n";
  for (int k = 0; k < top && size_t(k) < imp.ranking.size(); ++k) {
    const size_t f = size_t(imp.ranking[size_t(k)]);
    out += fmt("%4d  %-28s", k + 1, e.features[f].name.c_str()) + num(imp.permutation[f], 8, 4) +
           " (" + num(imp.permutationSpread[f], 6, 4) + ")" + num(imp.impurity[f], 14, 2) + "\n";
  }
  out += "Summed permutation importance\n";
  out += groupLine(e.features, imp, FeatureGrouping::Group, "sensor");
  out += groupLine(e.features, imp, FeatureGrouping::Statistic, "statistic");
  return out;
}

}  // namespace

std::string renderExplanation(const Analysis& a, int topFeatures) {
  const Explanation& e = a.explanation;
  std::string out;
  if (!e.recognisers.empty()) {
    out += heading("Recognisers per class");
    out +=
        "macro-F1: mean F1 over classes; balanced: mean recall; kappa: Cohen's, against the\n"
        "agreement the class frequencies give by chance.\n\n";
    out += summaryTable(e);
    for (const RecogniserMetrics& r : e.recognisers)
      out += classTable(r, a.significance.classIntervals(r.key));
    out += heading("Most confused pairs");
    for (const RecogniserMetrics& r : e.recognisers)
      out += pairsTable(r, 5);
  }
  if (!e.participants.empty() && a.affectPooled) out += participantSection(a);
  out += heading("Feature importance");
  if (!e.affectImportance && !e.gestureImportance)
    return out + "Not available: " + e.importanceAbsentReason + "\n";
  out +=
      "Permutation: out-of-bag accuracy drop when the feature is shuffled (mean and sd over\n"
      "the fold forests); impurity: mean decrease in Gini.\n";
  if (e.affectImportance) out += importanceTable(e, *e.affectImportance, "Affect", topFeatures);
  if (e.gestureImportance) out += importanceTable(e, *e.gestureImportance, "Gestures", topFeatures);
  return out;
}

}  // namespace ta::app
