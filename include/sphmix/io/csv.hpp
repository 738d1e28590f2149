#pragma once
/// \file
/// CsvWriter: a table of doubles (time series of energies, settlements, plate forces ...) kept
/// in memory and rewritten as a whole CSV file on every write().
///
/// Rewriting the whole file through AtomicFile, rather than appending, means a crash or kill at
/// any moment leaves the previous complete table, never a half-written last line, and a reader
/// polling the file always parses it. Values are written in their shortest exact form (see
/// detail::NumberFormatter), so the CSV reads back bit-for-bit.

#include <sphmix/io/atomic_file.hpp>
#include <sphmix/io/format.hpp>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sphmix {

namespace detail {

/// One CSV field per RFC 4180: quoted (with inner quotes doubled) only when it contains a
/// separator, a quote or a line break, so ordinary column names stay bare.
inline std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace detail

/// A CSV table with a fixed header, grown row by row and rewritten atomically by write().
class CsvWriter {
 public:
  /// A table for file `path` with the given column names (at least one).
  CsvWriter(std::filesystem::path path, std::vector<std::string> columns)
      : path_(std::move(path)), columns_(std::move(columns)) {
    if (columns_.empty()) throw std::invalid_argument("sphmix: CsvWriter needs at least one column");
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      if (c != 0) header_ += ',';
      header_ += detail::csv_field(columns_[c]);
    }
    header_ += '\n';
  }

  /// Appends a row in memory; it reaches the file at the next write(). Throws
  /// std::invalid_argument unless it has one value per column.
  void add_row(std::span<const double> values) {
    if (values.size() != columns_.size()) {
      throw std::invalid_argument("sphmix: CsvWriter '" + path_.string() + "': row has " +
                                  std::to_string(values.size()) + " values for " + std::to_string(columns_.size()) +
                                  " columns");
    }
    // Rows are kept as text: write() then costs one copy per row, not a reformat of the table.
    detail::NumberFormatter fmt;
    for (std::size_t c = 0; c < values.size(); ++c) {
      if (c != 0) body_ += ',';
      body_ += fmt(values[c]);
    }
    body_ += '\n';
    ++rows_;
  }
  void add_row(std::initializer_list<double> values) {
    add_row(std::span<const double>(values.begin(), values.size()));
  }

  /// Replaces the file with the header and every row so far (atomically, see AtomicFile).
  void write() const {
    AtomicFile file(path_);
    file.write(header_);
    file.write(body_);
    file.commit();
  }

  /// add_row(values) then write(): the usual call once per output interval.
  void append(std::initializer_list<double> values) {
    add_row(values);
    write();
  }
  void append(std::span<const double> values) {
    add_row(values);
    write();
  }

  /// The rows as text, without the header: what a checkpoint keeps so that a restarted run
  /// rewrites the same table (restore_rows puts it back).
  [[nodiscard]] const std::string& rows_text() const noexcept { return body_; }

  /// Replaces the rows by `text`, as rows_text() returned it. Throws std::invalid_argument
  /// unless every line ends with a line break and has one value per column.
  void restore_rows(std::string text) {
    std::size_t rows = 0;
    std::size_t begin = 0;
    while (begin < text.size()) {
      const std::size_t end = text.find('\n', begin);
      if (end == std::string::npos) {
        throw std::invalid_argument("sphmix: CsvWriter '" + path_.string() +
                                    "': restored rows do not end with a line break");
      }
      const auto fields =
          1 + static_cast<std::size_t>(std::count(text.begin() + static_cast<std::ptrdiff_t>(begin),
                                                  text.begin() + static_cast<std::ptrdiff_t>(end), ','));
      if (fields != columns_.size()) {
        throw std::invalid_argument("sphmix: CsvWriter '" + path_.string() + "': restored row " +
                                    std::to_string(rows + 1) + " has " + std::to_string(fields) + " values for " +
                                    std::to_string(columns_.size()) + " columns");
      }
      ++rows;
      begin = end + 1;
    }
    body_ = std::move(text);
    rows_ = rows;
  }

  /// The whole table as it would be written.
  [[nodiscard]] std::string str() const { return header_ + body_; }

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] const std::vector<std::string>& columns() const noexcept { return columns_; }
  /// Rows added so far (the header not counted).
  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }

 private:
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::string header_;
  std::string body_;
  std::size_t rows_ = 0;
};

}  // namespace sphmix
