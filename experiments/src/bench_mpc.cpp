// `fmpc bench mpc`: not built yet (issue 5); its owner replaces this file.
#include <ostream>

#include "fmpc/experiments/commands.hpp"

namespace fmpc::experiments {

int cmd_bench_mpc(const CommandArgs& /*args*/, std::ostream& /*out*/, std::ostream& err) {
  err << "fmpc bench mpc: not implemented yet (issue 5)\n";
  return 1;
}

}  // namespace fmpc::experiments
