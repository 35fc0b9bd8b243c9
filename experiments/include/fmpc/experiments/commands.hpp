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

}  // namespace fmpc::experiments
