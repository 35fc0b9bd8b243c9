// A sweep run by the real `fmpc` binary, killed by SIGKILL in the middle of the run (twice), then
// resumed, gives exactly the rows of an uninterrupted run, and no case is computed twice.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <set>
#include <thread>

#include "fmpc/experiments/sweep.hpp"
#include "support/files.hpp"

extern char** environ;

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

const std::string kFmpc = std::string(FMPC_BINARY_DIR) + "/bin/fmpc";

// 96 cases of a few milliseconds each (20000 Monte Carlo samples).
const char* kSpec =
    "name: kill_test\n"
    "kind: capturability\n"
    "base:\n"
    "  com_height: 0.9\n"
    "  max_steps: 4\n"
    "  samples: 20000\n"
    "  sample_radius: 1.0\n"
    "parameters:\n"
    "  min_step_time: {from: 0.25, to: 0.95, count: 8}\n"
    "  max_step_length: [0.3, 0.5, 0.7]\n"
    "  foot_radius: [0.0, 0.05]\n"
    "  cmp_margin: [0.0, 0.06]\n";
constexpr std::size_t kCases = 96;

using fmpc_test::count_lines;
using fmpc_test::read_text;

std::size_t complete_lines(const fs::path& path) { return count_lines(read_text(path)); }

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(kFmpc.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, kFmpc.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Starts a run and kills it with SIGKILL once at least `at_least` cases are in the journal; returns
// the number of complete journal lines at the kill (the run must not have finished by then).
std::size_t run_and_kill(const std::vector<std::string>& args, const fs::path& journal,
                         std::size_t at_least, const fs::path& log) {
  const pid_t pid = spawn(args, log);
  EXPECT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(journal) && complete_lines(journal) >= at_least) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), 128 + SIGKILL) << read_text(log);
  return complete_lines(journal);
}

// Runs `spec_text` once uninterrupted and once killed twice and resumed, in fresh folders of
// the running test, and checks that the tables are identical and every case is in the journal
// once.
void expect_resume_after_kills_matches(const char* spec_text, std::size_t cases) {
  ASSERT_TRUE(fs::exists(kFmpc)) << kFmpc;
  const fmpc_test::TempDir tmp;
  const fs::path dir = tmp.path();
  const fs::path spec = tmp.file("spec.yaml", spec_text);
  const fs::path log = dir / "log.txt";

  const fs::path full = dir / "full", killed = dir / "killed";
  ASSERT_EQ(wait_exit(spawn({"sweep", spec.string(), "--out", full.string(), "--jobs", "2"}, log)),
            0)
      << read_text(log);
  const std::string expected = read_text(full / "results.csv");
  ASSERT_EQ(count_lines(expected), cases + 1);

  const std::vector<std::string> args{"sweep",  spec.string(), "--out",      killed.string(),
                                      "--jobs", "2",           "--progress", "lines"};
  std::vector<std::string> resume = args;
  resume.push_back("--resume");
  const std::size_t first = run_and_kill(args, killed / "journal.jsonl", 10, log);
  EXPECT_LT(first, cases) << "the run finished before the kill: make the cases slower";
  EXPECT_FALSE(fs::exists(killed / "results.csv"));
  const std::size_t second = run_and_kill(resume, killed / "journal.jsonl", first + 20, log);
  EXPECT_LT(second, cases);
  EXPECT_GE(second, first);
  ASSERT_EQ(wait_exit(spawn(resume, log)), 0) << read_text(log);

  EXPECT_EQ(read_text(killed / "results.csv"), expected);
  // Every case once in the journal: nothing finished was computed again.
  const std::vector<SweepRow> rows = read_sweep_journal((killed / "journal.jsonl").string());
  std::set<std::size_t> indices;
  for (const SweepRow& r : rows) indices.insert(r.index);
  EXPECT_EQ(rows.size(), cases);
  EXPECT_EQ(indices.size(), cases);
}

TEST(SweepResume, KilledTwiceAndResumedGivesTheRowsOfAnUninterruptedRun) {
  expect_resume_after_kills_matches(kSpec, kCases);
}

// The same with a bisection and its check of monotonicity (bisection.verify): 96 cases of 13
// bisection and 4 verification evaluations with 2000 Monte Carlo samples each.
const char* kVerifiedSpec =
    "name: kill_test_verified\n"
    "kind: capturability\n"
    "base:\n"
    "  com_height: 0.9\n"
    "  max_steps: 4\n"
    "  samples: 2000\n"
    "  sample_radius: 1.0\n"
    "parameters:\n"
    "  min_step_time: {from: 0.25, to: 0.95, count: 8}\n"
    "  max_step_length: [0.3, 0.5, 0.7]\n"
    "  foot_radius: [0.0, 0.05]\n"
    "  cmp_margin: [0.0, 0.06]\n"
    "bisection:\n"
    "  name: max_offset_m\n"
    "  parameter: icp_offset\n"
    "  low: 0.0\n"
    "  high: 2.0\n"
    "  tolerance: 0.001\n"
    "  success: {field: captured, equals: true}\n"
    "  verify: {count: 4, spacing: 0.0005}\n";

TEST(SweepResume, KilledTwiceWithVerifiedBisectionsGivesTheRowsOfAnUninterruptedRun) {
  expect_resume_after_kills_matches(kVerifiedSpec, kCases);
}

}  // namespace
}  // namespace fmpc::experiments
