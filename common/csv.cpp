#include "common/csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>

#include "common/input_error.h"

namespace kart {
namespace {

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

}  // namespace

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

int CsvTable::columnIndex(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i);
  }
  throw InputError(
      source, 0, name,
      "no such column (the header has " + std::to_string(columns.size()) + " columns)");
}

std::vector<double> CsvTable::column(const std::string& name) const {
  const int index = columnIndex(name);
  std::vector<double> values;
  values.reserve(rows.size());
  for (const auto& row : rows) values.push_back(row[static_cast<std::size_t>(index)]);
  return values;
}

CsvTable readCsv(std::istream& in, const std::string& source,
                 const std::vector<std::string>& only) {
  CsvTable table;
  table.source = source;
  std::string line;
  int line_number = 0;
  bool have_header = false;
  std::size_t header_size = 0;
  std::vector<std::size_t> wanted;  // the file's column of each table column
  while (std::getline(in, line)) {
    ++line_number;
    const std::string text = trim(line);
    if (text.empty()) continue;
    if (!have_header) {
      const std::string header = text[0] == '#' ? trim(text.substr(1)) : text;
      table.columns = splitCsvLine(header);
      for (std::size_t i = 0; i < table.columns.size(); ++i) {
        const std::string& name = table.columns[i];
        if (name.empty()) throw InputError(source, line_number, "", "empty column name in header");
        if (std::find(table.columns.begin(), table.columns.begin() + static_cast<std::ptrdiff_t>(i),
                      name) != table.columns.begin() + static_cast<std::ptrdiff_t>(i)) {
          throw InputError(source, line_number, name, "column given twice in the header");
        }
      }
      header_size = table.columns.size();
      for (std::size_t i = 0; i < header_size; ++i) wanted.push_back(i);
      if (!only.empty()) {
        wanted.clear();
        for (const std::string& name : only)
          wanted.push_back(static_cast<std::size_t>(table.columnIndex(name)));
        table.columns = only;
      }
      have_header = true;
      continue;
    }
    if (text[0] == '#') continue;
    const auto fields = splitCsvLine(text);
    if (fields.size() != header_size) {
      throw InputError(source, line_number, "",
                       "expected " + std::to_string(header_size) + " columns, found " +
                           std::to_string(fields.size()));
    }
    std::vector<double> row(wanted.size());
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const std::string& field = fields[wanted[i]];
      const char* begin = field.data();
      const char* end = begin + field.size();
      if (!field.empty() && *begin == '+') ++begin;
      const auto [ptr, ec] = std::from_chars(begin, end, row[i]);
      if (field.empty() || ec != std::errc() || ptr != end) {
        throw InputError(source, line_number, table.columns[i], "'" + field + "' is not a number");
      }
      if (!std::isfinite(row[i])) {
        throw InputError(source, line_number, table.columns[i],
                         "'" + field + "' is not a finite number");
      }
    }
    table.rows.push_back(std::move(row));
    table.lines.push_back(line_number);
  }
  if (!have_header) throw InputError(source, 0, "", "empty file (no header)");
  return table;
}

CsvTable readCsvFile(const std::string& path, const std::vector<std::string>& only) {
  requireReadableFile(path);
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open file");
  return readCsv(in, path, only);
}

}  // namespace kart
