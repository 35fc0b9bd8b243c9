/// @file module.cpp
/// The pybind11 extension footstep_mpc._core: solve_qp and solve_file over the optimization
/// core (qp.hpp), plan / simulate / sweep through experiments_facade.hpp, and the helpers the
/// tests and the overhead measurement use (footstep_mpc._core.testing). NumPy arrays in and
/// out; the GIL is released while a solver, a simulation or a sweep runs.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "experiments_facade.hpp"
#include "fmpc/miqp/test_problems.hpp"
#include "qp.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace fmpc::python {
namespace {

using DenseArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A matrix argument: None (absent), a scipy.sparse matrix (anything with tocoo) or something
// NumPy reads as a 2-D array (a 1-D array is one row, as qpsolvers accepts for G and A).
miqp::SparseMatrix matrix_arg(const py::handle& obj, const char* name) {
  miqp::SparseMatrix M;
  if (obj.is_none()) return M;
  // NumPy arrays first: an attribute lookup that fails costs more than the rest of the
  // conversion of a small matrix.
  if (!py::isinstance<py::array>(obj) && py::hasattr(obj, "tocoo")) {
    const py::object coo = obj.attr("tocoo")();
    const auto shape = coo.attr("shape").cast<std::pair<long, long>>();
    const auto rows = py::array_t<long, py::array::forcecast>::ensure(coo.attr("row"));
    const auto cols = py::array_t<long, py::array::forcecast>::ensure(coo.attr("col"));
    const auto vals = DenseArray::ensure(coo.attr("data"));
    if (!rows || !cols || !vals)
      throw std::invalid_argument(std::string(name) + ": expected a sparse matrix of numbers");
    std::vector<miqp::Triplet> t;
    t.reserve(static_cast<std::size_t>(vals.size()));
    for (py::ssize_t k = 0; k < vals.size(); ++k)
      t.emplace_back(static_cast<int>(rows.at(k)), static_cast<int>(cols.at(k)), vals.at(k));
    M.resize(shape.first, shape.second);
    M.setFromTriplets(t.begin(), t.end());  // duplicates summed, as scipy does
    return M;
  }
  const DenseArray a = DenseArray::ensure(obj);
  if (!a)
    throw std::invalid_argument(std::string(name) +
                                ": expected a 2-D array of numbers or a scipy.sparse matrix");
  if (a.ndim() != 1 && a.ndim() != 2)
    throw std::invalid_argument(std::string(name) + ": expected a 2-D array, got " +
                                std::to_string(a.ndim()) + " dimensions");
  const Eigen::Index rows = a.ndim() == 2 ? a.shape(0) : 1;
  const Eigen::Index cols = a.ndim() == 2 ? a.shape(1) : a.shape(0);
  const double* d = a.data();
  M.resize(rows, cols);
  M.reserve(rows * cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    M.startVec(j);
    for (Eigen::Index i = 0; i < rows; ++i) {
      const double v = d[i * cols + j];
      // Exact zeros are structural zeros; NaN is kept so that validation reports it.
      if (v != 0.0) M.insertBack(i, j) = v;
    }
  }
  M.finalize();
  return M;
}

// A vector argument (None: empty). Returns the array so that the Map below stays valid.
DenseArray vector_arg(const py::handle& obj, const char* name) {
  if (obj.is_none()) return DenseArray();
  DenseArray a = DenseArray::ensure(obj);
  if (!a) throw std::invalid_argument(std::string(name) + ": expected a 1-D array of numbers");
  if (a.ndim() > 2 || (a.ndim() == 2 && a.shape(1) != 1 && a.shape(0) != 1))
    throw std::invalid_argument(std::string(name) + ": expected a 1-D array, got shape with " +
                                std::to_string(a.ndim()) + " dimensions");
  return a;
}

Eigen::Map<const Eigen::VectorXd> as_vector(const DenseArray& a) {
  if (!a) return {nullptr, 0};
  return {a.data(), static_cast<Eigen::Index>(a.size())};
}

QpSolution py_solve_qp(const py::object& P, const py::object& q, const py::object& G,
                       const py::object& h, const py::object& A, const py::object& b,
                       const py::object& lb, const py::object& ub, const std::string& solver) {
  const QpSolver s = parse_qp_solver(solver);
  if (q.is_none()) throw std::invalid_argument("q: expected a 1-D array, got None");
  const miqp::SparseMatrix Pm = matrix_arg(P, "P"), Gm = matrix_arg(G, "G"),
                           Am = matrix_arg(A, "A");
  const DenseArray qa = vector_arg(q, "q"), ha = vector_arg(h, "h"), ba = vector_arg(b, "b"),
                   la = vector_arg(lb, "lb"), ua = vector_arg(ub, "ub");
  py::gil_scoped_release release;
  return solve_qp(Pm, as_vector(qa), Gm, as_vector(ha), Am, as_vector(ba), as_vector(la),
                  as_vector(ua), s);
}

py::object json_to_python(const nlohmann::json& j) {
  if (j.is_null()) return py::none();
  return py::module_::import("json").attr("loads")(j.dump());
}

py::list table_to_python(const Table& t) {
  py::list out;
  for (const Column& c : t) {
    py::object values;
    if (const auto* d = std::get_if<std::vector<double>>(&c.values)) {
      values = py::array_t<double>(static_cast<py::ssize_t>(d->size()), d->data());
    } else if (const auto* i = std::get_if<std::vector<std::int64_t>>(&c.values)) {
      values = py::array_t<std::int64_t>(static_cast<py::ssize_t>(i->size()), i->data());
    } else if (const auto* u = std::get_if<std::vector<std::uint64_t>>(&c.values)) {
      values = py::array_t<std::uint64_t>(static_cast<py::ssize_t>(u->size()), u->data());
    } else if (const auto* b = std::get_if<std::vector<bool>>(&c.values)) {
      py::array_t<bool> a(static_cast<py::ssize_t>(b->size()));
      for (std::size_t i = 0; i < b->size(); ++i)
        a.mutable_at(static_cast<py::ssize_t>(i)) = (*b)[i];
      values = a;
    } else {
      values = py::cast(std::get<std::vector<std::string>>(c.values));
    }
    out.append(py::make_tuple(c.name, values));
  }
  return out;
}

py::tuple run_to_python(const CommandRun& r) {
  return py::make_tuple(json_to_python(r.document), table_to_python(r.table),
                        json_to_python(r.timings), r.log);
}

// ---------------------------------------------------------------- testing helpers
miqp::Problem generated_problem(const std::string& kind, std::uint64_t seed,
                                miqp::test_problems::PlantedSolution* planted, Eigen::VectorXd* x,
                                double* objective) {
  namespace tp = miqp::test_problems;
  tp::QpSpec spec;
  spec.n = 8;
  spec.m_eq = 2;
  spec.m_in = 10;
  if (kind == "strictly_convex") return tp::random_strictly_convex_qp(spec, seed, planted);
  if (kind == "strictly_convex_bounds") {
    spec.bounds = true;
    return tp::random_strictly_convex_qp(spec, seed, planted);
  }
  if (kind == "rank_deficient") return tp::random_rank_deficient_qp(spec, 4, seed, planted);
  if (kind == "lp") return tp::random_lp(spec, seed, planted);
  if (kind == "primal_infeasible") return tp::primal_infeasible_qp(6, 8, seed);
  if (kind == "dual_infeasible") return tp::dual_infeasible_qp(6, 8, false, seed);
  if (kind == "box") {
    tp::ClosedForm c = tp::box_projection(6, false, seed);
    *x = c.x;
    *objective = c.objective;
    return c.problem;
  }
  throw std::invalid_argument(
      "kind: expected strictly_convex, strictly_convex_bounds, rank_deficient, lp, box, "
      "primal_infeasible or dual_infeasible, got " +
      kind);
}

// A generated problem in the qpsolvers layout (dense matrices) with its planted optimum.
py::dict testing_problem(const std::string& kind, std::uint64_t seed) {
  miqp::test_problems::PlantedSolution planted;
  Eigen::VectorXd x;
  double objective = NAN;
  const miqp::Problem p = generated_problem(kind, seed, &planted, &x, &objective);
  if (planted.x.size() > 0) {
    x = planted.x;
    objective = planted.objective;
  }
  const Eigen::MatrixXd A = Eigen::MatrixXd(p.A);
  std::vector<int> eq, in;
  int row = 0;
  for (const miqp::Cone& c : p.cones) {
    if (c.type == miqp::ConeType::second_order) throw std::invalid_argument("kind: has a cone");
    for (int i = 0; i < c.dim; ++i, ++row)
      (c.type == miqp::ConeType::zero ? eq : in).push_back(row);
  }
  auto pick = [&](const std::vector<int>& rows, Eigen::MatrixXd& M, Eigen::VectorXd& v) {
    M.resize(static_cast<Eigen::Index>(rows.size()), p.num_vars());
    v.resize(M.rows());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      M.row(static_cast<Eigen::Index>(k)) = A.row(rows[k]);
      v[static_cast<Eigen::Index>(k)] = p.b[rows[k]];
    }
  };
  Eigen::MatrixXd Ae, G;
  Eigen::VectorXd be, h;
  pick(eq, Ae, be);
  pick(in, G, h);
  py::dict d;
  d["P"] = Eigen::MatrixXd(p.P);
  d["q"] = p.q;
  d["G"] = G.rows() > 0 ? py::cast(G) : py::none();
  d["h"] = G.rows() > 0 ? py::cast(h) : py::none();
  d["A"] = Ae.rows() > 0 ? py::cast(Ae) : py::none();
  d["b"] = Ae.rows() > 0 ? py::cast(be) : py::none();
  d["lb"] = p.lb.size() > 0 ? py::cast(p.lb) : py::none();
  d["ub"] = p.ub.size() > 0 ? py::cast(p.ub) : py::none();
  d["r"] = p.r;
  d["x"] = x.size() > 0 ? py::cast(x) : py::none();
  d["objective"] = objective;
  return d;
}

// The same generated problem solved by the core directly (no qpsolvers conversion).
QpSolution testing_solve(const std::string& kind, std::uint64_t seed, const std::string& solver) {
  miqp::test_problems::PlantedSolution planted;
  Eigen::VectorXd x;
  double objective = NAN;
  const miqp::Problem p = generated_problem(kind, seed, &planted, &x, &objective);
  const QpSolver s = parse_qp_solver(solver);
  py::gil_scoped_release release;
  return solve_convex_problem(p, -1, s);
}

// Seconds per call of the C++ solve_qp (the call footstep_mpc.solve_qp makes after converting
// its arguments) on already converted data, `repeats` times.
std::vector<double> time_cxx_solve_qp(const py::object& P, const py::object& q, const py::object& G,
                                      const py::object& h, const std::string& solver, int repeats) {
  const QpSolver s = parse_qp_solver(solver);
  const miqp::SparseMatrix Pm = matrix_arg(P, "P"), Gm = matrix_arg(G, "G");
  const miqp::SparseMatrix Am;
  const DenseArray qa = vector_arg(q, "q"), ha = vector_arg(h, "h");
  const Eigen::VectorXd empty;
  std::vector<double> times(static_cast<std::size_t>(std::max(0, repeats)));
  py::gil_scoped_release release;
  double sink = 0.0;
  for (double& t : times) {
    const auto t0 = std::chrono::steady_clock::now();
    const QpSolution r = solve_qp(Pm, as_vector(qa), Gm, as_vector(ha), Am, empty, empty, empty, s);
    t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sink += r.objective;
  }
  if (std::isnan(sink)) times.clear();  // keeps the solves observable
  return times;
}

// The real-time QP of experiments/bench/bench_realtime_qp.cpp (miqp/test_problems.hpp's
// generator, same draws from the same seed).
py::dict realtime_qp(int n, int m, int active, unsigned seed) {
  std::mt19937 rng(seed);
  const miqp::test_problems::DenseInequalityQp q =
      miqp::test_problems::realtime_qp(n, m, active, rng);
  // C-ordered copies: what a NumPy user passes.
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return py::dict("P"_a = RowMajor(q.H), "q"_a = q.g, "G"_a = RowMajor(q.G), "h"_a = q.h,
                  "x"_a = q.x);
}

py::object optional_number(bool present, double v) { return present ? py::cast(v) : py::none(); }

}  // namespace
}  // namespace fmpc::python

PYBIND11_MODULE(_core, m) {
  using namespace fmpc::python;
  m.doc() = "C++ core of footstep_mpc (use the footstep_mpc package, not this module).";
  py::register_exception<CommandError>(m, "ConfigError", PyExc_ValueError);

  py::class_<QpSolution>(m, "Solution", R"doc(
Result of solve_qp / solve_file.

Attributes:
  x: primal solution (NumPy array; the incumbent of a mixed-integer solve, empty without one).
  status: the toolkit's status vocabulary as a string: convex "solved", "almost_solved",
    "primal_infeasible", "dual_infeasible", "max_iterations", "time_limit",
    "numerical_error"; mixed-integer "optimal", "infeasible", "unbounded",
    "time_limit_with_solution", "time_limit_no_solution", "node_limit", "numerical_error".
  objective: 1/2 x'Px + q'x (+ the file's constant) at x; +inf when primal infeasible, -inf
    when unbounded.
  y: multipliers of Ax = b; z: multipliers of Gx <= h (>= 0); z_box: multipliers of the bounds,
    so that Px + q + G'z + A'y + z_box = 0 at an optimum (qpsolvers' convention). For a convex
    file z holds the duals of every row in file order and y is empty.
  gap, nodes, best_bound: branch-and-bound only (None otherwise).
  info: dict with iterations, setup_time, solve_time (as the solver reports them), wall_time
    (measured around the call), primal_residual, dual_residual, duality_gap, solver.
)doc")
      .def_readonly("x", &QpSolution::x)
      .def_readonly("y", &QpSolution::y)
      .def_readonly("z", &QpSolution::z)
      .def_readonly("z_box", &QpSolution::z_box)
      .def_readonly("status", &QpSolution::status)
      .def_readonly("objective", &QpSolution::objective)
      .def_property_readonly(
          "gap", [](const QpSolution& s) { return optional_number(s.mixed_integer, s.gap); })
      .def_property_readonly(
          "best_bound",
          [](const QpSolution& s) { return optional_number(s.mixed_integer, s.best_bound); })
      .def_property_readonly("nodes",
                             [](const QpSolution& s) -> py::object {
                               return s.mixed_integer ? py::cast(s.nodes) : py::none();
                             })
      .def_property_readonly(
          "found",
          [](const QpSolution& s) {
            return s.status == "solved" || s.status == "almost_solved" || s.status == "optimal" ||
                   s.status == "time_limit_with_solution" || s.status == "node_limit";
          },
          "True when x is a usable solution.")
      .def_property_readonly("info",
                             [](const QpSolution& s) {
                               py::dict d("iterations"_a = s.iterations,
                                          "setup_time"_a = s.setup_time_s,
                                          "solve_time"_a = s.solve_time_s,
                                          "wall_time"_a = s.wall_time_s, "solver"_a = s.solver);
                               if (s.mixed_integer) {
                                 d["relaxations"] = s.relaxations;
                               } else {
                                 d["primal_residual"] = s.primal_residual;
                                 d["dual_residual"] = s.dual_residual;
                                 d["duality_gap"] = s.duality_gap;
                               }
                               return d;
                             })
      .def("__repr__", [](const QpSolution& s) {
        return "<footstep_mpc.Solution status=" + s.status +
               " objective=" + std::to_string(s.objective) + " n=" + std::to_string(s.x.size()) +
               ">";
      });

  m.def("solve_qp", &py_solve_qp, "P"_a, "q"_a, "G"_a = py::none(), "h"_a = py::none(),
        "A"_a = py::none(), "b"_a = py::none(), "lb"_a = py::none(), "ub"_a = py::none(),
        "solver"_a = "ipm", R"doc(
Solve a convex QP with the toolkit's own solvers.

    minimize 1/2 x'Px + q'x  subject to  Gx <= h,  Ax = b,  lb <= x <= ub

Arguments follow the qpsolvers package: P (n x n, symmetric positive semidefinite, both
triangles), q (n), optional G/h, A/b, lb/ub; matrices dense (NumPy) or scipy.sparse; infinite
bounds allowed. solver: "ipm" (interior point, the default), "active_set" (Goldfarb-Idnani dual
active set; P must be positive definite) or "ipopt" (the reference peer).

Returns a Solution (x, status, objective, y, z, z_box, info). Invalid data (sizes, NaN,
a non-symmetric P, ...) raises ValueError with "FIELD: expected ..., got ..."; the outcome of
a solve (infeasible, unbounded, iteration limit) is a status, never an exception. The GIL is
released during the solve.
)doc");

  m.def(
      "solve_file",
      [](const std::string& path, const py::object& solver, const py::object& time_limit) {
        const std::string s = solver.is_none() ? std::string() : solver.cast<std::string>();
        std::optional<double> limit;
        if (!time_limit.is_none()) limit = time_limit.cast<double>();
        py::gil_scoped_release release;
        return solve_file(path, s, limit);
      },
      "path"_a, "solver"_a = py::none(), "time_limit"_a = py::none(), R"doc(
Read a QPS/MPS or CBF file (gzip too) and solve it.

A problem with integer variables goes to the toolkit's branch-and-bound (solver None or
"bnb"); a convex one to "ipm" (default), "active_set" or "ipopt". time_limit in seconds (None:
none). Returns a Solution; for mixed-integer problems gap, nodes and best_bound are set.
Unreadable files raise ValueError with "FILE:LINE: ..." as `fmpc solve` prints it.
)doc");

  m.def(
      "_plan",
      [](const std::string& path, const std::string& out) {
        CommandRun r;
        {
          py::gil_scoped_release release;
          r = run_plan(path, out);
        }
        return run_to_python(r);
      },
      "config_path"_a, "out"_a, "fmpc plan CONFIG --out OUT --no-plot; (plan, table, None, log).");
  m.def(
      "_simulate",
      [](const std::string& path, const std::string& out) {
        CommandRun r;
        {
          py::gil_scoped_release release;
          r = run_simulation(path, out);
        }
        return run_to_python(r);
      },
      "config_path"_a, "out"_a,
      "fmpc sim CONFIG --out OUT --no-plot; (summary, timeseries, timings, log).");
  m.def(
      "_sweep",
      [](const std::string& spec, const std::string& out, int jobs,
         const std::optional<std::string>& shard, bool resume) {
        CommandRun r;
        {
          py::gil_scoped_release release;
          r = run_sweep(spec, out, jobs, shard, resume);
        }
        return run_to_python(r);
      },
      "spec_path"_a, "out"_a, "jobs"_a, "shard"_a, "resume"_a,
      "fmpc sweep SPEC --out OUT ...; (manifest, results, timings, log).");

  py::module_ t = m.def_submodule("testing", "Helpers for the tests and the overhead measurement.");
  t.def("problem", &testing_problem, "kind"_a, "seed"_a,
        "A generated problem of the core's shared test set (miqp/test_problems.hpp) in the "
        "qpsolvers layout, with its planted optimum x and objective (None / NaN when unknown).");
  t.def("solve_generated", &testing_solve, "kind"_a, "seed"_a, "solver"_a = "ipm",
        "The same generated problem solved by the C++ core directly, without the Python "
        "argument conversion.");
  t.def("realtime_qp", &realtime_qp, "n"_a = 6, "m"_a = 12, "active"_a = 3, "seed"_a = 2024,
        "The real-time QP of bench_realtime_qp (n = 6, m = 12, 3 active rows, seed 2024 by "
        "default) as P, q, G, h and the planted x.");
  t.def("time_cxx_solve_qp", &time_cxx_solve_qp, "P"_a, "q"_a, "G"_a, "h"_a,
        "solver"_a = "active_set", "repeats"_a = 1000,
        "Seconds of each of `repeats` calls of the C++ solve_qp that footstep_mpc.solve_qp "
        "makes, on arguments converted once.");
}
