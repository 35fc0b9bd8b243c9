#pragma once
/// @file qps_reader.hpp
/// Reader for QPS / MPS files (fixed and free format, with QUADOBJ / QMATRIX / QSECTION,
/// RANGES, every BOUNDS kind but SC, MARKER integers, OBJSENSE), into the conic Problem form.
///
/// Row map (see docs/miqp_readers.md): A's rows are the equality rows (E rows without a range, in
/// file order) as one zero cone, followed by one nonnegative cone holding every inequality side
/// in file order: an upper side aᵀx ≤ u is the row (a, u), a lower side aᵀx ≥ l the row (-a, -l).
/// A row with two sides (ranged L/G rows, E rows with a nonzero range) gives its upper side first,
/// then its lower side, named "NAME:upper" and "NAME:lower"; one-sided rows keep their name. Free
/// rows (N) other than the objective are dropped. The objective row's RHS value v gives r = -v.
/// OBJSENSE MAX negates P, q and r (the Problem minimizes -f).

#include <string>
#include <string_view>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::miqp {

/// Reads a QPS/MPS file (gzip-compressed if it is a gzip stream). Throws ParseError.
Problem read_qps(const std::string& path);

/// Parses QPS/MPS text; `source_name` is used in error messages. Throws ParseError.
Problem parse_qps(std::string_view text, const std::string& source_name = "<string>");

}  // namespace fmpc::miqp
