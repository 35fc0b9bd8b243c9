// `fmpc solve --json` run as a separate process: its standard output is the JSON object alone,
// also with Bonmin, whose libraries print messages such as "Very small infeasibility" with
// printf on some footstep MIQCPs (footstep5_s1_001 of `fmpc gen footstep-miqcp --seed 1
// --steps 5` is one). The in-process runner of the other CLI tests cannot see this: the
// messages go to the process's file descriptor, not to the stream the command writes to.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "support/files.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

const std::string kFmpc = std::string(FMPC_BINARY_DIR) + "/bin/fmpc";

// Runs a shell command, returns its standard output (standard error discarded) and sets rc.
std::string run_stdout(const std::string& command, int& rc) {
  std::string out;
  FILE* p = ::popen((command + " 2>/dev/null").c_str(), "r");
  if (p == nullptr) {
    rc = -1;
    return out;
  }
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  rc = ::pclose(p);
  return out;
}

TEST(SolveStdout, BonminJsonIsTheObjectAloneOnAProblemWhereBonminPrints) {
  const fmpc_test::TempDir tmp;
  const fs::path dir = tmp.path();
  int rc = 0;
  run_stdout(kFmpc + " gen footstep-miqcp --out " + dir.string() + " --count 2 --seed 1 --steps 5",
             rc);
  ASSERT_EQ(rc, 0);
  const fs::path file = dir / "footstep5_s1_001.cbf";
  ASSERT_TRUE(fs::exists(file));
  const std::string out =
      run_stdout(kFmpc + " solve " + file.string() + " --solver bonmin --json", rc);
  ASSERT_EQ(rc, 0) << out;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(out)) << "stdout:\n" << out;
  EXPECT_EQ(j.at("solver"), "bonmin");
  EXPECT_EQ(j.at("status"), "optimal");
}

}  // namespace
}  // namespace fmpc::experiments
