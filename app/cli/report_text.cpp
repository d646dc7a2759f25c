#include "app/cli/report_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numeric>

#include "app/cli/report_conditions_text.hpp"
#include "app/cli/report_explain_text.hpp"
#include "app/cli/report_significance.hpp"
#include "app/cli/text_format.hpp"

namespace ta::app {
namespace {

std::string label(const Emotion& e, size_t width) {
  std::string s = e.code + " " + e.name;
  if (s.size() > width) s.resize(width);
  return s + std::string(width - s.size(), ' ');
}

// A bar for v in [-range, range] around a centre axis: "     ####|" or "|###     ".
std::string signedBar(double v, double range, int half) {
  if (!std::isfinite(v)) return std::string(size_t(half), ' ') + "n/a";
  const int n = std::clamp(int(std::lround(std::abs(v) / range * half)), 0, half);
  std::string left(size_t(half), ' '), right(size_t(half), ' ');
  if (v < 0)
    std::fill(left.end() - n, left.end(), '#');
  else
    std::fill(right.begin(), right.begin() + n, '#');
  return left + "|" + right;
}

double stddev(const std::vector<double>& v) {
  std::vector<double> x;
  for (double d : v)
    if (std::isfinite(d)) x.push_back(d);
  if (x.size() < 2) return std::nan("");
  const double m = std::accumulate(x.begin(), x.end(), 0.0) / double(x.size());
  double s = 0;
  for (double d : x)
    s += (d - m) * (d - m);
  return std::sqrt(s / double(x.size() - 1));
}

std::string accuracySection(const Analysis& a) {
  std::string out = heading("Affect recognition (" + a.subsetName + ")");
  const CvResult& p = *a.affectPooled;
  const double chance = 1.0 / double(p.classes.size());
  const bool paperSet = a.options.subset.all() && p.classes.size() == 9;  // paper figures apply
  out += fmt("All participants (pooled, %d-fold CV): %5.1f%%%s%s\n", a.options.folds,
             100 * p.accuracy, intervalSuffix(a.significance, "affect_pooled").c_str(),
             paperSet ? "   [paper 35.9%]" : "");
  if (a.affectIndividual) {
    const CvResult& ind = *a.affectIndividual;
    const auto people =
        std::count_if(ind.participantAccuracy.begin(), ind.participantAccuracy.end(),
                      [](double v) { return std::isfinite(v); });
    out += fmt("Individual participants (mean of %d): %5.1f%%%s (sd %.1f)%s\n", int(people),
               100 * ind.accuracy, intervalSuffix(a.significance, "affect_individual").c_str(),
               100 * stddev(ind.participantAccuracy), paperSet ? "   [paper 47.8%]" : "");
  } else if (!a.affectIndividualAbsentReason.empty()) {
    out += "Individual participants: not available: " + a.affectIndividualAbsentReason + "\n";
  }
  out += fmt("Chance: %.1f%%\n\n", 100 * chance);
  out += "emotion            samples   pooled  individual\n";
  for (size_t i = 0; i < a.emotions.size(); ++i) {
    const double n = p.confusion.row(Eigen::Index(i)).sum();
    const double acc = n > 0 ? p.confusion(Eigen::Index(i), Eigen::Index(i)) / n : std::nan("");
    const double ind = a.affectIndividual
                           ? a.affectIndividual->rowNormalised(Eigen::Index(i), Eigen::Index(i))
                           : std::nan("");
    out += label(a.emotions[i], 18) + fmt(" %7.0f", n) + pct(acc, 9) + pct(ind, 12) + "\n";
  }
  return out;
}

std::string decisionSection(const AffectGridResults& g) {
  std::string out = heading("Decision rules (pooled out-of-fold probabilities)");
  out += "Average expected loss of each rule under every loss; lower is better.\n";
  out += "rule                          accuracy";
  for (const LossTable& t : g.decisions.front().tables)
    out += fmt(" %7s", t.key.c_str());
  out += "\n";
  for (const DecisionEvaluation& d : g.decisions) {
    const std::string name =
        d.rule == DecisionRule::Argmax ? "argmax" : "min expected " + d.lossKey;
    out += fmt("%-28s", name.c_str()) + pct(d.accuracy, 10);
    for (const LossTable& t : d.tables)
      out += " " + num(t.classifier.average, 7);
    out += "\n";
  }
  return out;
}

std::string gestureSection(const Analysis& a) {
  std::string out = heading("Gesture recognition");
  if (!a.gesturePooled) return out + "Not available: " + a.gestureAbsentReason + "\n";
  const CvResult& g = *a.gesturePooled;
  out +=
      fmt("All participants (pooled, same folds as affect): %5.1f%%%s   chance %.1f%%   "
          "[paper 32.8%% for 26 gestures]\n",
          100 * g.accuracy, intervalSuffix(a.significance, "gesture_pooled").c_str(),
          100.0 / double(g.classes.size()));
  if (a.topGestureConfusions.empty()) return out;
  out += "\nLargest confusions (true -> decided):\n";
  for (const GestureConfusion& c : a.topGestureConfusions)
    out += fmt("  %-12s -> %-12s %5.0f  (%4.1f%% of %s)\n", g.classes[size_t(c.truth)].c_str(),
               g.classes[size_t(c.decided)].c_str(), c.count, 100 * c.fractionOfTruth,
               g.classes[size_t(c.truth)].c_str());
  return out;
}

std::string fusionSection(const Analysis& a, int barWidth) {
  std::string out = heading("Fusing gesture information (Eq. 2)");
  if (!a.sweep) return out + "Not available: " + a.fusionAbsentReason + "\n";
  const FusionSweep& s = *a.sweep;
  out += fmt("Priors P(e|g) from the survey: mean rating %s, normalised over emotions.\n",
             a.options.priorScaling == PriorScaling::ShiftToZero ? "minus 1 (very unlikely = 0)"
                                                                 : "(raw 1..5)");
  out += "alpha  RF gestures  oracle gestures\n";
  const double lo =
      std::min(*std::min_element(s.recogniserAccuracy.begin(), s.recogniserAccuracy.end()),
               *std::min_element(s.oracleAccuracy.begin(), s.oracleAccuracy.end()));
  const double hi =
      std::max(*std::max_element(s.recogniserAccuracy.begin(), s.recogniserAccuracy.end()),
               *std::max_element(s.oracleAccuracy.begin(), s.oracleAccuracy.end()));
  for (size_t i = 0; i < s.alphas.size(); ++i) {
    const double rf = s.recogniserAccuracy[i], oracle = s.oracleAccuracy[i];
    const int n = hi > lo ? int(std::lround((rf - lo) / (hi - lo) * barWidth)) : 0;
    out += fmt(" %3.1f  ", s.alphas[i]) + pct(rf, 9) +
           (s.alphas[i] == s.bestAlphaRecogniser ? "*" : " ") + "  " + pct(oracle, 9) +
           (s.alphas[i] == s.bestAlphaOracle ? "*" : " ") + "    " +
           std::string(size_t(std::max(0, n)), '#') + "\n";
  }
  out += fmt(
      "Direct recognition (alpha = 1): %.1f%%%s   [paper 35.9%%]\n"
      "Best with RF gestures:          %.1f%%%s at alpha = %.1f   [paper 36.1%% at 0.7]\n"
      "Best with the gesture oracle:   %.1f%%%s at alpha = %.1f   [paper 37.6%% at 0.4]\n"
      "(* = best, ties to the largest alpha; bar = RF-gesture curve, scaled from its lowest "
      "to its highest accuracy)\n",
      100 * s.directAccuracy, intervalSuffix(a.significance, "affect_pooled").c_str(),
      100 * s.bestAccuracyRecogniser, intervalSuffix(a.significance, "fused_rf_gestures").c_str(),
      s.bestAlphaRecogniser, 100 * s.bestAccuracyOracle,
      intervalSuffix(a.significance, "fused_oracle_gestures").c_str(), s.bestAlphaOracle);
  return out;
}

// Lines padded for alignment end in spaces; drop them so the text diffs and pastes cleanly.
std::string stripTrailingSpaces(const std::string& text) {
  std::string out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    const bool newline = end != std::string::npos;
    if (!newline) end = text.size();
    size_t last = end;
    while (last > start && text[last - 1] == ' ')
      --last;
    out.append(text, start, last - start);
    if (newline) out += '\n';
    start = end + 1;
  }
  return out;
}

}  // namespace

std::string renderLossTables(const std::vector<LossTable>& pooled,
                             const std::vector<LossTable>& individual,
                             const std::vector<Emotion>& emotions) {
  std::string out;
  const bool hasInd = !individual.empty();
  for (size_t k = 0; k < pooled.size(); ++k) {
    const LossTable& p = pooled[k];
    out += fmt("\n%s (%s)\n", p.key.c_str(), p.name.c_str());
    out += hasInd ? "emotion              RF pooled  RF indiv.  class freq   chance  worst case\n"
                  : "emotion              classifier  class freq   chance  worst case\n";
    auto row = [&](const std::string& name, double rf, double ind, double cf, double ch,
                   double wc) {
      out += name + num(rf, hasInd ? 10 : 11) + (hasInd ? num(ind, 11) : "") + num(cf, 12) +
             num(ch, 9) + num(wc, 12) + "\n";
    };
    for (size_t i = 0; i < emotions.size(); ++i)
      row(label(emotions[i], 20), p.classifier.perClass[i],
          hasInd ? individual[k].classifier.perClass[i] : 0.0, p.classFrequency.perClass[i],
          p.chance.perClass[i], p.worstCase.perClass[i]);
    row(fmt("%-20s", "average"), p.classifier.average,
        hasInd ? individual[k].classifier.average : 0.0, p.classFrequency.average, p.chance.average,
        p.worstCase.average);
    for (size_t i = 0; i < emotions.size(); ++i)
      if (!p.classifier.hasSamples[i])
        out += "  " + emotions[i].code + ": no samples (excluded from the averages)\n";
  }
  return out;
}

std::string renderConfusionGrid(const ConfusionGrid& grid, const std::vector<Emotion>& emotions) {
  // Which emotion sits at each grid position (for the block titles).
  const Emotion* at[3][3] = {};
  for (const Emotion& e : emotions)
    if (std::abs(e.valence) <= 1 && std::abs(e.arousal) <= 1) at[gridRow(e)][gridCol(e)] = &e;
  std::string out = grid.title +
                    ": block = true emotion at its grid position, cells = % decided "
                    "at each position, [diagonal] = correct\n";
  // Each block is 23 characters wide (" " + 3 cells of 7 + " "), after a 7-character margin.
  out += "valence";
  for (const char* v : {"negative", "neutral", "positive"}) {
    const std::string name = v;
    const size_t pad = (23 - name.size()) / 2;
    out += std::string(pad, ' ') + name + std::string(23 - pad - name.size(), ' ');
  }
  out += "\n";
  const char* arousal[3] = {"high", "medium", "low"};
  for (int br = 0; br < 3; ++br) {
    std::string title = fmt("%-7s", arousal[br]);
    for (int bc = 0; bc < 3; ++bc) {
      std::string t = at[br][bc] ? "true " + at[br][bc]->code + " " + at[br][bc]->name : "";
      t.resize(21, ' ');
      title += " " + t + " ";
    }
    out += title + "\n";
    for (int cr = 0; cr < 3; ++cr) {
      std::string line = "       ";
      for (int bc = 0; bc < 3; ++bc) {
        line += " ";
        for (int cc = 0; cc < 3; ++cc) {
          const double v = grid.cells(3 * br + cr, 3 * bc + cc);
          const bool diagonal = cr == br && cc == bc;
          if (!std::isfinite(v))
            line += "     . ";
          else if (diagonal)
            line += fmt("  [%3.0f]", 100 * v);
          else
            line += fmt("   %3.0f ", 100 * v);
        }
        line += " ";
      }
      out += line + "\n";
    }
    out += "\n";
  }
  return out;
}

std::string renderNearMiss(const std::vector<NearMiss>& pooled,
                           const std::vector<NearMiss>& individual,
                           const std::vector<Emotion>& emotions, int barWidth) {
  // One scale for every bar of the chart: the largest |bar| rounded up to 10 points.
  double range = 10;
  for (const auto* set : {&pooled, &individual})
    for (const NearMiss& m : *set)
      for (double b : m.bar)
        if (std::isfinite(b)) range = std::max(range, 10 * std::ceil(std::abs(b) / 10));
  std::string out =
      "Bar = percent decrease of expected loss vs L_D for RF minus the same for class frequency\n"
      "(points; full half-bar = " +
      fmt("%.0f", range) +
      ").\nPositive: the classifier's errors are mostly near misses on the grid; n/a: no errors or "
      "no samples.\n";
  const bool hasInd = !individual.empty();
  for (size_t k = 0; k < pooled.size(); ++k) {
    out += fmt("\n%-6s pooled%*s", pooled[k].key.c_str(), 2 * barWidth + 4, "");
    out += hasInd ? "individual\n" : "\n";
    for (size_t i = 0; i < emotions.size(); ++i) {
      out += fmt("  %-4s", emotions[i].code.c_str()) + num(pooled[k].bar[i], 6, 1) + " " +
             signedBar(pooled[k].bar[i], range, barWidth);
      if (hasInd)
        out += "  " + num(individual[k].bar[i], 6, 1) + " " +
               signedBar(individual[k].bar[i], range, barWidth);
      out += "\n";
    }
  }
  return out;
}

std::string renderAnalysis(const Analysis& a, const ReportTextOptions& options) {
  std::string out = "TouchAffect report: " + a.studyName + "\n";
  out +=
      fmt("%d participants, %d trials (%zu analysed); %d trees, mtry %s, %d-fold CV, fold "
          "seed %llu, forest seed %llu\n",
          a.summary.participants, a.summary.trials, a.sampleTrial.size(), a.options.forest.trees,
          a.options.forest.mtry > 0 ? std::to_string(a.options.forest.mtry).c_str() : "sqrt(p)",
          a.options.folds, (unsigned long long)a.options.seed,
          (unsigned long long)a.options.forest.seed);
  if (!a.options.learner.isForest())
    out += "learner: " + a.options.learner.describe(a.options.forest) + "\n";
  if (a.affectPooled) {
    out += accuracySection(a);
  } else {
    out += heading("Affect recognition") + "Not available: " + a.affectAbsentReason + "\n";
  }
  if (a.grid) {
    const AffectGridResults& g = *a.grid;
    out += heading("Confusion matrices on the affect grid (Fig. 10)");
    out += renderConfusionGrid(g.gridPooled, a.emotions);
    if (!g.individual.empty()) out += renderConfusionGrid(g.gridIndividual, a.emotions);
    out += heading("Expected loss per emotion (Table 2)");
    out +=
        "RF pooled = all participants; RF indiv. = averaged row-normalised matrices of the\n"
        "individual participants; baselines: class frequency N_j/N, chance 1/C, worst case.\n";
    out += renderLossTables(g.pooled, g.individual, a.emotions);
    out += heading("Near misses (Fig. 11)");
    out += renderNearMiss(g.nearMissPooled, g.nearMissIndividual, a.emotions, options.barWidth);
    out += decisionSection(g);
  } else if (a.affectPooled) {
    out += heading("Affect-grid analysis") + "Not available: " + a.gridAbsentReason + "\n";
  }
  out += gestureSection(a);
  out += fusionSection(a, options.barWidth);
  out += renderSignificance(a);
  out += renderExplanation(a);
  out += renderConditions(a);
  const AnalysisTimings& t = a.timings;
  out +=
      fmt("\nTimings: features %.2f s, affect pooled %.1f s, individual %.1f s, gesture %.1f s, "
          "LOPO %.1f s, importance %.1f s, evaluation %.2f s, total %.1f s\n",
          t.features, t.affectPooled, t.affectIndividual, t.gesturePooled, t.affectLopo,
          t.importance, t.evaluation, t.total);
  return stripTrailingSpaces(out);
}

std::string renderConfusionEvaluation(const ConfusionEvaluation& ev, const std::string& source,
                                      const ReportTextOptions& options) {
  std::string out = "TouchAffect evaluate: " + source + "\n";
  out += fmt("%.0f samples; overall accuracy %s; chance %.1f%%\n\n", ev.samples.sum(),
             pct(ev.accuracy, 0).c_str(), 100.0 / double(ev.emotions.size()));
  out += "emotion              samples  accuracy\n";
  for (size_t i = 0; i < ev.emotions.size(); ++i)
    out += label(ev.emotions[i], 20) + fmt(" %7.0f", ev.samples(Eigen::Index(i))) +
           pct(ev.classAccuracy[i], 10) +
           (ev.samples(Eigen::Index(i)) > 0 ? "" : "  (no samples)") + "\n";
  out += "\n" + renderConfusionGrid(ev.grid, ev.emotions);
  out += heading("Expected loss per emotion");
  out += renderLossTables(ev.tables, {}, ev.emotions);
  if (!ev.nearMiss.empty()) {
    out += heading("Near misses");
    out += renderNearMiss(ev.nearMiss, {}, ev.emotions, options.barWidth);
  }
  return stripTrailingSpaces(out);
}

}  // namespace ta::app
