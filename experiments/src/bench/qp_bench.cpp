#include "fmpc/experiments/qp_bench.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "fmpc/experiments/json_util.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::experiments {
namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

}  // namespace

std::map<std::string, double> read_reference_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::map<std::string, double> refs;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const auto comma = line.find(',');
    if (comma == std::string::npos)
      throw std::runtime_error(path + ":" + std::to_string(lineno) +
                               ": expected 'problem,objective', got '" + line + "'");
    const std::string name = trim(line.substr(0, comma));
    const std::string value = trim(line.substr(comma + 1, line.find(',', comma + 1) - comma - 1));
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v)) {
      if (lineno == 1) continue;  // header
      throw std::runtime_error(path + ":" + std::to_string(lineno) +
                               ": expected a finite objective, got '" + value + "'");
    }
    refs[name] = v;
  }
  return refs;
}

std::vector<std::string> list_suite_files(const std::string& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::string name = lower(e.path().filename().string());
    if (name.size() > 3 && name.ends_with(".gz")) name.resize(name.size() - 3);
    for (const char* ext : {".qps", ".mps", ".sif", ".cbf"})
      if (name.ends_with(ext)) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string problem_name(const std::string& path) { return miqp::problem_stem(path); }

std::string read_suite_problem(const std::string& path, miqp::Problem& problem) {
  try {
    problem = miqp::read_problem(path);
    problem.validate();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

double shifted_geomean(const std::vector<double>& times, double shift) {
  if (times.empty()) return 0.0;
  double sum = 0.0;
  for (double t : times) sum += std::log(t + shift);
  return std::exp(sum / static_cast<double>(times.size())) - shift;
}

Acceptance accept(const miqp::Problem& problem, const miqp::Result& result,
                  const double* reference) {
  Acceptance a;
  if (result.x.size() != problem.num_vars() || !result.x.allFinite()) return a;
  a.objective = problem.objective(result.x);
  a.violation = problem.constraint_violation(result.x).scaled;
  a.feasible = a.violation <= 1e-6;
  if (reference != nullptr)
    a.objective_ok =
        std::abs(a.objective - *reference) <= 1e-6 * std::max(1.0, std::abs(*reference));
  else
    a.objective_ok = miqp::has_solution(result.status);
  a.success = a.objective_ok && a.feasible && std::isfinite(a.objective);
  return a;
}

BenchSummary summarize(const std::vector<BenchRow>& rows, const std::string& solver,
                       double time_limit_s) {
  return summarize_rows(rows, solver, time_limit_s, 10.0);
}

nlohmann::json summary_json(const BenchSummary& s) {
  return {{"solved", s.solved},
          {"total", s.total},
          {"success_rate", s.success_rate},
          {"shifted_geomean_s", s.shifted_geomean_s},
          {"median_time_s", s.median_time_s}};
}

nlohmann::json row_json(const BenchRow& r) {
  nlohmann::json row = {
      {"name", r.name},
      {"solver", r.solver},
      {"status", r.status},
      {"objective", json_number(r.objective)},
      {"reference", r.has_reference ? json_number(r.reference) : nlohmann::json(nullptr)},
      {"time_s", r.time_s},
      {"iterations", r.iterations},
      {"violation", json_number(r.violation)},
      {"success", r.success}};
  if (!r.error.empty()) row["error"] = r.error;
  return row;
}

nlohmann::json qp_report_json(const QpBenchReport& report, const QpBenchOptions& o) {
  nlohmann::json j;
  j["summary"] = nlohmann::json::object();
  for (const auto& [solver, s] : report.summary) j["summary"][solver] = summary_json(s);
  j["problems"] = nlohmann::json::array();
  for (const BenchRow& r : report.rows) j["problems"].push_back(row_json(r));
  j["settings"] = {
      {"suite", o.suite_dir}, {"time_limit_s", o.time_limit_s}, {"tol", o.tol}, {"shift_s", 10.0}};
  return j;
}

QpBenchReport run_qp_bench(const QpBenchOptions& options, std::ostream& log) {
  std::map<std::string, double> refs;
  const fs::path ref_path = fs::path(options.suite_dir) / "reference.csv";
  if (fs::exists(ref_path)) refs = read_reference_csv(ref_path.string());

  std::vector<std::string> files = list_suite_files(options.suite_dir);
  if (!options.filter.empty())
    std::erase_if(files, [&](const std::string& f) {
      return problem_name(f).find(options.filter) == std::string::npos;
    });

  QpBenchReport report;
  std::size_t index = 0;
  for (const std::string& file : files) {
    ++index;
    const std::string name = problem_name(file);
    const auto ref_it = refs.find(name);
    const double* reference = ref_it == refs.end() ? nullptr : &ref_it->second;
    miqp::Problem problem;
    const std::string read_error = read_suite_problem(file, problem);
    for (ConvexSolver solver : options.solvers) {
      BenchRow row;
      row.name = name;
      row.solver = std::string(to_string(solver));
      row.has_reference = reference != nullptr;
      if (reference) row.reference = *reference;
      if (!read_error.empty()) {
        row.status = "read_error";
        row.error = read_error;
        row.time_s = options.time_limit_s;
      } else {
        try {
          ConvexSolveOptions so;
          so.tol = options.tol;
          so.time_limit_s = options.time_limit_s;
          const ConvexRun run = solve_convex(problem, solver, so);
          const Acceptance a = accept(problem, run.result, reference);
          row.status = std::string(miqp::to_string(run.result.status));
          row.objective = a.objective;
          row.violation = a.violation;
          row.iterations = run.result.info.iterations;
          row.time_s = run.wall_time_s;
          row.success = a.success && run.wall_time_s <= options.time_limit_s;
        } catch (const std::exception& e) {
          row.status = "refused";
          row.error = e.what();
          row.time_s = options.time_limit_s;
        }
      }
      log << "[" << index << "/" << files.size() << "] " << name << " " << row.solver << ": "
          << row.status << (row.success ? " ok" : " FAIL") << " obj=" << row.objective
          << " t=" << row.time_s << "s" << (row.error.empty() ? "" : " (" + row.error + ")")
          << std::endl;
      report.rows.push_back(std::move(row));
    }
  }
  for (ConvexSolver solver : options.solvers) {
    const std::string s(to_string(solver));
    report.summary.emplace_back(s, summarize(report.rows, s, options.time_limit_s));
  }
  return report;
}

}  // namespace fmpc::experiments
