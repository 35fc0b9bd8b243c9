#pragma once
/// @file commands.hpp
/// The subcommands of `fmpc`, one function each (one source file each: cmd_*.cpp). A command
/// takes its arguments (after the subcommand name), writes to out/err and returns the exit
/// code; it throws UsageError for usage mistakes (the dispatcher prints them and returns 2).

#include <iosfwd>
#include <string>
#include <vector>

namespace fmpc::experiments {

using CommandArgs = std::vector<std::string>;

int cmd_demo(const CommandArgs& args, std::ostream& out, std::ostream& err);
int cmd_solve(const CommandArgs& args, std::ostream& out, std::ostream& err);
int cmd_bench(const CommandArgs& args, std::ostream& out, std::ostream& err);
int cmd_plan_icp(const CommandArgs& args, std::ostream& out, std::ostream& err);
int cmd_gen(const CommandArgs& args, std::ostream& out, std::ostream& err);
int cmd_plan(const CommandArgs& args, std::ostream& out, std::ostream& err);     // cmd_plan.cpp
int cmd_sim(const CommandArgs& args, std::ostream& out, std::ostream& err);      // cmd_sim.cpp
int cmd_timing(const CommandArgs& args, std::ostream& out, std::ostream& err);   // cmd_timing.cpp
int cmd_sweep(const CommandArgs& args, std::ostream& out, std::ostream& err);    // cmd_sweep.cpp
int cmd_figures(const CommandArgs& args, std::ostream& out, std::ostream& err);  // cmd_figures.cpp
int cmd_compare(const CommandArgs& args, std::ostream& out, std::ostream& err);  // cmd_compare.cpp

// `fmpc bench KIND` for the kinds that live outside cmd_bench.cpp (one file each).
int cmd_bench_mpc(const CommandArgs& args, std::ostream& out, std::ostream& err);  // bench_mpc.cpp
int cmd_bench_icp(const CommandArgs& args, std::ostream& out, std::ostream& err);  // bench_icp.cpp
int cmd_bench_dynamics(const CommandArgs& args, std::ostream& out,
                       std::ostream& err);  // bench_dynamics.cpp
int cmd_bench_wbc(const CommandArgs& args, std::ostream& out, std::ostream& err);  // bench_wbc.cpp

}  // namespace fmpc::experiments
