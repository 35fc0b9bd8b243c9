#pragma once
/// @file process.hpp
/// Running a helper program (the matplotlib figure scripts) from a command, without a shell.

#include <string>
#include <vector>

namespace fmpc::experiments {

/// Runs argv (argv[0] a path; no shell, no PATH search) with stdout and stderr appended to the
/// file `log`; returns its exit status, -1 when it could not be started or did not exit normally.
int run_process(const std::vector<std::string>& argv, const std::string& log);

}  // namespace fmpc::experiments
