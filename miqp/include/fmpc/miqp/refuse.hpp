#pragma once
/// @file refuse.hpp
/// The one form of a setup error in the toolkit: std::invalid_argument with
/// "FIELD: expected EXPECTED, got GOT" (ARCHITECTURE.md, conventions). Every folder's validation
/// throws through these two functions, so that messages read alike and the command line can pass
/// them on unchanged.

#include <sstream>
#include <stdexcept>
#include <string>

namespace fmpc::miqp {

/// Throws std::invalid_argument("FIELD: expected EXPECTED, got GOT").
[[noreturn]] inline void refuse(const std::string& field, const std::string& expected,
                                const std::string& got) {
  throw std::invalid_argument(field + ": expected " + expected + ", got " + got);
}

/// The same with a number, written as a default std::ostream writes it (6 significant digits).
[[noreturn]] inline void refuse(const std::string& field, const std::string& expected, double got) {
  std::ostringstream os;
  os << got;
  refuse(field, expected, os.str());
}

}  // namespace fmpc::miqp
