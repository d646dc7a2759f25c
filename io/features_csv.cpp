#include "io/features_csv.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>

#include "core/error.hpp"
#include "core/evaluation/cv.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"

namespace ta::io {

FeatureTable featureTable(const Study& study, const FeatureMatrix& x, int folds, uint64_t seed) {
  FeatureTable t;
  for (const Trial& trial : study.trials) {
    t.participant.push_back(trial.participant);
    t.emotion.push_back(trial.emotion);
    t.gesture.push_back(trial.gesture);
  }
  t.fold = stratifiedFolds(t.emotion, folds, seed);
  t.foldGesture = stratifiedFolds(t.gesture, folds, seed);
  t.pfold = stratifiedFoldsWithinGroups(t.emotion, t.participant, folds, seed);
  t.pfoldGesture = stratifiedFoldsWithinGroups(t.gesture, t.participant, folds, seed);
  t.x = x;
  return t;
}

std::string featuresCsv(const FeatureTable& t) {
  std::string out = "participant,emotion,gesture,fold,fold_gesture,pfold,pfold_gesture";
  for (int j = 0; j < t.x.cols(); ++j)
    out += ",f" + std::to_string(j);
  out += "\n";
  char buf[32];
  for (int i = 0; i < t.rows(); ++i) {
    for (int v :
         {t.participant[size_t(i)], t.emotion[size_t(i)], t.gesture[size_t(i)], t.fold[size_t(i)],
          t.foldGesture[size_t(i)], t.pfold[size_t(i)], t.pfoldGesture[size_t(i)]}) {
      out += std::to_string(v);
      out += ',';
    }
    for (int j = 0; j < t.x.cols(); ++j) {
      std::snprintf(buf, sizeof(buf), "%.9g", double(t.x(i, j)));
      out += buf;
      out += j + 1 < t.x.cols() ? ',' : '\n';
    }
  }
  return out;
}

void writeFeaturesCsv(const std::string& path, const FeatureTable& table) {
  writeFileAtomically(path, featuresCsv(table));
}

namespace {

bool isFeatureColumn(const std::string& name, int& index) {
  if (name.size() < 2 || (name[0] != 'f' && name[0] != 'F')) return false;
  for (size_t k = 1; k < name.size(); ++k)
    if (!std::isdigit(static_cast<unsigned char>(name[k]))) return false;
  if (name.size() > 8) return false;
  index = std::stoi(name.substr(1));
  return true;
}

}  // namespace

FeatureTable readFeaturesCsv(const std::string& path) {
  CsvReader reader = CsvReader::open(path, kMaxInputBytes, "feature table (CSV)");
  if (!reader.next()) throw InputError(path, "empty file: expected a header row");
  const CsvHeader header(reader);
  const int cParticipant = header.require("participant", reader);
  const int cEmotion = header.require("emotion", reader);
  const int cGesture = header.require("gesture", reader);
  const int cFold = header.find("fold"), cFoldG = header.find("fold_gesture");
  const int cPfold = header.find("pfold"), cPfoldG = header.find("pfold_gesture");
  std::map<int, int> features;  // feature index -> column
  for (size_t c = 0; c < header.size(); ++c) {
    int index = 0;
    if (isFeatureColumn(header.names()[c], index)) {
      if (!features.emplace(index, int(c)).second)
        throw InputError(reader.where(c, header.names()[c]), "duplicate feature column");
    }
  }
  if (features.empty())
    throw InputError(reader.where(), "no feature columns (named f0, f1, ...) in the header");
  int expected = 0;
  for (const auto& [index, column] : features)
    if (index != expected++)
      throw InputError(reader.where(), "feature columns must be f0..f" +
                                           std::to_string(features.size() - 1) + " without gaps");
  FeatureTable t;
  std::vector<float> values;
  const int p = int(features.size());
  while (reader.next()) {
    if (reader.size() != header.size())
      throw InputError(reader.where(), "expected " + std::to_string(header.size()) +
                                           " fields, found " + std::to_string(reader.size()));
    auto integer = [&](int column, std::vector<int>& out) {
      if (column < 0) {
        out.push_back(-1);
        return;
      }
      const std::string where = reader.where(size_t(column), header.names()[size_t(column)]);
      const int64_t v = parseInteger(reader[size_t(column)], where);
      if (v < -1 || v > 1000000) throw InputError(where, "expected an integer in -1..1000000");
      out.push_back(int(v));
    };
    integer(cParticipant, t.participant);
    integer(cEmotion, t.emotion);
    integer(cGesture, t.gesture);
    integer(cFold, t.fold);
    integer(cFoldG, t.foldGesture);
    integer(cPfold, t.pfold);
    integer(cPfoldG, t.pfoldGesture);
    for (const auto& [index, column] : features) {
      float v;
      if (!tryParseFloat(reader[size_t(column)], v))  // else parseFloat explains (or rounds)
        v = parseFloat(reader[size_t(column)],
                       reader.where(size_t(column), header.names()[size_t(column)]));
      values.push_back(v);
    }
  }
  if (t.participant.empty()) throw InputError(path, "no data rows");
  t.x = Eigen::Map<const FeatureMatrix>(values.data(), int64_t(t.participant.size()), p);
  return t;
}

const std::vector<int>& foldColumn(const FeatureTable& t, const std::string& name,
                                   const std::string& source) {
  const std::vector<int>* column = nullptr;
  if (name == "fold") column = &t.fold;
  if (name == "fold_gesture") column = &t.foldGesture;
  if (name == "pfold") column = &t.pfold;
  if (name == "pfold_gesture") column = &t.pfoldGesture;
  if (!column)
    throw InputError(
        source, "unknown fold column '" + name + "' (fold, fold_gesture, pfold, pfold_gesture)");
  if (std::any_of(column->begin(), column->end(), [](int f) { return f < 0; }))
    throw InputError(source, "fold column '" + name + "' is missing or has negative entries");
  return *column;
}

}  // namespace ta::io
