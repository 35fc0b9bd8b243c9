#pragma once
/// @file simple_adjustment.hpp
/// Simple step adjustment (dissertation 3.4.2, eqs. 3.22-3.29): with the reference CMP held
/// constant, the ICP reference moves by γ (x_f − x_f,r) when the upcoming step moves by
/// (x_f − x_f,r), γ = e^{−ω (T_r + α_DS T_DS)}, optionally scaled by a safety factor.

#include <Eigen/Core>

namespace fmpc::wbc {

/// Inputs of the simple multiplier.
struct SimpleAdjustmentInput {
  double omega = 3.2;            ///< natural frequency ω
  double remaining_swing = 0.0;  ///< T_r: time left in the current swing [s]
  double next_transfer = 0.0;    ///< T_DS: duration of the transfer after touchdown [s]
  double transfer_split = 0.5;   ///< α_DS: fraction of T_DS until the ICP reaches ξ_f
  double safety_factor = 1.0;    ///< scales γ (>1: adjust more than the constant-CMP estimate)
  /// Throws std::invalid_argument ("expected ..., got ...") naming the bad field.
  void validate() const;
};

/// End-of-step ICP (3.23; with next_transfer = 0 it is 3.22) from the current reference ξ_r and
/// the constant reference CMP r_cmp,r.
Eigen::Vector2d predicted_corner_icp(const SimpleAdjustmentInput& in,
                                     const Eigen::Vector2d& dcm_ref,
                                     const Eigen::Vector2d& cmp_ref);

/// γ of 3.29 times the safety factor.
double simple_step_multiplier(const SimpleAdjustmentInput& in);

/// ξ_r* = γ x_f + (ξ_r − γ x_f,r) (3.27-3.29): returns b = ξ_r − γ x_f,r; A = γ I.
Eigen::Vector2d simple_adjustment_offset(const SimpleAdjustmentInput& in,
                                         const Eigen::Vector2d& dcm_ref,
                                         const Eigen::Vector2d& nominal_step);

}  // namespace fmpc::wbc
