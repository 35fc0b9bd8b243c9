#pragma once
/// @file cli_run.hpp
/// The `fmpc` command line run in process (experiments::run_cli) with what it printed kept, for
/// the tests of its commands.

#include <sstream>
#include <string>
#include <vector>

#include "fmpc/experiments/cli.hpp"

namespace fmpc_test {

/// A finished command: its exit code and what it wrote to stdout and stderr.
struct CliRun {
  int code;
  std::string out, err;
};

/// Runs `fmpc ARGS...` in process.
inline CliRun run_fmpc(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = fmpc::experiments::run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

}  // namespace fmpc_test
