#pragma once
/// @file reader_entries.hpp
/// The coordinate entries the QPS and CBF readers collect before assembling sparse matrices,
/// and their duplicate check (internal; docs/miqp_readers.md).

#include <algorithm>
#include <string>
#include <tuple>
#include <vector>

#include "fmpc/miqp/text_input.hpp"

namespace fmpc::miqp::detail {

/// One (i, j, value) entry and the input line it was read from.
struct Entry {
  int i = 0;
  int j = 0;
  double value = 0.0;
  int line = 0;
};

/// Sorts `entries` in place by (i, j, line) and throws ParseError at the second of two entries
/// with the same (i, j): a file may give each coefficient once.
inline void check_duplicate_entries(std::vector<Entry>& entries, const char* what,
                                    const std::string& source) {
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.i, a.j, a.line) < std::tie(b.i, b.j, b.line);
  });
  for (std::size_t k = 1; k < entries.size(); ++k) {
    if (entries[k].i == entries[k - 1].i && entries[k].j == entries[k - 1].j) {
      throw ParseError(source, entries[k].line,
                       std::string("duplicate ") + what + " entry (first given on line " +
                           std::to_string(entries[k - 1].line) + ")");
    }
  }
}

}  // namespace fmpc::miqp::detail
