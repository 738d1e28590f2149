// CsvWriter: header, one line per row, values that read back exactly, whole-file rewrites.
#include "scratch_dir.hpp"

#include <sphmix/io/csv.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

using sphmix::CsvWriter;
using sphmix_test::read_file;
using sphmix_test::ScratchDir;

namespace {
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}
std::vector<double> numbers_of(const std::string& line) {
  std::vector<double> out;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(std::strtod(cell.c_str(), nullptr));
  return out;
}
}  // namespace

TEST_CASE("header and rows, values exact", "[io][csv]") {
  ScratchDir dir("csv");
  const auto path = dir / "series/energy.csv";
  CsvWriter csv(path, {"time", "kinetic", "settlement"});
  CHECK(csv.rows() == 0);

  const double third = 1.0 / 3.0;
  csv.append({0.0, 0.1, -1e-300});
  csv.add_row(std::vector<double>{1e-3, third, 12345678.901234567});
  const std::array<double, 3> r3{2e-3, std::nextafter(1.0, 2.0), 6.02214076e23};
  csv.add_row(r3);
  // add_row alone does not touch the file: it still holds the one-row version.
  CHECK(lines_of(read_file(path)).size() == 2);
  csv.write();

  const auto lines = lines_of(read_file(path));
  REQUIRE(lines.size() == 1 + 3);
  CHECK(lines[0] == "time,kinetic,settlement");
  CHECK(lines[1] == "0,0.1,-1e-300");  // shortest exact form, not 0.10000000000000001
  CHECK(numbers_of(lines[2]) == std::vector<double>{1e-3, third, 12345678.901234567});
  CHECK(numbers_of(lines[3]) == std::vector<double>(r3.begin(), r3.end()));
  CHECK(csv.rows() == 3);
  CHECK(read_file(path) == csv.str());
  CHECK(dir.files() == std::vector<std::string>{"series/energy.csv"});
}

TEST_CASE("rows of the wrong width are refused", "[io][csv]") {
  ScratchDir dir("csv_width");
  CsvWriter csv(dir / "t.csv", {"a", "b"});
  CHECK_THROWS_AS(csv.add_row({1.0}), std::invalid_argument);
  CHECK_THROWS_AS(csv.add_row({1.0, 2.0, 3.0}), std::invalid_argument);
  CHECK(csv.rows() == 0);
  CHECK_THROWS_AS(CsvWriter(dir / "u.csv", {}), std::invalid_argument);
  CHECK(dir.files().empty());
}

TEST_CASE("column names that need quoting are quoted", "[io][csv]") {
  ScratchDir dir("csv_quote");
  CsvWriter csv(dir / "q.csv", {"plain", "force, N", "say \"hi\""});
  csv.append({1, 2, 3});
  CHECK(lines_of(read_file(dir / "q.csv"))[0] == "plain,\"force, N\",\"say \"\"hi\"\"\"");
}

TEST_CASE("rows restored from rows_text() rewrite the same file", "[io][csv]") {
  ScratchDir dir("csv_restore");
  CsvWriter a(dir / "a.csv", {"t", "x"});
  a.add_row({0.1, 1.0 / 3.0});
  a.add_row({0.2, -2.5e-300});
  a.write();
  CsvWriter b(dir / "b.csv", {"t", "x"});
  b.restore_rows(a.rows_text());
  CHECK(b.rows() == 2);
  b.add_row({0.3, 4.0});
  a.add_row({0.3, 4.0});
  a.write();
  b.write();
  CHECK(read_file(dir / "a.csv") == read_file(dir / "b.csv"));
  CHECK_THROWS_WITH(b.restore_rows("1,2\n3\n"), Catch::Matchers::Contains("restored row 2 has 1 values for 2 columns"));
  CHECK_THROWS_WITH(b.restore_rows("1,2"), Catch::Matchers::Contains("do not end with a line break"));
  CHECK(b.rows() == 3);  // a refused restore leaves the table as it was
}
