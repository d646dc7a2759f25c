#pragma once
// `touchaffect report --csv DIR`: one CSV file per table of the report, each written atomically
// (io/atomic_file.hpp). Layouts are described in docs/report.md.
#include <string>
#include <vector>

#include "core/analysis.hpp"

namespace ta::io {

// Creates `dir` if needed; returns the paths written, in a fixed order. Undefined values are
// empty cells.
std::vector<std::string> writeReportCsv(const Analysis& analysis, const std::string& dir);

// The CSV text of single tables (also used by tests).
std::string lossTableCsv(const LossTable& pooled, const LossTable* individual,
                         const std::vector<Emotion>& emotions);
std::string matrixCsv(const Eigen::MatrixXd& m, const std::vector<std::string>& rowNames,
                      const std::vector<std::string>& colNames, const std::string& corner = "true");

}  // namespace ta::io
