#include "invjac/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"

namespace invjac {
namespace {

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  throw std::runtime_error("CSV has no column '" + name + "'");
}

CsvTable parseCsv(const std::string& text, const std::string& context) {
  CsvTable table;
  std::size_t pos = 0, line_no = 0;
  bool have_header = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    // No quoting is supported: a stray CR or other control byte would not
    // survive a write-read round trip, so it is an error, not data.
    for (const char c : line)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t')
        throw std::runtime_error(context + ": line " + std::to_string(line_no) + " holds a control character");
    std::vector<std::string> fields = splitFields(line);
    if (!have_header) {
      table.header = std::move(fields);
      have_header = true;
    } else if (fields.size() != table.header.size()) {
      throw std::runtime_error(context + ": line " + std::to_string(line_no) + " has " +
                               std::to_string(fields.size()) + " fields, the header has " +
                               std::to_string(table.header.size()));
    } else {
      table.rows.push_back(std::move(fields));
    }
  }
  if (!have_header) throw std::runtime_error(context + ": empty CSV (no header)");
  return table;
}

CsvTable readCsv(const std::string& path) { return parseCsv(readText(path), path); }

std::string formatCsv(const CsvTable& table) {
  std::string out;
  auto line = [&out](const std::vector<std::string>& fields) {
    if (fields.size() == 1 && fields[0].empty())
      throw std::invalid_argument("formatCsv: a row with one empty field would read back as a blank line");
    for (std::size_t i = 0; i < fields.size(); ++i) {
      for (const char c : fields[i])
        if (c == ',' || (static_cast<unsigned char>(c) < 0x20 && c != '\t'))
          throw std::invalid_argument("formatCsv: field '" + fields[i] + "' holds a comma or a control character");
      if (i) out += ',';
      out += fields[i];
    }
    out += '\n';
  };
  line(table.header);
  for (const auto& row : table.rows) line(row);
  return out;
}

void writeCsv(const std::string& path, const CsvTable& table) { writeTextAtomic(path, formatCsv(table)); }

std::string formatNumber(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("formatNumber: non-finite value");
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);  // shortest round trip
  return std::string(buf, r.ptr);
}

double parseNumber(const std::string& field, const std::string& what) {
  double v = 0;
  const char* first = field.data();
  const char* last = first + field.size();
  const auto r = std::from_chars(first, last, v);
  if (field.empty() || r.ec != std::errc() || r.ptr != last || !std::isfinite(v))
    throw std::runtime_error(what + ": '" + field + "' is not a finite number");
  return v;
}

long long parseInteger(const std::string& field, const std::string& what) {
  long long v = 0;
  const char* first = field.data();
  const char* last = first + field.size();
  const auto r = std::from_chars(first, last, v);
  if (field.empty() || r.ec != std::errc() || r.ptr != last)
    throw std::runtime_error(what + ": '" + field + "' is not an integer");
  return v;
}

}  // namespace invjac
