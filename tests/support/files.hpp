#pragma once
/// @file files.hpp
/// Files for the tests that write inputs and read outputs: a whole file as text, its line
/// count, and a folder of one test's own under the system's temporary directory, removed
/// again when the test ends.

#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fmpc_test {

/// The whole file (empty when it cannot be read).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The number of complete (newline-terminated) lines of `text`.
inline std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

/// A fresh, empty folder `fmpc_SUITE_PID_TEST` under the temporary directory, named for the
/// running test (and the process, so that parallel runs do not meet), removed with everything
/// in it on destruction. Only inside a running test.
class TempDir {
 public:
  TempDir() {
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("fmpc_" + std::string(test->test_suite_name()) + "_" + std::to_string(::getpid()) +
             "_" + test->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  /// The folder.
  const std::filesystem::path& path() const { return path_; }
  /// The path of `name` inside the folder (nothing is created).
  std::string sub(const std::string& name) const { return (path_ / name).string(); }
  /// Writes `text` to `name` inside the folder and returns the file's path.
  std::string file(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

}  // namespace fmpc_test
