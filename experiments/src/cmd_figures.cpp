// `fmpc figures`: not built yet (issue 8); its owner replaces this file.
#include <ostream>

#include "fmpc/experiments/commands.hpp"

namespace fmpc::experiments {

int cmd_figures(const CommandArgs& /*args*/, std::ostream& /*out*/, std::ostream& err) {
  err << "fmpc figures: not implemented yet (issue 8)\n";
  return 1;
}

}  // namespace fmpc::experiments
