#include <iostream>
#include <string>
#include <vector>

#include "fmpc/experiments/cli.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return fmpc::experiments::run_cli(args, std::cout, std::cerr);
}
