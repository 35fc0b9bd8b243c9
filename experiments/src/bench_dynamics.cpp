// `fmpc bench dynamics`: not built yet (issue 7); its owner replaces this file.
#include <ostream>

#include "fmpc/experiments/commands.hpp"

namespace fmpc::experiments {

int cmd_bench_dynamics(const CommandArgs& /*args*/, std::ostream& /*out*/, std::ostream& err) {
  err << "fmpc bench dynamics: not implemented yet (issue 7)\n";
  return 1;
}

}  // namespace fmpc::experiments
