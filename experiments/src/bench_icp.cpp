// `fmpc bench icp`: not built yet (issue 6); its owner replaces this file.
#include <ostream>

#include "fmpc/experiments/commands.hpp"

namespace fmpc::experiments {

int cmd_bench_icp(const CommandArgs& /*args*/, std::ostream& /*out*/, std::ostream& err) {
  err << "fmpc bench icp: not implemented yet (issue 6)\n";
  return 1;
}

}  // namespace fmpc::experiments
