#pragma once
/// @file cbf_reader.hpp
/// Reader for the Conic Benchmark Format (CBF, versions 1-3) restricted to what the convex core
/// solves: scalar variables and constraints in the cones F, L+, L-, L=, Q, QR; INT; OBJSENSE;
/// OBJACOORD, OBJBCOORD, ACOORD, BCOORD. Semidefinite, exponential and power parts are refused
/// with a ParseError naming the line.
///
/// Conversion (see docs/miqp_readers.md): a CBF constraint g = A_c x + b_c ∈ K becomes
/// A x + s = b, s ∈ K with A = -A_c, b = b_c (L+, L=, Q), or A = A_c, b = -b_c (L-, so s = -g);
/// a rotated cone QR (2 g1 g2 ≥ ‖g3..‖², g1, g2 ≥ 0) becomes the second-order cone of
/// ((g1 + g2)/√2, (g1 - g2)/√2, g3, ...); F rows are dropped. Rows follow the CON cones in file
/// order, then the Q / QR variable cones as rows -x + s = 0. VAR L+ / L- / L= become bounds.
/// OBJSENSE MAX negates q and r.

#include <string>
#include <string_view>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::miqp {

/// Reads a CBF file (gzip-compressed if it is a gzip stream). Throws ParseError.
Problem read_cbf(const std::string& path);

/// Parses CBF text; `source_name` is used in error messages. Throws ParseError.
Problem parse_cbf(std::string_view text, const std::string& source_name = "<string>");

}  // namespace fmpc::miqp
