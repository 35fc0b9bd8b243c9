#include "cones.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fmpc::miqp::detail {

namespace {

double norm_tail(const double* v, int dim) {
  double acc = 0.0;
  for (int i = 1; i < dim; ++i) acc += v[i] * v[i];
  return std::sqrt(acc);
}

/// t² - ‖u‖² computed as (t - ‖u‖)(t + ‖u‖) to limit cancellation.
double soc_residual(const double* v, int dim) {
  const double nu = norm_tail(v, dim);
  return (v[0] - nu) * (v[0] + nu);
}

/// Smallest positive root of a α² + b α + c (c > 0), or +inf: the step to the boundary of the
/// second-order cone along a line (u + α du with a = duᵀJdu, b = 2uᵀJdu, c = uᵀJu).
double smallest_positive_root(double a, double b, double c) {
  const double inf = std::numeric_limits<double>::infinity();
  if (a == 0.0) return b < 0.0 ? -c / b : inf;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return inf;
  const double sq = std::sqrt(disc);
  const double r1 = (b >= 0.0) ? (-b - sq) / (2.0 * a) : (-b + sq) / (2.0 * a);
  const double r2 = (r1 != 0.0) ? c / (a * r1) : inf;
  double best = inf;
  if (r1 > 0.0) best = std::min(best, r1);
  if (r2 > 0.0) best = std::min(best, r2);
  return best;
}

}  // namespace

void ConeSet::init(const std::vector<Cone>& cones) {
  blocks_.clear();
  m_ = 0;
  degree_ = 0;
  has_soc_ = false;
  for (const Cone& c : cones) {
    if (c.dim <= 0) continue;
    blocks_.push_back({c.type, m_, c.dim});
    m_ += c.dim;
    if (c.type == ConeType::nonnegative) degree_ += c.dim;
    if (c.type == ConeType::second_order) {
      degree_ += 1;
      has_soc_ = true;
    }
  }
  w_.assign(static_cast<size_t>(m_), 0.0);
  lambda_.assign(static_cast<size_t>(m_), 0.0);
  eta_.assign(blocks_.size(), 0.0);
}

bool ConeSet::update_scaling(const double* s, const double* z) {
  for (size_t b = 0; b < blocks_.size(); ++b) {
    const ConeBlock& blk = blocks_[b];
    const int o = blk.offset;
    const int d = blk.dim;
    switch (blk.type) {
      case ConeType::zero:
        for (int i = 0; i < d; ++i) {
          w_[o + i] = 0.0;
          lambda_[o + i] = 0.0;
        }
        break;
      case ConeType::nonnegative:
        for (int i = 0; i < d; ++i) {
          const double si = s[o + i], zi = z[o + i];
          if (!(si > 0.0) || !(zi > 0.0)) return false;
          w_[o + i] = std::sqrt(si / zi);
          lambda_[o + i] = std::sqrt(si * zi);
        }
        break;
      case ConeType::second_order: {
        // CVXOPT sec. 4.1 / ECOS eq. (15): normalize s and z to the hyperboloid, scaling point
        // w̄ = (s̄ + J z̄) / (2γ), γ = √((1 + s̄ᵀz̄)/2), η = (sᵀJs / zᵀJz)^(1/4).
        const double ss = soc_residual(s + o, d);
        const double zz = soc_residual(z + o, d);
        if (!(ss > 0.0) || !(zz > 0.0) || !(s[o] > 0.0) || !(z[o] > 0.0)) return false;
        const double sn = std::sqrt(ss), zn = std::sqrt(zz);
        double sz = 0.0;
        for (int i = 0; i < d; ++i) sz += (s[o + i] / sn) * (z[o + i] / zn);
        const double gamma = std::sqrt(0.5 * (1.0 + sz));
        if (!(gamma > 0.0) || !std::isfinite(gamma)) return false;
        w_[o] = (s[o] / sn + z[o] / zn) / (2.0 * gamma);
        for (int i = 1; i < d; ++i) w_[o + i] = (s[o + i] / sn - z[o + i] / zn) / (2.0 * gamma);
        eta_[b] = std::sqrt(sn / zn);
        // λ = W z.
        double qz = 0.0;
        for (int i = 1; i < d; ++i) qz += w_[o + i] * z[o + i];
        const double a = w_[o], eta = eta_[b];
        lambda_[o] = eta * (a * z[o] + qz);
        const double f = z[o] + qz / (1.0 + a);
        for (int i = 1; i < d; ++i) lambda_[o + i] = eta * (z[o + i] + f * w_[o + i]);
        break;
      }
    }
  }
  return true;
}

void ConeSet::mul_w(const double* v, double* out) const {
  for (size_t b = 0; b < blocks_.size(); ++b) {
    const ConeBlock& blk = blocks_[b];
    const int o = blk.offset, d = blk.dim;
    if (blk.type == ConeType::second_order) {
      const double a = w_[o], eta = eta_[b];
      double qv = 0.0;
      for (int i = 1; i < d; ++i) qv += w_[o + i] * v[o + i];
      out[o] = eta * (a * v[o] + qv);
      const double f = v[o] + qv / (1.0 + a);
      for (int i = 1; i < d; ++i) out[o + i] = eta * (v[o + i] + f * w_[o + i]);
    } else {
      for (int i = o; i < o + d; ++i) out[i] = w_[i] * v[i];
    }
  }
}

void ConeSet::mul_winv(const double* v, double* out) const {
  for (size_t b = 0; b < blocks_.size(); ++b) {
    const ConeBlock& blk = blocks_[b];
    const int o = blk.offset, d = blk.dim;
    if (blk.type == ConeType::second_order) {
      // W⁻¹ = (1/η) [a -qᵀ; -q I + qqᵀ/(1+a)].
      const double a = w_[o], eta = eta_[b];
      double qv = 0.0;
      for (int i = 1; i < d; ++i) qv += w_[o + i] * v[o + i];
      out[o] = (a * v[o] - qv) / eta;
      const double f = -v[o] + qv / (1.0 + a);
      for (int i = 1; i < d; ++i) out[o + i] = (v[o + i] + f * w_[o + i]) / eta;
    } else if (blk.type == ConeType::nonnegative) {
      for (int i = o; i < o + d; ++i) out[i] = v[i] / w_[i];
    } else {
      for (int i = o; i < o + d; ++i) out[i] = 0.0;
    }
  }
}

double ConeSet::h_soc(int blk, int i, int j) const {
  const ConeBlock& b = blocks_[static_cast<size_t>(blk)];
  const double e2 = eta_[static_cast<size_t>(blk)] * eta_[static_cast<size_t>(blk)];
  const double wi = w_[b.offset + i], wj = w_[b.offset + j];
  double v = 2.0 * wi * wj;
  if (i == j) v += (i == 0) ? -1.0 : 1.0;
  return e2 * v;
}

void ConeSet::circ(const double* u, const double* v, double* out) const {
  for (const ConeBlock& blk : blocks_) {
    const int o = blk.offset, d = blk.dim;
    switch (blk.type) {
      case ConeType::zero:
        for (int i = o; i < o + d; ++i) out[i] = 0.0;
        break;
      case ConeType::nonnegative:
        for (int i = o; i < o + d; ++i) out[i] = u[i] * v[i];
        break;
      case ConeType::second_order: {
        double uv = 0.0;
        for (int i = o; i < o + d; ++i) uv += u[i] * v[i];
        const double u0 = u[o], v0 = v[o];
        for (int i = o + 1; i < o + d; ++i) out[i] = u0 * v[i] + v0 * u[i];
        out[o] = uv;
        break;
      }
    }
  }
}

void ConeSet::lambda_inv_circ(const double* d, double* out) const {
  const double* l = lambda_.data();
  for (const ConeBlock& blk : blocks_) {
    const int o = blk.offset, n = blk.dim;
    switch (blk.type) {
      case ConeType::zero:
        for (int i = o; i < o + n; ++i) out[i] = 0.0;
        break;
      case ConeType::nonnegative:
        for (int i = o; i < o + n; ++i) out[i] = d[i] / l[i];
        break;
      case ConeType::second_order: {
        // λ ∘ x = d  ⇔  x0 = (λ0 d0 - λ1ᵀd1)/(λ0² - ‖λ1‖²),  x1 = (d1 - x0 λ1)/λ0.
        double l1d1 = 0.0;
        for (int i = o + 1; i < o + n; ++i) l1d1 += l[i] * d[i];
        const double rho = soc_residual(l + o, n);
        const double x0 = (l[o] * d[o] - l1d1) / rho;
        for (int i = o + 1; i < o + n; ++i) out[i] = (d[i] - x0 * l[i]) / l[o];
        out[o] = x0;
        break;
      }
    }
  }
}

void ConeSet::add_identity(double* v, double a) const {
  for (const ConeBlock& blk : blocks_) {
    if (blk.type == ConeType::nonnegative) {
      for (int i = blk.offset; i < blk.offset + blk.dim; ++i) v[i] += a;
    } else if (blk.type == ConeType::second_order) {
      v[blk.offset] += a;
    }
  }
}

double ConeSet::step_length(const double* u, const double* du, double amax) const {
  double alpha = amax;
  for (const ConeBlock& blk : blocks_) {
    const int o = blk.offset, d = blk.dim;
    if (blk.type == ConeType::nonnegative) {
      for (int i = o; i < o + d; ++i) {
        if (du[i] < 0.0) alpha = std::min(alpha, -u[i] / du[i]);
      }
    } else if (blk.type == ConeType::second_order) {
      double a = du[o] * du[o], b = u[o] * du[o];
      for (int i = o + 1; i < o + d; ++i) {
        a -= du[i] * du[i];
        b -= u[i] * du[i];
      }
      const double c = std::max(soc_residual(u + o, d), 0.0);
      alpha = std::min(alpha, smallest_positive_root(a, 2.0 * b, c));
      // Also never let the cone axis go negative (the second branch of t² ≥ ‖u‖²).
      if (du[o] < 0.0) alpha = std::min(alpha, -u[o] / du[o]);
    }
  }
  return std::max(alpha, 0.0);
}

void ConeSet::shift_to_interior(double* v, double threshold) const {
  for (const ConeBlock& blk : blocks_) {
    const int o = blk.offset, d = blk.dim;
    if (blk.type == ConeType::nonnegative) {
      double margin = std::numeric_limits<double>::infinity();
      for (int i = o; i < o + d; ++i) margin = std::min(margin, v[i]);
      if (margin < threshold) {
        for (int i = o; i < o + d; ++i) v[i] += 1.0 - margin;
      }
    } else if (blk.type == ConeType::second_order) {
      const double margin = v[o] - norm_tail(v + o, d);
      if (margin < threshold) v[o] += 1.0 - margin;
    }
  }
}

bool ConeSet::interior(const double* v) const {
  for (const ConeBlock& blk : blocks_) {
    const int o = blk.offset, d = blk.dim;
    if (blk.type == ConeType::nonnegative) {
      for (int i = o; i < o + d; ++i) {
        if (!(v[i] > 0.0)) return false;
      }
    } else if (blk.type == ConeType::second_order) {
      if (!(v[o] > norm_tail(v + o, d))) return false;
    }
  }
  return true;
}

double ConeSet::complementarity(const double* s, const double* z) const {
  double acc = 0.0;
  for (const ConeBlock& blk : blocks_) {
    if (blk.type == ConeType::zero) continue;
    for (int i = blk.offset; i < blk.offset + blk.dim; ++i) acc += s[i] * z[i];
  }
  return acc;
}

}  // namespace fmpc::miqp::detail
