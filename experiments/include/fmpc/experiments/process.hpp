#pragma once
/// @file process.hpp
/// Running a helper program (the matplotlib figure scripts) from a command, without a shell.

#include <filesystem>
#include <string>
#include <vector>

namespace fmpc::experiments {

/// Runs argv (argv[0] a path; no shell, no PATH search) with stdout and stderr appended to the
/// file `log`; returns its exit status, -1 when it could not be started or did not exit normally.
int run_process(const std::vector<std::string>& argv, const std::string& log);

/// Runs the figure script `script` (a path) as `python script dir` and checks that it wrote
/// dir/<stem>.png and dir/<stem>.svg. Returns "" or the reason it could not: the interpreter
/// missing or without matplotlib, the script missing, the script failing (with the end of its
/// output), or a figure not written. The script's output goes to dir/<script's stem>.log, which
/// is removed on success.
std::string run_plot_script(const std::string& python, const std::string& script,
                            const std::filesystem::path& dir, const std::string& stem);

/// The source tree's scripts/ folder (the figure scripts; its parent holds data/), fixed when the
/// library is built.
std::filesystem::path scripts_dir();

}  // namespace fmpc::experiments
