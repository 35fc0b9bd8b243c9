#include "fmpc/experiments/cli.hpp"

#include <ostream>

namespace fmpc::experiments {

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  (void)args;
  (void)err;
  out << "fmpc\n";
  return 0;
}

}  // namespace fmpc::experiments
