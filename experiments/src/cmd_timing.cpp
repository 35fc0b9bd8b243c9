// `fmpc timing`: not built yet (issue 6); its owner replaces this file.
#include <ostream>

#include "fmpc/experiments/commands.hpp"

namespace fmpc::experiments {

int cmd_timing(const CommandArgs& /*args*/, std::ostream& /*out*/, std::ostream& err) {
  err << "fmpc timing: not implemented yet (issue 6)\n";
  return 1;
}

}  // namespace fmpc::experiments
