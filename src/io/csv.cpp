#include "invjac/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>

#include "invjac/core/atomic_file.hpp"

namespace invjac {
namespace {

constexpr const char* kUtf8Bom = "\xEF\xBB\xBF";

}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  throw std::runtime_error("CSV has no column '" + name + "'");
}

namespace {

// The dialect's rules, one line at a time (without its '\n').
class LineReader {
 public:
  LineReader(const std::string& context, const CsvRowHandler& on_row) : context_(context), on_row_(on_row) {}

  void line(std::string text) {
    ++line_no_;
    // A UTF-8 byte-order mark, as spreadsheet programs write one, is no data.
    if (line_no_ == 1 && text.rfind(kUtf8Bom, 0) == 0) text.erase(0, std::strlen(kUtf8Bom));
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.empty()) return;
    // No quoting is supported: a stray CR or other control byte would not
    // survive a write-read round trip, so it is an error, not data.
    for (const char c : text)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t')
        throw std::runtime_error(context_ + ": line " + std::to_string(line_no_) + " holds a control character");
    splitFields(text, fields_);
    if (!have_header_) {
      header_ = fields_;
      have_header_ = true;
      return;
    }
    if (fields_.size() != header_.size())
      throw std::runtime_error(context_ + ": line " + std::to_string(line_no_) + " has " +
                               std::to_string(fields_.size()) + " fields, the header has " +
                               std::to_string(header_.size()));
    on_row_(header_, fields_, ++rows_);
  }

  void finish() const {
    if (!have_header_) throw std::runtime_error(context_ + ": empty CSV (no header)");
  }
  const std::vector<std::string>& header() const { return header_; }

 private:
  static void splitFields(const std::string& line, std::vector<std::string>& out) {
    out.clear();
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }

  const std::string& context_;
  const CsvRowHandler& on_row_;
  std::vector<std::string> header_, fields_;
  std::size_t line_no_ = 0, rows_ = 0;
  bool have_header_ = false;
};

}  // namespace

CsvTable parseCsv(const std::string& text, const std::string& context) {
  CsvTable table;
  const CsvRowHandler keep = [&](const std::vector<std::string>&, const std::vector<std::string>& fields, std::size_t) {
    table.rows.push_back(fields);
  };
  LineReader reader(context, keep);
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    reader.line(text.substr(pos, end - pos));
    pos = end + 1;
  }
  reader.finish();
  table.header = reader.header();
  return table;
}

std::vector<std::string> forEachCsvRow(const std::string& path, const CsvRowHandler& on_row) {
  InputFile file(path);
  LineReader reader(path, on_row);
  std::string pending;
  std::vector<char> block(1 << 20);
  while (const std::size_t n = file.read(block.data(), block.size())) {
    std::size_t from = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (block[i] == '\n') {
        pending.append(block.data() + from, i - from);
        reader.line(std::move(pending));
        pending.clear();
        from = i + 1;
      }
    pending.append(block.data() + from, n - from);
  }
  if (!pending.empty()) reader.line(std::move(pending));
  reader.finish();
  return reader.header();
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
  if (!table.header.empty() && table.header[0].rfind(kUtf8Bom, 0) == 0)
    throw std::invalid_argument("formatCsv: the header starts with a byte-order mark, which would read back as none");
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
