#include "app/cli/report_significance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "app/cli/text_format.hpp"

namespace ta::app {
namespace {

bool isAccuracy(const std::string& key) {
  return key.rfind("loss_", 0) != 0;
}

std::string value(double v, bool percent) {
  if (!std::isfinite(v)) return "-";
  return percent ? fmt("%.1f%%", 100 * v) : fmt("%.3f", v);
}

std::string range(const Interval& i, bool percent) {
  if (!std::isfinite(i.lower) || !std::isfinite(i.upper)) return "";
  return percent ? fmt("[%.1f, %.1f]", 100 * i.lower, 100 * i.upper)
                 : fmt("[%.3f, %.3f]", i.lower, i.upper);
}

std::string pValue(double p) {
  if (!std::isfinite(p)) return "-";
  return p < 0.001 ? fmt("%.1e", p) : fmt("%.3f", p);
}

std::string intervalsPart(const Significance& s) {
  std::string out =
      fmt("%.0f%% intervals: percentile bootstrap over the %d participants (%d resamples, seed "
          "%llu).\n",
          100 * s.options.bootstrap.level, s.participants, s.options.bootstrap.resamples,
          (unsigned long long)s.options.bootstrap.seed);
  out += fmt("%-38s %9s  %s\n", "number", "estimate", "interval");
  for (const NamedInterval& n : s.intervals) {
    const bool percent = isAccuracy(n.key);
    out += fmt("%-38s %9s  %s\n", n.name.c_str(), value(n.interval.estimate, percent).c_str(),
               range(n.interval, percent).c_str());
  }
  return out;
}

// A one-line histogram of the null accuracies: 20 bins over their range, heights as digits.
std::string nullHistogram(const PermutationTest& t) {
  const auto [lo, hi] = std::minmax_element(t.null.begin(), t.null.end());
  const int bins = 20;
  std::vector<int> counts(bins, 0);
  for (double v : t.null) {
    const int b = *hi > *lo ? int((v - *lo) / (*hi - *lo) * bins) : 0;
    ++counts[size_t(std::clamp(b, 0, bins - 1))];
  }
  const int top = *std::max_element(counts.begin(), counts.end());
  std::string bars;
  for (int c : counts)
    bars += c == 0 ? ' ' : " .:-=+*#%@"[std::min(9, 1 + 8 * c / std::max(1, top))];
  return fmt("  null %5.1f%% |%s| %5.1f%%   observed %.1f%%\n", 100 * *lo, bars.c_str(), 100 * *hi,
             100 * t.observed);
}

std::string permutationPart(const Significance& s) {
  if (s.permutationTests.empty()) return "";
  std::string out = fmt(
      "\nPermutation tests against chance (%d permutations; labels permuted within participant, "
      "the whole CV rerun on the same folds):\n",
      s.options.permutations);
  out += fmt("%-20s %9s %10s  %-16s %9s %8s\n", "recogniser", "observed", "null mean",
             "null 95% range", "p", "seconds");
  for (const PermutationTest& t : s.permutationTests) {
    const Interval nullRange{t.nullMean, quantile(t.null, 0.025), quantile(t.null, 0.975)};
    out += fmt("%-20s %9s %10s  %-16s %9s %8.1f\n", t.recogniser.c_str(),
               value(t.observed, true).c_str(), value(t.nullMean, true).c_str(),
               range(nullRange, true).c_str(), pValue(t.pValue).c_str(), t.seconds);
    out += nullHistogram(t);
  }
  return out;
}

std::string comparisonsPart(const Significance& s) {
  if (s.comparisons.empty()) return "";
  std::string out =
      "\nPaired comparisons over participants (a - b in points; d_z = mean / sd of the "
      "differences;\np: sign-flip permutation test, two-sided; sign: exact sign test, a>b/a<b):\n";
  int width = 34;  // the longest name (a subset's comparisons are longer)
  for (const PairedComparison& c : s.comparisons)
    width = std::max(width, int(c.name.size()));
  out += fmt("%-*s %3s %8s  %-16s %6s %9s %9s %7s\n", width, "comparison", "n", "mean", "interval",
             "d_z", "p", "sign p", "a>b/a<b");
  for (const PairedComparison& c : s.comparisons) {
    const std::string interval =
        std::isfinite(c.difference.lower)
            ? fmt("[%+.1f, %+.1f]", 100 * c.difference.lower, 100 * c.difference.upper)
            : "";
    out += fmt("%-*s %3d %+8.1f  %-16s %6.2f %9s %9s %3d/%d\n", width, c.name.c_str(),
               c.participants, 100 * c.meanDifference, interval.c_str(), c.effectSize,
               pValue(c.pValue).c_str(), pValue(c.signTestP).c_str(), c.positive, c.negative);
  }
  return out;
}

std::string seedsPart(const Significance& s, uint64_t forestSeed) {
  if (s.seeds.empty()) return "";
  std::string out = fmt("\nOver %d forest seeds (%llu..%llu; same folds):\n", s.options.seeds,
                        (unsigned long long)forestSeed,
                        (unsigned long long)(forestSeed + uint64_t(s.options.seeds - 1)));
  out += fmt("%-38s %9s %8s %9s %9s\n", "number", "mean", "sd", "min", "max");
  for (const SeedSummary& n : s.seeds) {
    const bool percent = isAccuracy(n.key);
    const double scale = percent ? 100 : 1;
    out += fmt("%-38s %9s %8.*f %9s %9s\n", n.name.c_str(), value(n.mean, percent).c_str(),
               percent ? 2 : 4, scale * n.sd, value(n.min, percent).c_str(),
               value(n.max, percent).c_str());
  }
  return out;
}

}  // namespace

std::string intervalSuffix(const Significance& s, const std::string& key, bool percent) {
  const Interval* i = s.find(key);
  if (!i) return "";
  const std::string r = range(*i, percent);
  return r.empty() ? "" : " " + r;
}

std::string renderSignificance(const Analysis& a) {
  const Significance& s = a.significance;
  if (s.intervals.empty() && s.permutationTests.empty()) return "";
  std::string out = heading("Uncertainty and significance");
  out += intervalsPart(s);
  out += permutationPart(s);
  out += comparisonsPart(s);
  out += seedsPart(s, a.options.forest.seed);
  return out;
}

}  // namespace ta::app
