#pragma once
/// @file cbf_writer.hpp
/// Writer for the Conic Benchmark Format (CBF version 3), the inverse of read_cbf for the
/// problems CBF can hold exactly: a linear objective (P = 0), rows in the zero, nonnegative and
/// second-order cones, bounds that are 0 or infinite, integer variables. For those,
/// read_cbf(write_cbf(p)) gives p again bit for bit (numbers are printed with 17 significant
/// digits), up to the merging of adjacent linear cone blocks of one type, which the reader does.
/// Other finite bounds become extra L+ rows x_j - lb_j ≥ 0 / ub_j - x_j ≥ 0 after the problem's
/// rows; a quadratic objective must first be moved into a cone with epigraph_form.

#include <string>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp {

/// Writes the problem as CBF to path (gzip-compressed when path ends in ".gz"). Throws
/// std::invalid_argument when P has a nonzero entry or the problem is invalid, and
/// std::runtime_error when the file cannot be written. SOS1 groups and names are not written.
void write_cbf(const Problem& problem, const std::string& path);

/// The CBF text of the problem (what write_cbf writes).
std::string format_cbf(const Problem& problem);

/// The same problem with a linear objective: min ½xᵀPx + qᵀx + r becomes min τ + qᵀx + r over
/// (x, τ) with ½‖Fx‖² ≤ τ, FᵀF = P (F from an eigen-decomposition of P, rows with eigenvalue
/// ≤ 1e-14·max eigenvalue dropped), written as the second-order cone
/// ‖(Fx, τ - ½)‖ ≤ τ + ½ (since (τ + ½)² - (τ - ½)² = 2τ). τ is appended as the last variable
/// (τ ≥ 0 is implied). Returns the problem unchanged when P = 0.
Problem epigraph_form(const Problem& problem);

}  // namespace fmpc::miqp
