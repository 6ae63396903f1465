#pragma once
// Minimal CSV for invjac's own files: a header row, then rows of plain
// fields (no quoting: names and numbers only). Numbers are written in the
// shortest form that reads back to the same double.
#include <functional>
#include <string>
#include <vector>

namespace invjac {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  // Index of a header column; throws std::runtime_error naming it when absent.
  std::size_t column(const std::string& name) const;
};

// Parses CSV text (LF or CRLF line ends; blank lines skipped); every row
// must have as many fields as the header. Throws std::runtime_error naming
// `context` and the line, also for control characters inside a line.
CsvTable parseCsv(const std::string& text, const std::string& context = "CSV");
CsvTable readCsv(const std::string& path);
// Streams a CSV file through the same rules: `on_row(header, fields, row)`
// for each data row (row numbered from 1), the file read in 1 MB blocks,
// so a file of millions of rows costs one line of memory here. Returns the
// header (also when there is no row).
using CsvRowHandler = std::function<void(const std::vector<std::string>& header,
                                         const std::vector<std::string>& fields, std::size_t row)>;
std::vector<std::string> forEachCsvRow(const std::string& path, const CsvRowHandler& on_row);
// Throws std::invalid_argument for what would not read back the same: a
// field holding a comma or a control character, a row of one empty field.
std::string formatCsv(const CsvTable& table);
void writeCsv(const std::string& path, const CsvTable& table);  // atomic

// Shortest round-trip decimal form of a double ("0.1", "3", "-1.5e-07").
std::string formatNumber(double value);
// Strict parse of a whole field as a finite double / integer; throws
// std::runtime_error naming `what` on anything else.
double parseNumber(const std::string& field, const std::string& what);
long long parseInteger(const std::string& field, const std::string& what);

}  // namespace invjac
