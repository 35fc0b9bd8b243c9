// `fmpc sweep`: not built yet (issue 8); its owner replaces this file.
#include <ostream>

#include "fmpc/experiments/commands.hpp"

namespace fmpc::experiments {

int cmd_sweep(const CommandArgs& /*args*/, std::ostream& /*out*/, std::ostream& err) {
  err << "fmpc sweep: not implemented yet (issue 8)\n";
  return 1;
}

}  // namespace fmpc::experiments
