#pragma once
/// @file json_util.hpp
/// Small helpers for writing results as JSON.

#include <cmath>
#include <nlohmann/json.hpp>

namespace fmpc::experiments {

/// A number for JSON: NaN and infinities become null (JSON has no such numbers).
inline nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace fmpc::experiments
