#include "io/loss_matrix_csv.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"

namespace ta::io {
namespace {

struct Cell {
  std::string text;
  int column = 1;  // 1-based character column where the cell starts
};

// "loss" -> "losses", "count" -> "counts".
std::string plural(const std::string& noun) {
  return noun + (!noun.empty() && noun.back() == 's' ? "es" : "s");
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<Cell> splitCells(const std::string& line) {
  std::vector<Cell> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    const std::string raw =
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t lead = raw.find_first_not_of(" \t");
    cells.push_back({trim(raw), int(start + (lead == std::string::npos ? 0 : lead)) + 1});
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

bool parseNumber(const std::string& s, double& value) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

bool isNumber(const std::string& s) {
  double v;
  return parseNumber(s, v);
}

// The class each labelled column (or row) is, from its labels: a permutation of 0..n-1.
// `labels` are the header's (or label column's) cells; `where` locates cell k.
std::vector<int> classOrder(const std::vector<Cell>& labels, const std::vector<Emotion>& classes,
                            const std::function<std::string(size_t)>& where, const char* axis) {
  std::vector<int> order(labels.size(), -1);
  std::vector<size_t> seenAt(classes.size(), labels.size());
  std::string expected;
  for (const Emotion& e : classes)
    expected += (expected.empty() ? "" : ", ") + e.code;
  for (size_t k = 0; k < labels.size(); ++k) {
    const std::string& label = labels[k].text;
    for (size_t c = 0; c < classes.size(); ++c)
      if (equalsIgnoreCase(label, classes[c].code) || equalsIgnoreCase(label, classes[c].name))
        order[k] = int(c);
    if (order[k] < 0)
      throw InputError(where(k), std::string(axis) + " label '" + label +
                                     "' names no class; expected one of " + expected +
                                     " (or their names)");
    size_t& first = seenAt[size_t(order[k])];
    if (first < labels.size())
      throw InputError(where(k), std::string(axis) + " label '" + label + "' names " +
                                     classes[size_t(order[k])].code + " again (as the " + axis +
                                     " label '" + labels[first].text +
                                     "' does); expected each class once");
    first = k;
  }
  return order;
}

}  // namespace

Eigen::MatrixXd parseMatrixCsv(const std::string& path, const std::string& text,
                               const MatrixCsvOptions& options) {
  const int n = options.size;
  auto at = [&](int line, int column) {
    return path + ":" + std::to_string(line) + ":" + std::to_string(column);
  };
  Eigen::MatrixXd m(n, n);
  int row = 0;
  int lineNo = 0;
  bool first = true;
  bool labelColumn = false;
  std::vector<int> columnClass, rowClass;  // from the header and the label column, when checked
  const bool checked = int(options.classes.size()) == n;
  size_t pos = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string trimmed = trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    std::vector<Cell> cells = splitCells(line);
    if (first) {
      first = false;
      // A header row has a non-numeric cell after the (possibly blank) corner cell.
      bool header = false;
      for (size_t c = 1; c < cells.size(); ++c)
        header |= !isNumber(cells[c].text);
      if (cells.size() == 1 && !isNumber(cells[0].text)) header = true;
      if (header) {
        if (checked) {
          // The decided class of each column: the header's last n cells (the first of n + 1 is
          // the corner above the label column).
          if (int(cells.size()) != n && int(cells.size()) != n + 1)
            throw InputError(at(lineNo, 1), "a header of " + std::to_string(cells.size()) +
                                                " cells; expected the " + std::to_string(n) +
                                                " column labels (after a corner cell)");
          const std::vector<Cell> labels(cells.end() - n, cells.end());
          columnClass = classOrder(
              labels, options.classes, [&](size_t k) { return at(lineNo, labels[k].column); },
              "column");
        }
        continue;
      }
    }
    if (row == 0) labelColumn = int(cells.size()) == n + 1 && !isNumber(cells[0].text);
    if (labelColumn && checked && row < n) {
      const std::vector<Cell> label(cells.begin(), cells.begin() + 1);
      const int c = classOrder(
          label, options.classes, [&](size_t) { return at(lineNo, cells[0].column); }, "row")[0];
      for (int earlier = 0; earlier < row; ++earlier)
        if (rowClass[size_t(earlier)] == c)
          throw InputError(at(lineNo, cells[0].column),
                           "row label '" + cells[0].text + "' names " +
                               options.classes[size_t(c)].code + " again (as row " +
                               std::to_string(earlier + 1) + " does); expected each class once");
      rowClass.push_back(c);
    }
    if (labelColumn) cells.erase(cells.begin());
    if (row >= n)
      throw InputError(at(lineNo, 1), "expected " + std::to_string(n) + " rows of " +
                                          plural(options.what) + " (rows = true e1..e" +
                                          std::to_string(n) + "), found more");
    if (int(cells.size()) != n)
      throw InputError(at(lineNo, 1), "expected " + std::to_string(n) + " comma-separated " +
                                          plural(options.what) + ", found " +
                                          std::to_string(cells.size()));
    for (int c = 0; c < n; ++c) {
      const Cell& cell = cells[size_t(c)];
      double v = 0;
      if (!parseNumber(cell.text, v))
        throw InputError(at(lineNo, cell.column),
                         "expected a number (" + options.what + "), found '" + cell.text + "'");
      if (!std::isfinite(v))
        throw InputError(at(lineNo, cell.column),
                         "expected a finite " + options.what + ", found '" + cell.text + "'");
      if (v < 0)
        throw InputError(at(lineNo, cell.column),
                         "expected a non-negative " + options.what + ", found " + cell.text);
      m(row, c) = v;
    }
    ++row;
  }
  if (row < n)
    throw InputError(path, "expected " + std::to_string(n) + " rows of " + plural(options.what) +
                               ", found " + std::to_string(row));
  if (columnClass.empty() && rowClass.empty()) return m;
  // Rows and columns to the classes' order.
  Eigen::MatrixXd ordered(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      ordered(rowClass.empty() ? r : rowClass[size_t(r)],
              columnClass.empty() ? c : columnClass[size_t(c)]) = m(r, c);
  return ordered;
}

Eigen::MatrixXd readMatrixCsv(const std::string& path, const MatrixCsvOptions& options) {
  return parseMatrixCsv(
      path,
      readFile(path, kMaxTableBytes,
               options.what == "count" ? "confusion matrix (CSV)" : options.what + " matrix (CSV)"),
      options);
}

Loss readLossMatrixCsv(const std::string& path, const LossCsvOptions& options,
                       const std::vector<Emotion>& classes) {
  Loss loss;
  loss.key = options.key.empty() ? "custom" : options.key;
  loss.name = "user loss (" + path + ")";
  loss.matrix = readMatrixCsv(path, {options.size, "loss", classes});
  if (options.normalise) {
    if (!(loss.matrix.maxCoeff() > 0))
      throw InputError(path,
                       "a loss matrix with every entry 0 cannot be normalised to a maximum "
                       "of 1");
    loss.matrix = normaliseToMaxOne(loss.matrix);
  }
  return loss;
}

Eigen::MatrixXd readConfusionCsv(const std::string& path, int size,
                                 const std::vector<Emotion>& classes) {
  const Eigen::MatrixXd counts = readMatrixCsv(path, {size, "count", classes});
  // Every total the evaluation forms (row sums, the number of samples) must be a number.
  if (!std::isfinite(counts.sum()))
    throw InputError(path,
                     "the counts add up to more than a double holds (about 1.8e308); "
                     "expected counts of samples");
  return counts;
}

}  // namespace ta::io
