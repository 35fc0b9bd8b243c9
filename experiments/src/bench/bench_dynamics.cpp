/// @file bench_dynamics.cpp
/// `fmpc bench dynamics [--robot atlas|escher|all] [--json OUT]`: µs per call of the rigid-body
/// algorithms (RNEA, CRBA, ABA, centroidal) for fmpc and, in the same run and on the same robot
/// and states, MuJoCo and DART (the peer module, experiments/peers/).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <random>
#include <sstream>
#include <vector>

#include "bench_util.hpp"
#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/dynamics_peers.hpp"
#include "fmpc/experiments/json_util.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
namespace fp = fmpc::experiments::peers;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

const char* kUsage =
    "usage: fmpc bench dynamics [--robot atlas|escher|all] [--json OUT] [--samples N]\n"
    "         [--calls K] [--robots-dir DIR] [--peers LIST]\n"
    "Median time per call of the rigid-body algorithms on the 36-DoF humanoids of data/robots/,\n"
    "for fmpc and, in the same run on the same states, MuJoCo (MJCF written from the same\n"
    "numbers) and DART (the same URDF). Work timed per call:\n"
    "  rnea        tau from (q, v, a), including forward kinematics\n"
    "  crba        M from q, including kinematics\n"
    "  aba         v̇ from (q, v, tau) (MuJoCo: CRB + sparse factorization + RNE + solve)\n"
    "  centroidal  fmpc: Ag, h_G and Ȧg v from (q, v); peers: h_G only (no matrix API)\n"
    "Each sample times K calls on one seeded random state (engines interleaved per sample);\n"
    "the median over samples is reported. Targets (Atlas-like): RNEA <= 2 us, CRBA <= 4\n"
    "us, ABA <= 6 us, each >= 1.5x faster than MuJoCo and DART.\n";

Args bench_args() {
  Args a;
  a.option("robot", true, "atlas, escher or all (default all)")
      .option("json", true, "write the results as JSON to this file")
      .option("samples", true, "timing samples per algorithm and engine (default 300)")
      .option("calls", true, "calls per sample (default 50)")
      .option("robots-dir", true, "folder with atlas.urdf and escher.urdf (default data/robots)")
      .option("peers", true, "comma list: mujoco, dart, none (default both)")
      .option("help", false, "show this help");
  return a;
}

// One engine's kernel for the bench: prepare(state) untimed, then call() timed K times.
struct Engine {
  std::string name;
  std::function<void(const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&)>
      prepare;
  std::function<void()> call;
};

}  // namespace

int cmd_bench_dynamics(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = bench_args();
  if (!bench::parse_bench_options(args, argv, kUsage, out)) return 0;
  const std::string robot_arg = args.get("robot", "all");
  std::vector<std::string> robots;
  if (robot_arg == "all") {
    robots = {"atlas", "escher"};
  } else if (robot_arg == "atlas" || robot_arg == "escher") {
    robots = {robot_arg};
  } else {
    throw UsageError("--robot: expected atlas, escher or all, got '" + robot_arg + "'");
  }
  const int samples = bench::int_option(args, "samples", 300, 1);
  const int calls = bench::int_option(args, "calls", 50, 1);
  const std::string dir = args.get("robots-dir", fp::default_robots_dir());
  const auto selected = bench::peer_selection(args, {"mujoco", "dart"});
  bool use_mujoco = selected.at("mujoco"), use_dart = selected.at("dart");
  if (use_mujoco && !fp::have_mujoco()) {
    err << "bench dynamics: MuJoCo not found at configure time; skipping it\n";
    use_mujoco = false;
  }
  if (use_dart && !fp::have_dart()) {
    err << "bench dynamics: DART not found at configure time; skipping it\n";
    use_dart = false;
  }

  json results = json::array();
  const std::string load_before = bench::load_average();
  if (!load_before.empty()) out << "load average (1, 5, 15 min) at start: " << load_before << "\n";
  const fp::Kernel kernels[] = {fp::Kernel::rnea, fp::Kernel::crba, fp::Kernel::aba,
                                fp::Kernel::centroidal};
  out << std::fixed;
  for (const std::string& robot : robots) {
    const std::string path = dir + "/" + robot + ".urdf";
    fd::Model model;
    try {
      model = fd::load_urdf(path);
    } catch (const std::invalid_argument& e) {
      err << "bench dynamics: " << e.what() << "\n";
      return 2;
    }
    fd::Data data(model);
    std::vector<std::unique_ptr<fp::DynamicsPeer>> peers;
    if (use_mujoco) peers.push_back(fp::make_mujoco_peer(model));
    if (use_dart) peers.push_back(fp::make_dart_peer(std::filesystem::absolute(path), model));

    // Seeded random states within the joint limits.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto random_state = [&](Eigen::VectorXd& q, Eigen::VectorXd& v, Eigen::VectorXd& x) {
      q = model.neutral();
      q.head<3>() = Eigen::Vector3d(u(rng), u(rng), 1.0);
      q.segment<4>(3) = Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized();
      for (int j = 0; j < model.njoints(); ++j)
        q[7 + j] = model.lower_limit[j] +
                   0.5 * (u(rng) + 1.0) * (model.upper_limit[j] - model.lower_limit[j]);
      v = Eigen::VectorXd(model.nv);
      x = Eigen::VectorXd(model.nv);
      for (int k = 0; k < model.nv; ++k) {
        v[k] = u(rng);
        x[k] = 10.0 * u(rng);
      }
    };

    out << std::setprecision(2) << "robot " << model.name << " (nq " << model.nq << ", nv "
        << model.nv << ", " << model.total_mass() << " kg): median us per call over " << samples
        << " samples of " << calls << " calls\n";
    out << "  algorithm   engine       median_us   engine/fmpc  work\n";
    for (fp::Kernel kernel : kernels) {
      std::vector<Engine> engines;
      Eigen::VectorXd q, v, x;
      double sink = 0.0;
      const auto fmpc_call = [&, kernel] {
        switch (kernel) {
          case fp::Kernel::rnea:
            sink += fd::rnea(model, data, q, v, x)[7];
            return;
          case fp::Kernel::crba:
            sink += fd::crba(model, data, q)(7, 7);
            return;
          case fp::Kernel::aba:
            sink += fd::aba(model, data, q, v, x)[7];
            return;
          case fp::Kernel::centroidal:
            fd::centroidal(model, data, q, v);
            sink += data.dAg_v[0];
            return;
        }
      };
      engines.push_back({"fmpc", [](const auto&, const auto&, const auto&) {}, fmpc_call});
      for (auto& peer : peers) {
        fp::DynamicsPeer* p = peer.get();
        engines.push_back({p->name(),
                           [p](const Eigen::VectorXd& qq, const Eigen::VectorXd& vv,
                               const Eigen::VectorXd& xx) { p->prepare(qq, vv, xx); },
                           [p, kernel] { p->run(kernel); }});
      }
      std::vector<std::vector<double>> times(engines.size());
      for (int s = -5; s < samples; ++s) {  // 5 warm-up samples
        random_state(q, v, x);
        if (kernel == fp::Kernel::aba) x.head<6>().setZero();
        for (std::size_t e = 0; e < engines.size(); ++e) {
          engines[e].prepare(q, v, x);
          const auto t0 = Clock::now();
          for (int c = 0; c < calls; ++c) engines[e].call();
          const double dt = std::chrono::duration<double>(Clock::now() - t0).count() / calls;
          if (s >= 0) times[e].push_back(dt);
        }
      }
      if (sink == 12345.678) out << "";  // keeps the fmpc results observable
      const double ours = bench::percentile(times[0], 0.5);
      for (std::size_t e = 0; e < engines.size(); ++e) {
        const double med = bench::percentile(times[e], 0.5);
        std::string work = "fmpc::dynamics";
        if (e > 0) work = peers[e - 1]->describe(kernel);
        out << "  " << std::left << std::setw(12) << fp::to_string(kernel) << std::setw(10)
            << engines[e].name << std::right << std::setw(12) << std::setprecision(3) << med * 1e6
            << std::setw(14) << std::setprecision(2) << med / ours << "  " << work << "\n";
        results.push_back({{"robot", robot},
                           {"algorithm", fp::to_string(kernel)},
                           {"engine", engines[e].name},
                           {"median_s", json_number(med)},
                           {"samples", samples},
                           {"calls_per_sample", calls},
                           {"work", work}});
      }
    }
  }
  const std::string load_after = bench::load_average();
  if (!load_after.empty()) out << "load average (1, 5, 15 min) at end: " << load_after << "\n";
  if (args.has("json") && !bench::write_json_file(args.get("json", ""), json{{"results", results}},
                                                  2, "bench dynamics", err))
    return 2;
  return 0;
}

}  // namespace fmpc::experiments
