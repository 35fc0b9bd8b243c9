#include "fmpc/dynamics/robot.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fmpc::dynamics {
namespace {

// Plain C strings, so that a passing check (the MPC validates its robot every solve) builds
// no std::string and allocates nothing; the message is composed only on failure.
void require(bool ok, const char* field, const char* expected, double got) {
  if (ok) return;
  std::ostringstream os;
  os << "robot." << field << ": expected " << expected << ", got " << got;
  throw std::invalid_argument(os.str());
}

void positive(const char* field, double v) {
  require(std::isfinite(v) && v > 0.0, field, "a positive value", v);
}

void non_negative(const char* field, double v) {
  require(std::isfinite(v) && v >= 0.0, field, "a non-negative value", v);
}

}  // namespace

void RobotDescription::validate() const {
  positive("mass", mass);
  positive("com_height", com_height);
  positive("foot_length", foot_length);
  positive("foot_width", foot_width);
  require(std::isfinite(sole_x_min) && sole_x_min < sole_x_max, "sole_x_min",
          "a value below sole_x_max", sole_x_min);
  require(std::isfinite(sole_x_max), "sole_x_max", "a finite value", sole_x_max);
  require(std::isfinite(sole_y_min) && sole_y_min < sole_y_max, "sole_y_min",
          "a value below sole_y_max", sole_y_min);
  require(std::isfinite(sole_y_max), "sole_y_max", "a finite value", sole_y_max);
  require(std::abs((sole_x_max - sole_x_min) - foot_length) <= 0.01, "foot_length",
          "the sole x extent within 0.01 m", foot_length);
  require(std::abs((sole_y_max - sole_y_min) - foot_width) <= 0.01, "foot_width",
          "the sole y extent within 0.01 m", foot_width);
  require(std::isfinite(reach_x_min) && reach_x_min < reach_x_max, "reach_x_min",
          "a value below reach_x_max", reach_x_min);
  require(std::isfinite(reach_x_max), "reach_x_max", "a finite value", reach_x_max);
  require(std::isfinite(reach_y_min) && reach_y_min < reach_y_max, "reach_y_min",
          "a value below reach_y_max", reach_y_min);
  require(std::isfinite(reach_y_max), "reach_y_max", "a finite value", reach_y_max);
  non_negative("thigh_length", thigh_length);
  non_negative("shank_length", shank_length);
  non_negative("ankle_height", ankle_height);
  non_negative("hip_half_width", hip_half_width);
  non_negative("cmp_margin", cmp_margin);
  non_negative("cmp_margin_plan_inversion", cmp_margin_plan_inversion);
}

bool RobotDescription::has_leg_geometry() const {
  return thigh_length > 0.0 && shank_length > 0.0 && ankle_height > 0.0;
}

RobotDescription escher_like() {
  RobotDescription r;
  r.name = "escher_like";
  r.mass = 77.5;
  r.com_height = 0.925;
  r.foot_length = 0.22;
  r.foot_width = 0.12;
  r.sole_x_min = -0.11;
  r.sole_x_max = 0.11;
  r.sole_y_min = -0.06;
  r.sole_y_max = 0.06;
  r.reach_x_min = -0.25;
  r.reach_x_max = 0.65;
  r.reach_y_min = 0.15;
  r.reach_y_max = 0.45;
  r.cmp_margin = 0.10;
  r.cmp_margin_plan_inversion = 0.10;
  return r;
}

RobotDescription atlas_like() {
  RobotDescription r;
  r.name = "atlas_like";
  r.mass = 156.0;
  r.com_height = 0.95;
  r.foot_length = 0.26;
  r.foot_width = 0.13;
  r.sole_x_min = -0.088;
  r.sole_x_max = 0.173;
  r.sole_y_min = -0.065;
  r.sole_y_max = 0.065;
  r.reach_x_min = -0.3;
  r.reach_x_max = 0.7;
  r.reach_y_min = 0.15;
  r.reach_y_max = 0.55;
  r.thigh_length = 0.374;
  r.shank_length = 0.422;
  r.ankle_height = 0.0765;
  r.hip_half_width = 0.089;
  r.cmp_margin = 0.06;
  r.cmp_margin_plan_inversion = 0.15;
  return r;
}

}  // namespace fmpc::dynamics
