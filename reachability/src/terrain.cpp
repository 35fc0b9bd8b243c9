#include "fmpc/reachability/terrain.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::reachability {
namespace {

using miqp::refuse;

void check_positive(double v, const std::string& field) {
  if (!(v > 0.0) || !std::isfinite(v)) refuse(field, "a positive length", std::to_string(v));
}

}  // namespace

PlanarRegion PlanarRegion::flat(const ConvexPolygon& footprint, double height) {
  if (!std::isfinite(height)) refuse("height", "a finite height", std::to_string(height));
  return {footprint, height, 0.0, 0.0};
}

PlanarRegion PlanarRegion::tilted(const ConvexPolygon& footprint, const Eigen::Vector3d& point,
                                  const Eigen::Vector3d& normal) {
  if (!point.allFinite()) refuse("point", "finite coordinates", "NaN or infinity");
  if (!normal.allFinite() || !(normal.z() > 0.0))
    refuse("normal", "a finite normal with positive z", "z = " + std::to_string(normal.z()));
  // n·(x − point) = 0 solved for z.
  const double gx = -normal.x() / normal.z();
  const double gy = -normal.y() / normal.z();
  return {footprint, point.z() - gx * point.x() - gy * point.y(), gx, gy};
}

Eigen::Vector3d PlanarRegion::normal() const { return Eigen::Vector3d(-gx, -gy, 1.0).normalized(); }

Terrain::Terrain(std::vector<PlanarRegion> regions) : regions_(std::move(regions)) {}

void Terrain::add(const PlanarRegion& region) { regions_.push_back(region); }

std::optional<int> Terrain::region_at(const Eigen::Vector2d& p, double tol) const {
  std::optional<int> best;
  double best_z = 0.0;
  for (int k = 0; k < static_cast<int>(regions_.size()); ++k) {
    const PlanarRegion& r = regions_[k];
    if (!r.footprint.contains(p, tol)) continue;
    const double z = r.height_at(p);
    if (!best || z > best_z) {
      best = k;
      best_z = z;
    }
  }
  return best;
}

std::optional<double> Terrain::height_at(const Eigen::Vector2d& p, double tol) const {
  const std::optional<int> k = region_at(p, tol);
  if (!k) return std::nullopt;
  return regions_[*k].height_at(p);
}

Terrain flat_ground(double x_min, double x_max, double y_min, double y_max, double z) {
  return Terrain({PlanarRegion::flat(ConvexPolygon::rectangle(x_min, x_max, y_min, y_max), z)});
}

Terrain stairs(const StairsSpec& spec) {
  check_positive(spec.approach, "approach");
  check_positive(spec.tread, "tread");
  check_positive(spec.rise, "rise");
  check_positive(spec.landing, "landing");
  if (spec.steps_up < 0) refuse("steps_up", "a count >= 0", std::to_string(spec.steps_up));
  if (spec.steps_down < 0) refuse("steps_down", "a count >= 0", std::to_string(spec.steps_down));
  if (!std::isfinite(spec.x_start)) refuse("x_start", "a finite position", "NaN or infinity");
  Terrain t;
  auto tier = [&](double x0, double x1, double z) {
    t.add(PlanarRegion::flat(ConvexPolygon::rectangle(x0, x1, spec.y_min, spec.y_max), z));
  };
  double x = spec.x_start;
  tier(x - spec.approach, x, 0.0);
  for (int k = 1; k <= spec.steps_up; ++k, x += spec.tread) tier(x, x + spec.tread, k * spec.rise);
  const double top = spec.steps_up * spec.rise;
  tier(x, x + spec.landing, top);
  x += spec.landing;
  for (int k = 1; k <= spec.steps_down; ++k, x += spec.tread)
    tier(x, x + spec.tread, top - k * spec.rise);
  tier(x, x + spec.approach, top - spec.steps_down * spec.rise);
  return t;
}

Terrain cinder_blocks(const CinderBlockSpec& spec) {
  check_positive(spec.approach, "approach");
  check_positive(spec.block_length, "block_length");
  if (!std::isfinite(spec.x_start)) refuse("x_start", "a finite position", "NaN or infinity");
  Terrain t;
  auto tier = [&](double x0, double x1, double z) {
    t.add(PlanarRegion::flat(ConvexPolygon::rectangle(x0, x1, spec.y_min, spec.y_max), z));
  };
  double x = spec.x_start;
  double z = 0.0;
  tier(x - spec.approach, x, z);
  // Every change but the last starts a new tier; the last one leads back to the final level,
  // which is a run of `approach` like the one before the blocks.
  for (std::size_t k = 0; k < spec.height_changes.size(); ++k) {
    const double dz = spec.height_changes[k];
    if (!std::isfinite(dz)) refuse("height_changes", "finite values", std::to_string(dz));
    z += dz;
    const bool last = k + 1 == spec.height_changes.size();
    const double len = last ? spec.approach : spec.block_length;
    tier(x, x + len, z);
    x += len;
  }
  return t;
}

}  // namespace fmpc::reachability
