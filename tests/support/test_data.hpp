#pragma once
/// @file test_data.hpp
/// Path of a file in tests/data/ of the source tree (FMPC_SOURCE_DIR is set by
/// tests/CMakeLists.txt).

#include <string>

namespace fmpc_test {

inline std::string data_path(const std::string& file) {
  return std::string(FMPC_SOURCE_DIR) + "/tests/data/" + file;
}

}  // namespace fmpc_test
