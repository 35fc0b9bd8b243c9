#pragma once
/// @file cli.hpp
/// The `fmpc` command line: subcommands dispatched from one entry point.

#include <iosfwd>
#include <string>
#include <vector>

namespace fmpc::experiments {

/// Runs `fmpc ARGS...` (args excludes the program name). Returns the process exit code:
/// 0 when the command ran (whatever a solver's status), 2 for usage errors and unreadable or
/// invalid input, 1 for unexpected internal failures.
int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace fmpc::experiments
