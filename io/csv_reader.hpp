#pragma once
// A small, fast CSV reader (RFC 4180 plus what spreadsheets produce): quoted fields with ""
// escapes and embedded newlines, LF or CRLF line ends, a UTF-8 byte-order mark, blank lines at the
// end of the file. Fields are string_views into the file's text, so reading a row allocates nothing
// (except for quoted fields containing "" escapes). Unquoted fields are trimmed of spaces and tabs.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

#include "io/atomic_file.hpp"

namespace ta::io {

class CsvReader {
 public:
  // `path` is only used in error messages; `text` is the whole file (InputError when it is
  // gzip-compressed).
  CsvReader(std::string path, std::string text);
  // Reads the file at `path`, a regular file of at most `maxBytes` (InputError naming it, as a
  // `what`, when it cannot be read, is not a regular file or is larger).
  static CsvReader open(const std::string& path, std::uint64_t maxBytes = kMaxInputBytes,
                        const std::string& what = "CSV file");

  // Advances to the next record; false at the end of the file. Throws InputError on a blank line
  // in the middle of the file, an unterminated quoted field, or a field that is not UTF-8 text
  // (invalid UTF-8, or a control character other than tab and a quoted field's line ends).
  bool next();

  size_t size() const { return fields_.size(); }
  std::string_view operator[](size_t column) const { return fields_[column]; }
  const std::vector<std::string_view>& fields() const { return fields_; }
  int line() const { return line_; }  // 1-based line where the current record starts
  const std::string& path() const { return path_; }

  // "path:line" for the current record, and "path:line, column 3 (gesture)" for one of its fields.
  std::string where() const;
  std::string where(size_t column, std::string_view columnName = {}) const;

 private:
  std::string path_;
  std::string text_;
  size_t pos_ = 0;
  int nextLine_ = 1;
  int line_ = 0;
  std::vector<std::string_view> fields_;
  std::deque<std::string> unescaped_;  // storage for quoted fields with "" escapes (rare)
};

// The header row: column names (compared case-insensitively) and their positions. A name that
// comes twice is an InputError naming both columns.
class CsvHeader {
 public:
  CsvHeader() = default;
  explicit CsvHeader(const CsvReader& reader);

  // Position of `name`, or -1.
  int find(std::string_view name) const;
  // Position of `name`; InputError naming the file's header line when it is missing.
  int require(std::string_view name, const CsvReader& reader) const;
  const std::vector<std::string>& names() const { return names_; }
  size_t size() const { return names_.size(); }

 private:
  std::vector<std::string> names_;
};

// Cell parsers. Each throws InputError naming `where` and what was expected: a number, a finite
// number (NaN and Inf are rejected), an integer.
double parseDouble(std::string_view cell, const std::string& where);
float parseFloat(std::string_view cell, const std::string& where);
int64_t parseInteger(std::string_view cell, const std::string& where);

// Fast path for bulk numeric cells: returns false (without throwing) when the cell is not a finite
// float, so callers can build the error message only when needed.
inline bool tryParseFloat(std::string_view cell, float& out) {
  const char* first = cell.data();
  const char* last = first + cell.size();
  if (first != last && *first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last && first != last && std::isfinite(out);
}

bool equalsIgnoreCase(std::string_view a, std::string_view b);

}  // namespace ta::io
