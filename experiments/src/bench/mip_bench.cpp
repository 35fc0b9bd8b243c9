#include "fmpc/experiments/mip_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "fmpc/experiments/json_util.hpp"
#include "fmpc/miqp/bonmin_adapter.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::experiments {
namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

std::optional<MipSolver> parse_mip_solver(std::string_view name) {
  if (name == "bnb") return MipSolver::bnb;
  if (name == "bonmin") return MipSolver::bonmin;
  return std::nullopt;
}

std::map<std::string, MipReference> read_mip_reference_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  int lineno = 0;
  std::map<std::string, int> col;  // first occurrence of each header name
  std::map<std::string, MipReference> out;
  auto cell = [](const std::vector<std::string>& c, const std::map<std::string, int>& cols,
                 const char* key) -> std::string {
    const auto it = cols.find(key);
    if (it == cols.end() || it->second >= static_cast<int>(c.size())) return "";
    return c[static_cast<std::size_t>(it->second)];
  };
  while (std::getline(in, line)) {
    ++lineno;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = split_csv(line);
    if (col.empty()) {
      for (std::size_t i = 0; i < cells.size(); ++i) col.emplace(cells[i], static_cast<int>(i));
      if (!col.count("instance") && !col.count("name") && !col.count("problem"))
        throw std::runtime_error(path + ":" + std::to_string(lineno) +
                                 ": expected a header with an 'instance' column, got '" + line +
                                 "'");
      continue;
    }
    auto number = [&](const std::string& s, const char* what) -> std::optional<double> {
      if (s.empty()) return std::nullopt;
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (*end != '\0' || !std::isfinite(v))
        throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + what +
                                 ": expected a finite number, got '" + s + "'");
      return v;
    };
    MipReference r;
    r.name = cells.empty() ? "" : cells[0];
    if (r.name.empty()) continue;
    if (auto v = number(cell(cells, col, "variables"), "variables")) r.variables = int(*v);
    if (auto v = number(cell(cells, col, "integers"), "integers")) r.integers = int(*v);
    if (auto v = number(cell(cells, col, "constraints"), "constraints")) r.constraints = int(*v);
    r.reference_objective = number(cell(cells, col, "reference_objective"), "reference_objective");
    r.certified_objective =
        number(cell(cells, col, "cblib_certified_objective"), "cblib_certified_objective");
    r.trusted = cell(cells, col, "trusted") == "yes";
    if (auto v = number(cell(cells, col, "match_tolerance"), "match_tolerance"))
      r.match_tolerance = *v;
    out[r.name] = r;
  }
  return out;
}

MipBenchRow run_mip_solver(const miqp::Problem& problem, MipSolver solver, double time_limit_s,
                           const std::optional<double>& reference, double match_tolerance,
                           bool bnb_hull) {
  MipBenchRow row;
  row.solver = std::string(to_string(solver));
  row.has_reference = reference.has_value();
  if (reference) row.reference = *reference;
  row.match_tolerance = match_tolerance;
  const auto t0 = std::chrono::steady_clock::now();
  miqp::BnbResult r;
  try {
    if (solver == MipSolver::bnb) {
      miqp::BnbSettings s;
      s.time_limit_s = time_limit_s;
      s.hull_disjunctions = bnb_hull;
      r = miqp::solve_bnb(problem, s);
    } else {
      miqp::BonminSettings s;
      s.time_limit_s = time_limit_s;
      r = miqp::solve_bonmin(problem, s);
    }
  } catch (const std::exception& e) {
    row.status = "refused";
    row.error = e.what();
    row.time_s = time_limit_s;
    return row;
  }
  row.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  row.status = std::string(miqp::to_string(r.status));
  row.nodes = r.nodes;
  row.iterations = static_cast<int>(std::min<long>(r.relaxations, 2000000000L));
  row.gap = r.gap;
  row.best_bound = r.best_bound;
  row.objective = r.objective;
  if (r.x.size() != problem.num_vars() || !r.x.allFinite()) return row;
  row.objective = problem.objective(r.x);
  row.violation = problem.constraint_violation(r.x).scaled;
  bool integral = true;
  for (int j : problem.integer_vars)
    if (std::abs(r.x[j] - std::round(r.x[j])) > 1e-5) integral = false;
  const bool match = !reference || std::abs(row.objective - *reference) <=
                                       match_tolerance * std::max(1.0, std::abs(*reference));
  row.success = r.status == miqp::MipStatus::optimal && integral && row.violation <= 1e-6 &&
                match && row.time_s <= time_limit_s;
  return row;
}

MipBenchSummary summarize_mip(const std::vector<MipBenchRow>& rows, const std::string& solver,
                              double time_limit_s) {
  return summarize_rows(rows, solver, time_limit_s, 1.0);
}

MipBenchReport run_mip_bench(const MipBenchOptions& o, std::ostream& log) {
  std::map<std::string, MipReference> refs;
  const fs::path ref_path = fs::path(o.suite_dir) / "reference.csv";
  if (fs::exists(ref_path)) refs = read_mip_reference_csv(ref_path.string());
  std::vector<std::string> files;
  for (const std::string& f : list_suite_files(o.suite_dir)) {
    const std::string name = problem_name(f);
    if (!o.filter.empty() && name.find(o.filter) == std::string::npos) continue;
    const auto it = refs.find(name);
    if (o.trusted_only && (it == refs.end() || !it->second.trusted)) continue;
    if (o.max_vars >= 0 && it != refs.end() && it->second.variables > o.max_vars) continue;
    files.push_back(f);
  }
  MipBenchReport report;
  std::size_t index = 0;
  for (const std::string& file : files) {
    ++index;
    const std::string name = problem_name(file);
    const auto it = refs.find(name);
    std::optional<double> reference;
    double tol = 1e-5;
    if (it != refs.end()) {
      reference = it->second.objective();
      tol = it->second.match_tolerance;
    }
    miqp::Problem problem;
    const std::string read_error = read_suite_problem(file, problem);
    // Without a reference row the size is only known after reading.
    if (read_error.empty() && o.max_vars >= 0 && problem.num_vars() > o.max_vars) continue;
    for (MipSolver solver : o.solvers) {
      MipBenchRow row;
      if (!read_error.empty()) {
        row.solver = std::string(to_string(solver));
        row.status = "read_error";
        row.error = read_error;
        row.time_s = o.time_limit_s;
        row.has_reference = reference.has_value();
        if (reference) row.reference = *reference;
      } else {
        row = run_mip_solver(problem, solver, o.time_limit_s, reference, tol, o.bnb_hull);
      }
      row.name = name;
      log << "[" << index << "/" << files.size() << "] " << name << " " << row.solver << ": "
          << row.status << (row.success ? " ok" : " FAIL") << " obj=" << row.objective
          << " nodes=" << row.nodes << " t=" << row.time_s << "s"
          << (row.error.empty() ? "" : " (" + row.error + ")") << std::endl;
      report.rows.push_back(std::move(row));
    }
  }
  for (MipSolver solver : o.solvers) {
    const std::string s(to_string(solver));
    report.summary.emplace_back(s, summarize_mip(report.rows, s, o.time_limit_s));
  }
  return report;
}

nlohmann::json mip_report_json(const MipBenchReport& report, const MipBenchOptions& o) {
  using json = nlohmann::json;
  json j;
  j["summary"] = json::object();
  for (const auto& [solver, s] : report.summary) j["summary"][solver] = summary_json(s);
  j["problems"] = json::array();
  for (const MipBenchRow& r : report.rows) {
    json row = row_json(r);
    row["nodes"] = r.nodes;
    row["gap"] = json_number(r.gap);
    row["best_bound"] = json_number(r.best_bound);
    j["problems"].push_back(row);
  }
  j["settings"] = {{"suite", o.suite_dir},   {"time_limit_s", o.time_limit_s},
                   {"max_vars", o.max_vars}, {"trusted", o.trusted_only},
                   {"rel_gap", 1e-6},        {"shift_s", 1.0}};
  return j;
}

}  // namespace fmpc::experiments
