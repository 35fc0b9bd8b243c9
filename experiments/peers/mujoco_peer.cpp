// MuJoCo peer: the fmpc Model written as MJCF (free joint root) and computed by MuJoCo 2.2.2.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "fmpc/experiments/dynamics_peers.hpp"

#ifdef FMPC_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#include <unistd.h>
#endif

namespace fmpc::experiments::peers {

std::string default_robots_dir() { return FMPC_ROBOTS_DIR; }

const char* to_string(Kernel k) {
  switch (k) {
    case Kernel::rnea:
      return "rnea";
    case Kernel::crba:
      return "crba";
    case Kernel::aba:
      return "aba";
    case Kernel::centroidal:
      return "centroidal";
  }
  return "unknown";
}

#ifndef FMPC_HAVE_MUJOCO

bool have_mujoco() { return false; }
std::unique_ptr<DynamicsPeer> make_mujoco_peer(const dynamics::Model&) {
  throw std::runtime_error("MuJoCo: not found at configure time (install libmujoco-dev)");
}

#else

bool have_mujoco() { return true; }

namespace {

namespace fd = fmpc::dynamics;

std::string mjcf(const fd::Model& m) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "<mujoco model=\"" << m.name << "\">\n"
     << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"0\" "
        "boundinertia=\"0\"/>\n"
     << "  <option gravity=\"" << m.gravity.x() << ' ' << m.gravity.y() << ' ' << m.gravity.z()
     << "\" timestep=\"0.001\">\n"
     << "    <flag contact=\"disable\" constraint=\"disable\" limit=\"disable\"/>\n"
     << "  </option>\n  <worldbody>\n";
  // Bodies in fmpc order (depth first), so MuJoCo's dof order equals fmpc's.
  std::vector<int> open;  // stack of bodies whose <body> is open
  auto write_inertial = [&](int i, const std::string& ind) {
    const fd::Inertia& I = m.inertia[static_cast<std::size_t>(i)];
    const fd::Vector3 c = I.com();
    const fd::Matrix3 Ic =
        I.I - I.mass * (c.squaredNorm() * fd::Matrix3::Identity() - c * c.transpose());
    os << ind << "<inertial pos=\"" << c.x() << ' ' << c.y() << ' ' << c.z() << "\" mass=\""
       << I.mass << "\" fullinertia=\"" << Ic(0, 0) << ' ' << Ic(1, 1) << ' ' << Ic(2, 2) << ' '
       << Ic(0, 1) << ' ' << Ic(0, 2) << ' ' << Ic(1, 2) << "\"/>\n";
  };
  for (int i = 0; i < m.nbodies; ++i) {
    while (!open.empty() && !(i < m.subtree_end[static_cast<std::size_t>(open.back())])) {
      os << std::string(2 * open.size() + 2, ' ') << "</body>\n";
      open.pop_back();
    }
    const std::string ind(2 * open.size() + 4, ' ');
    const std::string& nm = m.body_names[static_cast<std::size_t>(i)];
    if (i == 0) {
      os << "    <body name=\"" << nm << "\">\n      <freejoint name=\"root\"/>\n";
    } else {
      const fd::Transform& X = m.joint_placement[static_cast<std::size_t>(i)];
      const Eigen::Quaterniond qt(X.R);
      const fd::Vector3& ax = m.axis[static_cast<std::size_t>(i)];
      os << std::string(2 * open.size() + 2, ' ') << "<body name=\"" << nm << "\" pos=\"" << X.p.x()
         << ' ' << X.p.y() << ' ' << X.p.z() << "\" quat=\"" << qt.w() << ' ' << qt.x() << ' '
         << qt.y() << ' ' << qt.z() << "\">\n"
         << ind << "<joint name=\"" << m.joint_names[static_cast<std::size_t>(i)]
         << "\" type=\"hinge\" axis=\"" << ax.x() << ' ' << ax.y() << ' ' << ax.z()
         << "\" limited=\"false\"/>\n";
    }
    write_inertial(i, i == 0 ? "      " : ind);
    open.push_back(i);
  }
  while (!open.empty()) {
    os << std::string(2 * open.size() + 2, ' ') << "</body>\n";
    open.pop_back();
  }
  os << "  </worldbody>\n</mujoco>\n";
  return os.str();
}

class MujocoPeer final : public DynamicsPeer {
 public:
  explicit MujocoPeer(const fd::Model& model) : nv_(model.nv) {
    const std::filesystem::path path =
        std::filesystem::temp_directory_path() /
        ("fmpc_mjcf_" + std::to_string(::getpid()) + "_" + model.name + ".xml");
    {
      std::ofstream out(path);
      out << mjcf(model);
    }
    char err[1000] = {0};
    m_ = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
    std::filesystem::remove(path);
    if (!m_) throw std::runtime_error(std::string("MuJoCo: ") + err);
    d_ = mj_makeData(m_);
    if (m_->nv != nv_) throw std::runtime_error("MuJoCo: dof count differs from the fmpc model");
    dense_.resize(nv_ * nv_);
    res_.resize(nv_);
    tmp_.resize(nv_);
  }
  ~MujocoPeer() override {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  std::string name() const override { return "mujoco"; }

  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q) override {
    set_q(q);
    mj_kinematics(m_, d_);
    mj_comPos(m_, d_);
    mj_crb(m_, d_);
    return to_fmpc_matrix(mj_matrix());
  }
  Eigen::VectorXd bias(const Eigen::VectorXd& q, const Eigen::VectorXd& v) override {
    set_q(q);
    set_v(q, v);
    run_velocity_stage();
    mj_rne(m_, d_, 0, res_.data());
    mj_crb(m_, d_);
    const Eigen::MatrixXd Mmj = mj_matrix();
    const Eigen::VectorXd bmj = Eigen::Map<const Eigen::VectorXd>(res_.data(), nv_);
    return T(q).transpose() * (bmj + Mmj * tdot_v(q, v));
  }
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                   const Eigen::VectorXd& a) override {
    set_q(q);
    set_v(q, v);
    const Eigen::VectorXd qacc = T(q) * a + tdot_v(q, v);
    Eigen::Map<Eigen::VectorXd>(d_->qacc, nv_) = qacc;
    run_velocity_stage();
    mj_rne(m_, d_, 1, res_.data());
    return T(q).transpose() * Eigen::Map<const Eigen::VectorXd>(res_.data(), nv_);
  }
  Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                   const Eigen::VectorXd& tau) override {
    set_q(q);
    set_v(q, v);
    // Generalized force in MuJoCo's coordinates: T⁻ᵀ tau.
    const Eigen::VectorXd f = T(q).transpose().lu().solve(tau);
    Eigen::Map<Eigen::VectorXd>(d_->qfrc_applied, nv_) = f;
    mj_forward(m_, d_);
    const Eigen::VectorXd qacc = Eigen::Map<const Eigen::VectorXd>(d_->qacc, nv_);
    return T(q).lu().solve(qacc - tdot_v(q, v));
  }
  fd::Vector6 centroidal_momentum(const Eigen::VectorXd& q, const Eigen::VectorXd& v) override {
    set_q(q);
    set_v(q, v);
    run_velocity_stage();
    mj_subtreeVel(m_, d_);
    fd::Vector6 h;
    const double mass = m_->body_subtreemass[1];
    for (int k = 0; k < 3; ++k) {
      h[k] = mass * d_->subtree_linvel[3 + k];
      h[3 + k] = d_->subtree_angmom[3 + k];
    }
    return h;
  }

  void prepare(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
               const Eigen::VectorXd& a_or_tau) override {
    qpos_ = q;
    qvel_ = T(q) * v;
    qacc_ = T(q) * a_or_tau + tdot_v(q, v);
    qfrc_ = T(q).transpose().lu().solve(a_or_tau);
  }
  void run(Kernel k) override {
    mju_copy(d_->qpos, qpos_.data(), m_->nq);
    switch (k) {
      case Kernel::crba:
        mj_kinematics(m_, d_);
        mj_comPos(m_, d_);
        mj_crb(m_, d_);
        return;
      case Kernel::rnea:
        mju_copy(d_->qvel, qvel_.data(), nv_);
        mju_copy(d_->qacc, qacc_.data(), nv_);
        mj_kinematics(m_, d_);
        mj_comPos(m_, d_);
        mj_comVel(m_, d_);
        mj_rne(m_, d_, 1, res_.data());
        return;
      case Kernel::aba:
        // Forward dynamics the minimal MuJoCo way: M from CRB, its sparse factorization, bias
        // from RNE, then the back-substitution.
        mju_copy(d_->qvel, qvel_.data(), nv_);
        mj_kinematics(m_, d_);
        mj_comPos(m_, d_);
        mj_crb(m_, d_);
        mj_factorM(m_, d_);
        mj_comVel(m_, d_);
        mj_rne(m_, d_, 0, d_->qfrc_bias);
        mju_sub(tmp_.data(), qfrc_.data(), d_->qfrc_bias, nv_);
        mj_solveM(m_, d_, d_->qacc, tmp_.data(), 1);
        return;
      case Kernel::centroidal:
        mju_copy(d_->qvel, qvel_.data(), nv_);
        mj_kinematics(m_, d_);
        mj_comPos(m_, d_);
        mj_comVel(m_, d_);
        mj_subtreeVel(m_, d_);
        return;
    }
  }
  std::string describe(Kernel k) const override {
    switch (k) {
      case Kernel::crba:
        return "mj_kinematics + mj_comPos + mj_crb";
      case Kernel::rnea:
        return "mj_kinematics + mj_comPos + mj_comVel + mj_rne(acc)";
      case Kernel::aba:
        return "mj_kinematics + mj_comPos + mj_crb + mj_factorM + mj_comVel + mj_rne + mj_solveM";
      case Kernel::centroidal:
        return "mj_kinematics + mj_comPos + mj_comVel + mj_subtreeVel (momentum only, no matrix)";
    }
    return "";
  }

 private:
  void set_q(const Eigen::VectorXd& q) { Eigen::Map<Eigen::VectorXd>(d_->qpos, m_->nq) = q; }
  void set_v(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    Eigen::Map<Eigen::VectorXd>(d_->qvel, nv_) = T(q) * v;
  }
  void run_velocity_stage() {
    mj_kinematics(m_, d_);
    mj_comPos(m_, d_);
    mj_comVel(m_, d_);
  }
  Eigen::MatrixXd mj_matrix() {
    mj_fullM(m_, dense_.data(), d_->qM);
    return Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor> >(dense_.data(), nv_,
                                                                             nv_);
  }
  Eigen::MatrixXd T(const Eigen::VectorXd& q) const {
    Eigen::MatrixXd t = Eigen::MatrixXd::Identity(nv_, nv_);
    t.topLeftCorner<3, 3>() =
        Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix();
    return t;
  }
  Eigen::VectorXd tdot_v(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(nv_);
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix();
    out.head<3>() = R * v.segment<3>(3).cross(v.head<3>());
    return out;
  }
  Eigen::MatrixXd to_fmpc_matrix(const Eigen::MatrixXd& Mmj) const {
    // T depends on the q last set.
    Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(d_->qpos, m_->nq);
    return T(q).transpose() * Mmj * T(q);
  }

  int nv_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::vector<double> dense_, res_, tmp_;
  Eigen::VectorXd qpos_, qvel_, qacc_, qfrc_;
};

}  // namespace

std::unique_ptr<DynamicsPeer> make_mujoco_peer(const dynamics::Model& model) {
  return std::make_unique<MujocoPeer>(model);
}

#endif

}  // namespace fmpc::experiments::peers
