#pragma once
// A small reader for the numeric CSV files of the project (tracks, reference lines, logs,
// data sets). Every value is checked: a row of the wrong length or a value that is not a
// finite number is an InputError naming the file, line and column.

#include <istream>
#include <string>
#include <vector>

namespace kart {

/// A numeric table: column names and rows of finite doubles, with the source line of each row.
struct CsvTable {
  std::string source;                     ///< file path or source name, for error messages
  std::vector<std::string> columns;       ///< column names from the header
  std::vector<std::vector<double>> rows;  ///< one entry per data row, each of columns.size()
  std::vector<int> lines;                 ///< 1-based source line of each row

  /// Index of the column `name`; throws InputError naming the column when absent.
  int columnIndex(const std::string& name) const;
  /// All values of column `name`.
  std::vector<double> column(const std::string& name) const;
};

/// Reads a numeric CSV from `in`. The first non-blank line is the header, written either
/// "# a,b,c" (the racetrack-database style) or "a,b,c". Blank lines are skipped; lines
/// starting with '#' after the header are comments. `source` names the input in errors.
/// With `only` non-empty just those columns are read (in that order; each must be in the
/// header) and the others, which may hold text, are skipped.
CsvTable readCsv(std::istream& in, const std::string& source,
                 const std::vector<std::string>& only = {});

/// Reads a numeric CSV file (or `only` its named columns); throws InputError if it cannot
/// be opened.
CsvTable readCsvFile(const std::string& path, const std::vector<std::string>& only = {});

/// Splits one CSV line at commas, trimming spaces around each field.
std::vector<std::string> splitCsvLine(const std::string& line);

}  // namespace kart
