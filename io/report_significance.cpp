#include "io/report_significance.hpp"

#include "io/report_csv.hpp"
#include "io/report_json.hpp"

namespace ta::io {

using json = nlohmann::ordered_json;

json intervalJson(const Interval& i) {
  return {{"estimate", number(i.estimate)}, {"lower", number(i.lower)}, {"upper", number(i.upper)}};
}

namespace {

json permutationJson(const PermutationTest& t) {
  json null = json::array();
  for (double v : t.null)
    null.push_back(number(v));
  return {{"recogniser", t.recogniser},
          {"observed", number(t.observed)},
          {"permutations", t.null.size()},
          {"p_value", number(t.pValue)},
          {"null_mean", number(t.nullMean)},
          {"null_lower", number(quantile(t.null, 0.025))},
          {"null_upper", number(quantile(t.null, 0.975))},
          {"seconds", t.seconds},
          {"null", std::move(null)}};
}

}  // namespace

json comparisonJson(const PairedComparison& c) {
  return {{"comparison", c.name},
          {"participants", c.participants},
          {"mean_difference", number(c.meanDifference)},
          {"difference_interval", intervalJson(c.difference)},
          {"effect_size_dz", number(c.effectSize)},
          {"p_value", number(c.pValue)},
          {"p_value_exact", c.exact},
          {"positive", c.positive},
          {"negative", c.negative},
          {"sign_test_p_value", number(c.signTestP)}};
}

json significanceJson(const Significance& s) {
  json intervals = json::object();
  for (const NamedInterval& n : s.intervals) {
    json i = intervalJson(n.interval);
    i["name"] = n.name;
    intervals[n.key] = std::move(i);
  }
  json permutations = json::array();
  for (const PermutationTest& t : s.permutationTests)
    permutations.push_back(permutationJson(t));
  json comparisons = json::array();
  for (const PairedComparison& c : s.comparisons)
    comparisons.push_back(comparisonJson(c));
  json seeds = json::object();
  for (const SeedSummary& summary : s.seeds) {
    json values = json::array();
    for (double v : summary.values)
      values.push_back(number(v));
    seeds[summary.key] = {{"name", summary.name},         {"values", std::move(values)},
                          {"mean", number(summary.mean)}, {"sd", number(summary.sd)},
                          {"min", number(summary.min)},   {"max", number(summary.max)}};
  }
  return {{"bootstrap",
           {{"resamples", s.options.bootstrap.resamples},
            {"level", s.options.bootstrap.level},
            {"seed", s.options.bootstrap.seed},
            {"participants", s.participants}}},
          {"intervals", std::move(intervals)},
          {"permutation_tests", std::move(permutations)},
          {"paired_comparisons", std::move(comparisons)},
          {"seeds", {{"count", s.options.seeds}, {"numbers", std::move(seeds)}}}};
}

std::vector<std::pair<std::string, std::string>> significanceCsvTables(const Significance& s) {
  std::vector<std::pair<std::string, std::string>> tables;
  std::string intervals = "key,name,estimate,lower,upper\n";
  for (const NamedInterval& n : s.intervals)
    intervals += csvText(n.key) + "," + csvText(n.name) + "," + csvNumber(n.interval.estimate) +
                 "," + csvNumber(n.interval.lower) + "," + csvNumber(n.interval.upper) + "\n";
  tables.emplace_back("intervals.csv", std::move(intervals));
  if (!s.comparisons.empty()) {
    std::string out =
        "comparison,participants,mean_difference,lower,upper,effect_size_dz,p_value,positive,"
        "negative,sign_test_p_value\n";
    for (const PairedComparison& c : s.comparisons)
      out += csvText(c.name) + "," + std::to_string(c.participants) + "," +
             csvNumber(c.meanDifference) + "," + csvNumber(c.difference.lower) + "," +
             csvNumber(c.difference.upper) + "," + csvNumber(c.effectSize) + "," +
             csvNumber(c.pValue) + "," + std::to_string(c.positive) + "," +
             std::to_string(c.negative) + "," + csvNumber(c.signTestP) + "\n";
    tables.emplace_back("paired_comparisons.csv", std::move(out));
  }
  if (!s.permutationTests.empty()) {
    std::string tests =
        "recogniser,observed,permutations,p_value,null_mean,null_lower,null_upper\n";
    std::string null = "recogniser,permutation,accuracy\n";
    for (const PermutationTest& t : s.permutationTests) {
      tests += csvText(t.recogniser) + "," + csvNumber(t.observed) + "," +
               std::to_string(t.null.size()) + "," + csvNumber(t.pValue) + "," +
               csvNumber(t.nullMean) + "," + csvNumber(quantile(t.null, 0.025)) + "," +
               csvNumber(quantile(t.null, 0.975)) + "\n";
      for (size_t k = 0; k < t.null.size(); ++k)
        null += csvText(t.recogniser) + "," + std::to_string(k) + "," + csvNumber(t.null[k]) + "\n";
    }
    tables.emplace_back("permutation_tests.csv", std::move(tests));
    tables.emplace_back("permutation_null.csv", std::move(null));
  }
  if (!s.seeds.empty()) {
    std::string out = "key,name,mean,sd,min,max";
    for (size_t k = 0; k < s.seeds.front().values.size(); ++k)
      out += ",seed_run_" + std::to_string(k + 1);
    out += "\n";
    for (const SeedSummary& summary : s.seeds) {
      out += csvText(summary.key) + "," + csvText(summary.name) + "," + csvNumber(summary.mean) +
             "," + csvNumber(summary.sd) + "," + csvNumber(summary.min) + "," +
             csvNumber(summary.max);
      for (double v : summary.values)
        out += "," + csvNumber(v);
      out += "\n";
    }
    tables.emplace_back("seeds.csv", std::move(out));
  }
  return tables;
}

}  // namespace ta::io
