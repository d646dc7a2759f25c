#pragma once
// `touchaffect report --csv DIR`: one CSV file per table of the report, written all or none
// (io/atomic_file.hpp). Layouts are described in docs/report.md.
#include <string>
#include <utility>
#include <vector>

#include "core/evaluation/analysis.hpp"

namespace ta::io {

// Every table as (file name, CSV text), in a fixed order. Undefined values are empty cells.
std::vector<std::pair<std::string, std::string>> reportCsvTables(const Analysis& analysis);

// Creates `dir` if needed and writes every table into it, all or none (a failure leaves no table
// and removes the directory it created); returns the paths written, in a fixed order. `extra`
// tables (ablation.csv) are written with them, after them.
std::vector<std::string> writeReportCsv(
    const Analysis& analysis, const std::string& dir,
    const std::vector<std::pair<std::string, std::string>>& extra = {});

// The CSV text of single tables (also used by tests).
std::string lossTableCsv(const LossTable& pooled, const LossTable* individual,
                         const std::vector<Emotion>& emotions);
std::string matrixCsv(const Eigen::MatrixXd& m, const std::vector<std::string>& rowNames,
                      const std::vector<std::string>& colNames, const std::string& corner = "true");

// A cell: a number in %.10g ("" when not finite); a name, quoted when it holds , " or a newline.
std::string csvNumber(double v);
std::string csvText(const std::string& s);

}  // namespace ta::io
