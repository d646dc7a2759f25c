#pragma once
// Square matrices from CSV: user loss matrices (asymmetric allowed) and external confusion
// matrices for `touchaffect evaluate`.
//
// Format: one row per line, comma-separated numbers; rows = TRUE class e1..eN, columns = DECIDED
// class. Blank lines and lines starting with '#' are ignored. An optional header row (any
// non-numeric cell, e.g. ",e1,e2,...") and an optional leading label column (e.g. "e1,...") are
// recognised; with the classes given, their labels (a class's code or name, any case) say which
// class each column and row is, and the matrix is reordered to the classes' order (a label that
// names no class, or one class twice, is an error). A UTF-8 byte-order mark and CRLF line ends are
// accepted.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/evaluation/losses.hpp"

namespace ta::io {

struct MatrixCsvOptions {
  int size = 9;                  // expected rows and columns
  std::string what = "value";    // used in messages: "loss", "count"
  std::vector<Emotion> classes;  // the rows' and columns' classes, in order; empty: unchecked
};

// Parses `text` (from `path`, used in messages). Every cell must be a finite number >= 0.
// Throws InputError("path:line:column", ...) naming what was expected.
Eigen::MatrixXd parseMatrixCsv(const std::string& path, const std::string& text,
                               const MatrixCsvOptions& options);
Eigen::MatrixXd readMatrixCsv(const std::string& path, const MatrixCsvOptions& options);

struct LossCsvOptions {
  int size = 9;
  bool normalise = true;  // scale so the largest entry is 1 (docs/method.md#losses: max 1)
  std::string key;        // the loss's key in reports; empty = "custom"
};
// A user loss: loss(i, j) = cost of deciding j when the truth is i. Rejects an all-zero matrix
// when normalising (it cannot be scaled to max 1).
// `classes` as MatrixCsvOptions::classes.
Loss readLossMatrixCsv(const std::string& path, const LossCsvOptions& options = {},
                       const std::vector<Emotion>& classes = {});

// A confusion matrix of counts (rows true, columns decided); non-integer counts are accepted
// (e.g. a published row-normalised matrix), a total that overflows a double is not.
Eigen::MatrixXd readConfusionCsv(const std::string& path, int size = 9,
                                 const std::vector<Emotion>& classes = {});

}  // namespace ta::io
