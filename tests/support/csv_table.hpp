#pragma once
/// @file csv_table.hpp
/// Reading what the figure commands write, for the tests that check figures on their data: a
/// whole file as text (files.hpp), a CSV as named columns of cells, and whether the plot scripts
/// can run (Debian's /usr/bin/python3 with matplotlib).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/files.hpp"  // read_text

namespace fmpc_test {

/// Whether /usr/bin/python3 imports matplotlib (the figure scripts need it).
inline bool have_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
}

/// A CSV as columns of cells by header name; cells stay strings (empty cells stay empty).
using CsvColumns = std::map<std::string, std::vector<std::string>>;

/// Reads a CSV with a header line; every header name has a column, also when there are no rows.
/// A row shorter than the header gets empty cells; CRLF line ends are accepted.
inline CsvColumns read_csv_columns(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::string line;
  std::vector<std::string> head;
  CsvColumns csv;
  while (std::getline(f, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    if (head.empty()) {
      head = cells;
      for (const std::string& h : head) csv[h];
      continue;
    }
    for (std::size_t i = 0; i < head.size(); ++i)
      csv[head[i]].push_back(i < cells.size() ? cells[i] : "");
  }
  return csv;
}

}  // namespace fmpc_test
