#include "io/csv_reader.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace ta::io {
namespace {

bool isBlank(char c) {
  return c == ' ' || c == '\t';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (isBlank(s.front()) || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (isBlank(s.back()) || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::string quoteCell(std::string_view cell) {
  constexpr size_t kMax = 40;
  std::string s(cell.substr(0, kMax));
  if (cell.size() > kMax) s += "...";
  return "'" + s + "'";
}

// The length of the valid UTF-8 sequence at s[i] (1 for ASCII), or 0 when it is not one: overlong
// forms, surrogates and code points beyond U+10FFFF are invalid (RFC 3629).
size_t utf8SequenceLength(std::string_view s, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char b = byte(i);
  if (b < 0x80) return 1;
  size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
  if (b >= 0xC2 && b <= 0xDF) {
    n = 2;
  } else if (b >= 0xE0 && b <= 0xEF) {
    n = 3;
    if (b == 0xE0) lo = 0xA0;
    if (b == 0xED) hi = 0x9F;
  } else if (b >= 0xF0 && b <= 0xF4) {
    n = 4;
    if (b == 0xF0) lo = 0x90;
    if (b == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size() || byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (size_t k = 2; k < n; ++k)
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  return n;
}

// Why a field is not text (invalid UTF-8, or a control character other than tab and the line
// ends of a quoted field), or "".
std::string textProblem(std::string_view field) {
  for (size_t i = 0; i < field.size();) {
    const unsigned char c = static_cast<unsigned char>(field[i]);
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", unsigned(c));
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F)
      return std::string("control character ") + hex + " at byte " + std::to_string(i + 1) +
             " of the field; expected text without control characters";
    const size_t n = utf8SequenceLength(field, i);
    if (n == 0)
      return std::string("invalid UTF-8 (byte ") + hex + " at byte " + std::to_string(i + 1) +
             " of the field); expected UTF-8 text";
    i += n;
  }
  return "";
}

// True when every byte is printable ASCII or a tab, LF or CR: the field needs no closer look.
bool plainAscii(std::string_view field) {
  unsigned bad = 0;
  for (char ch : field) {
    const auto c = static_cast<unsigned char>(ch);
    bad |= unsigned(c >= 0x7F) | unsigned(c < 0x20 && c != '\t' && c != '\n' && c != '\r');
  }
  return bad == 0;
}

}  // namespace

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

CsvReader::CsvReader(std::string path, std::string text)
    : path_(std::move(path)), text_(std::move(text)) {
  if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // UTF-8 byte-order mark
  if (text_.compare(0, 2, "\x1F\x8B") == 0)
    throw InputError(path_,
                     "gzip-compressed data (the file starts with the gzip magic bytes 1f 8b); "
                     "expected a plain-text CSV file: decompress it first");
}

CsvReader CsvReader::open(const std::string& path, std::uint64_t maxBytes,
                          const std::string& what) {
  return CsvReader(path, readFile(path, maxBytes, what));
}

std::string CsvReader::where() const {
  return path_ + ":" + std::to_string(line_);
}

std::string CsvReader::where(size_t column, std::string_view columnName) const {
  std::string s = where() + ", column " + std::to_string(column + 1);
  if (!columnName.empty()) s += " (" + std::string(columnName) + ")";
  return s;
}

bool CsvReader::next() {
  fields_.clear();
  unescaped_.clear();
  const size_t n = text_.size();
  if (pos_ >= n) return false;

  // A blank line: the end of the file if only blank lines follow, else an error (a missing record
  // in the middle of a trial would silently shift the time axis).
  {
    size_t p = pos_;
    while (p < n && (isBlank(text_[p]) || text_[p] == '\r'))
      ++p;
    if (p == n || text_[p] == '\n') {
      size_t q = p;
      while (q < n && (isBlank(text_[q]) || text_[q] == '\r' || text_[q] == '\n'))
        ++q;
      if (q == n) {
        pos_ = n;
        return false;
      }
      line_ = nextLine_;
      throw InputError(where(), "blank line in the middle of the file; expected a record");
    }
  }

  line_ = nextLine_;
  const char* s = text_.data();
  while (true) {
    size_t p = pos_;
    while (p < n && isBlank(s[p]))
      ++p;
    bool endOfRecord = false;
    if (p < n && s[p] == '"') {
      // Quoted field: runs to the closing quote, "" is a literal quote, newlines allowed.
      const size_t start = ++p;
      bool escaped = false;
      while (true) {
        if (p >= n) throw InputError(where(), "unterminated quoted field; expected a closing '\"'");
        if (s[p] == '"') {
          if (p + 1 < n && s[p + 1] == '"') {
            escaped = true;
            p += 2;
            continue;
          }
          break;
        }
        if (s[p] == '\n') ++nextLine_;
        ++p;
      }
      std::string_view raw(s + start, p - start);
      ++p;  // closing quote
      if (escaped) {
        std::string& out = unescaped_.emplace_back();
        out.reserve(raw.size());
        for (size_t i = 0; i < raw.size(); ++i) {
          out += raw[i];
          if (raw[i] == '"') ++i;  // skip the second quote of ""
        }
        fields_.emplace_back(out);
      } else {
        fields_.emplace_back(raw);
      }
      while (p < n && (isBlank(s[p]) || s[p] == '\r'))
        ++p;
      if (p < n && s[p] != ',' && s[p] != '\n')
        throw InputError(where(fields_.size() - 1),
                         "unexpected text after a closing quote; expected ',' or the end of line");
    } else {
      const size_t start = p;
      while (p < n && s[p] != ',' && s[p] != '\n')
        ++p;
      fields_.emplace_back(trim(std::string_view(s + start, p - start)));
    }
    if (p >= n) {
      endOfRecord = true;
      pos_ = n;
    } else if (s[p] == '\n') {
      endOfRecord = true;
      pos_ = p + 1;
      ++nextLine_;
    } else {
      pos_ = p + 1;  // ','
    }
    if (endOfRecord) break;
  }
  for (size_t c = 0; c < fields_.size(); ++c)
    if (!plainAscii(fields_[c]))
      if (const std::string problem = textProblem(fields_[c]); !problem.empty())
        throw InputError(where(c), problem);
  return true;
}

CsvHeader::CsvHeader(const CsvReader& reader) {
  names_.reserve(reader.size());
  std::map<std::string, size_t> firstColumn;  // lower-cased name -> column
  for (std::string_view f : reader.fields()) {
    const size_t column = names_.size();
    names_.emplace_back(f);
    if (f.empty()) continue;  // the readers name what an empty column name should be
    std::string key(f);
    for (char& c : key)
      c = char(std::tolower(static_cast<unsigned char>(c)));
    if (auto [it, fresh] = firstColumn.emplace(key, column); !fresh)
      throw InputError(reader.where(column),
                       "duplicate column '" + std::string(f) + "' (also column " +
                           std::to_string(it->second + 1) + "); expected each column once");
  }
}

int CsvHeader::find(std::string_view name) const {
  for (size_t i = 0; i < names_.size(); ++i)
    if (equalsIgnoreCase(names_[i], name)) return int(i);
  return -1;
}

int CsvHeader::require(std::string_view name, const CsvReader& reader) const {
  const int i = find(name);
  if (i < 0)
    throw InputError(reader.path() + ":1", "missing header column '" + std::string(name) + "'");
  return i;
}

double parseDouble(std::string_view cell, const std::string& where) {
  const std::string_view original = cell;
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  double v = 0;
  auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (cell.empty() || ptr != cell.data() + cell.size() ||
      (ec != std::errc() && ec != std::errc::result_out_of_range))
    throw InputError(where, "expected a number, got " + quoteCell(original));
  if (ec == std::errc::result_out_of_range) {
    // Below the smallest subnormal: rounds to 0 (as a float32 cell does); beyond ±1.8e308: out.
    v = std::strtod(std::string(cell).c_str(), nullptr);
    if (std::isfinite(v)) return v;
    throw InputError(where, "expected a finite number, got " + quoteCell(original) +
                                " (beyond the largest double, ±1.8e308)");
  }
  if (!std::isfinite(v))
    throw InputError(where, "expected a finite number, got " + quoteCell(original) +
                                " (NaN and Inf are not allowed)");
  return v;
}

float parseFloat(std::string_view cell, const std::string& where) {
  float v = 0;
  if (tryParseFloat(cell, v)) return v;
  // Slow path: tell a non-number from NaN/Inf/out of range.
  const std::string_view original = cell;
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (cell.empty() || ptr != cell.data() + cell.size() ||
      (ec != std::errc() && ec != std::errc::result_out_of_range))
    throw InputError(where, "expected a number, got " + quoteCell(original));
  if (ec == std::errc::result_out_of_range) {
    // Too small for float32 (below its smallest subnormal): it rounds, to a subnormal or to 0, as
    // any float32 conversion does. Only magnitudes beyond float32's largest are out of range.
    const double d = std::strtod(std::string(cell).c_str(), nullptr);
    if (std::isfinite(d) && std::fabs(d) <= double(std::numeric_limits<float>::max()))
      return float(d);
    throw InputError(where, "expected a finite number, got " + quoteCell(original) +
                                " (beyond float32's largest, ±3.4e38)");
  }
  throw InputError(where, "expected a finite number, got " + quoteCell(original) +
                              " (NaN and Inf are not allowed)");
}

int64_t parseInteger(std::string_view cell, const std::string& where) {
  const std::string_view original = cell;
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  int64_t v = 0;
  auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size())
    throw InputError(where, "expected an integer, got " + quoteCell(original));
  return v;
}

}  // namespace ta::io
