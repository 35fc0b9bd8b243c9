// `fmpc plan`: not built yet (issue 5); its owner replaces this file.
#include <ostream>

#include "fmpc/experiments/commands.hpp"

namespace fmpc::experiments {

int cmd_plan(const CommandArgs& /*args*/, std::ostream& /*out*/, std::ostream& err) {
  err << "fmpc plan: not implemented yet (issue 5)\n";
  return 1;
}

}  // namespace fmpc::experiments
