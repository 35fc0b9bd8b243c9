#pragma once
/// @file refuse.hpp
/// The one form of a setup error in the toolkit: std::invalid_argument with
/// "FIELD: expected EXPECTED, got GOT" (ARCHITECTURE.md, conventions), or "WHERE: WHAT" when the
/// message does not fit that pattern (a file that cannot be read, a structural mismatch). Every
/// folder's validation throws through these functions, so that messages read alike and the
/// command line can pass them on unchanged.

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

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

/// Throws std::invalid_argument("WHERE: WHAT"), for messages that name a source (a settings
/// struct, a file) and say in their own words what is wrong with it.
[[noreturn]] inline void fail(std::string_view where, const std::string& what) {
  throw std::invalid_argument(std::string(where) + ": " + what);
}

}  // namespace fmpc::miqp
