#include "fmpc/wbc/simple_adjustment.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fmpc::wbc {

namespace {
void check(bool ok, const char* field, const char* expected, double got) {
  if (!ok) {
    throw std::invalid_argument(std::string("SimpleAdjustmentInput: expected ") + field + " " +
                                expected + ", got " + std::to_string(got));
  }
}
double horizon(const SimpleAdjustmentInput& in) {
  return in.remaining_swing + in.transfer_split * in.next_transfer;
}
}  // namespace

void SimpleAdjustmentInput::validate() const {
  check(std::isfinite(omega) && omega > 0.0, "omega", "> 0", omega);
  check(std::isfinite(remaining_swing) && remaining_swing >= 0.0, "remaining_swing", ">= 0",
        remaining_swing);
  check(std::isfinite(next_transfer) && next_transfer >= 0.0, "next_transfer", ">= 0",
        next_transfer);
  check(transfer_split >= 0.0 && transfer_split <= 1.0, "transfer_split", "in [0, 1]",
        transfer_split);
  check(std::isfinite(safety_factor) && safety_factor > 0.0, "safety_factor", "> 0", safety_factor);
}

Eigen::Vector2d predicted_corner_icp(const SimpleAdjustmentInput& in,
                                     const Eigen::Vector2d& dcm_ref,
                                     const Eigen::Vector2d& cmp_ref) {
  in.validate();
  const double e = std::exp(in.omega * horizon(in));  // eq. 3.23
  return e * dcm_ref + (1.0 - e) * cmp_ref;
}

double simple_step_multiplier(const SimpleAdjustmentInput& in) {
  in.validate();
  return in.safety_factor * std::exp(-in.omega * horizon(in));  // eq. 3.29
}

Eigen::Vector2d simple_adjustment_offset(const SimpleAdjustmentInput& in,
                                         const Eigen::Vector2d& dcm_ref,
                                         const Eigen::Vector2d& nominal_step) {
  return dcm_ref - simple_step_multiplier(in) * nominal_step;  // b of eq. 3.29
}

}  // namespace fmpc::wbc
