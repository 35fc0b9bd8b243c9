#include "fmpc/miqp/qps_reader.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <unordered_map>
#include <utility>

#include "reader_entries.hpp"

namespace fmpc::miqp {
namespace {

using text::parse_extended;
using text::parse_finite;
using text::quote;

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Bound values at or beyond this magnitude mean "no bound" (the usual MPS convention).
constexpr double kInfinityThreshold = 1e30;

struct TransparentHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};
using NameMap = std::unordered_map<std::string, int, TransparentHash, std::equal_to<>>;

enum class Section {
  none,
  rows,
  columns,
  rhs,
  ranges,
  bounds,
  quad_lower,  // QUADOBJ, QSECTION on the objective: lower triangle, mirrored
  quad_full,   // QMATRIX: both triangles listed
  objsense,
  objname,
};

struct Row {
  std::string name;
  char type = 'N';  // N, E, L, G
  double rhs = 0.0;
  double range = 0.0;
  bool has_rhs = false;
  bool has_range = false;
};

/// One COLUMNS or quadratic entry, with the line it came from for error messages.
using detail::Entry;

/// The six fixed-MPS fields (1-based columns 2-3, 5-12, 15-22, 25-36, 40-47, 50-61). Number
/// fields are read a little wider (23-39 and 48-end) so that numbers written slightly off their
/// columns still parse. False when a separator column (1, 4, 13, 14) is not blank.
bool fixed_fields(std::string_view line, std::array<std::string_view, 6>& f) {
  auto blank_at = [&](std::size_t k) {
    return k >= line.size() || line[k] == ' ' || line[k] == '\t';
  };
  if (!blank_at(0) || !blank_at(3) || !blank_at(12) || !blank_at(13)) return false;
  auto field = [&](std::size_t start, std::size_t len) {
    if (start >= line.size()) return std::string_view();
    return text::trim(line.substr(start, len));
  };
  f[0] = field(1, 2);
  f[1] = field(4, 8);
  f[2] = field(14, 8);
  f[3] = field(22, 17);
  f[4] = field(39, 8);
  f[5] = field(47, std::string_view::npos);
  return true;
}

class QpsParser {
 public:
  QpsParser(std::string_view text, const std::string& source) : source_(source), cursor_(text) {}

  Problem parse() {
    std::string_view line;
    bool ended = false;
    while (cursor_.next(line)) {
      if (line.empty() || line.front() == '*') continue;
      text::split_blanks(line, tok_);
      if (tok_.empty()) continue;
      if (line.front() != ' ' && line.front() != '\t') {
        if (header(line)) {
          ended = true;
          break;
        }
        continue;
      }
      data(line);
    }
    if (!ended) {
      throw ParseError(source_, cursor_.end_line(), "unexpected end of file: missing ENDATA");
    }
    return build();
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw ParseError(source_, cursor_.line_number(), message);
  }

  // ---------------------------------------------------------------- section headers
  /// Handles a line starting in column 1; true at ENDATA.
  bool header(std::string_view line) {
    const std::string_view key = tok_[0];
    auto require = [&](bool ok, const char* what) {
      if (!ok) fail(std::string("section ") + std::string(key) + " must come after " + what);
    };
    auto once = [&](bool& seen) {
      if (seen) fail("duplicate section " + std::string(key));
      seen = true;
    };
    if (key == "NAME") {
      if (seen_rows_) fail("NAME must come before ROWS");
      once(seen_name_);
      if (tok_.size() > 1) name_ = std::string(tok_[1]);
      section_ = Section::none;
    } else if (key == "ROWS") {
      once(seen_rows_);
      section_ = Section::rows;
    } else if (key == "COLUMNS") {
      require(seen_rows_, "ROWS");
      once(seen_columns_);
      resolve_objective();
      section_ = Section::columns;
    } else if (key == "RHS") {
      require(seen_columns_, "COLUMNS");
      once(seen_rhs_);
      section_ = Section::rhs;
    } else if (key == "RANGES") {
      require(seen_columns_, "COLUMNS");
      once(seen_ranges_);
      section_ = Section::ranges;
    } else if (key == "BOUNDS") {
      require(seen_columns_, "COLUMNS");
      once(seen_bounds_);
      section_ = Section::bounds;
    } else if (key == "QUADOBJ" || key == "QMATRIX" || key == "QSECTION") {
      require(seen_columns_, "COLUMNS");
      once(seen_quad_);
      if (key == "QSECTION") {
        // QSECTION names a row: the objective's is the quadratic objective (lower triangle, as
        // QUADOBJ); any other row would be a quadratic constraint.
        if (tok_.size() < 2) fail("expected a row name after QSECTION, got nothing");
        const bool is_objective =
            objective_row_ >= 0 && tok_[1] == rows_[static_cast<std::size_t>(objective_row_)].name;
        if (!is_objective) {
          fail("quadratic constraints are not supported (QSECTION for row " + quote(tok_[1]) +
               ", which is not the objective)");
        }
      }
      quad_full_ = key == "QMATRIX";
      section_ = quad_full_ ? Section::quad_full : Section::quad_lower;
    } else if (key == "OBJSENSE" || key == "OBJSENCE") {
      once(seen_objsense_);
      section_ = Section::objsense;
      if (tok_.size() > 1) {
        set_sense(tok_[1]);
        if (tok_.size() > 2) fail("expected one word after OBJSENSE, got " + quote(line));
        section_ = Section::none;
      }
    } else if (key == "OBJNAME") {
      if (seen_columns_) fail("OBJNAME must come before COLUMNS");
      once(seen_objname_);
      section_ = Section::objname;
      if (tok_.size() > 1) {
        objective_name_ = std::string(tok_[1]);
        section_ = Section::none;
      }
    } else if (key == "ENDATA") {
      if (!seen_rows_) fail("missing ROWS section before ENDATA");
      if (!seen_columns_) fail("missing COLUMNS section before ENDATA");
      end_line_ = cursor_.line_number();
      return true;
    } else if (key == "QCMATRIX" || key == "CSECTION" || key == "SOS" || key == "SETS" ||
               key == "INDICATORS" || key == "LAZYCONS" || key == "USERCUTS" || key == "PWLOBJ" ||
               key == "GENCONS" || key == "BRANCH") {
      fail("unsupported section " + std::string(key));
    } else {
      fail("unknown section " + quote(key) +
           " (expected NAME, ROWS, COLUMNS, RHS, RANGES, BOUNDS, QUADOBJ, QMATRIX, QSECTION, "
           "OBJSENSE, OBJNAME or ENDATA)");
    }
    return false;
  }

  void set_sense(std::string_view word) {
    if (word == "MAX" || word == "MAXIMIZE") {
      maximize_ = true;
    } else if (word == "MIN" || word == "MINIMIZE") {
      maximize_ = false;
    } else {
      fail("expected MIN or MAX in OBJSENSE, got " + quote(word));
    }
  }

  /// The objective is the row named by OBJNAME, else the first N row.
  void resolve_objective() {
    if (!objective_name_.empty()) {
      const auto it = row_index_.find(objective_name_);
      if (it == row_index_.end() || rows_[static_cast<std::size_t>(it->second)].type != 'N') {
        fail("OBJNAME " + quote(objective_name_) + " is not an N row");
      }
      objective_row_ = it->second;
    }
  }

  // ---------------------------------------------------------------- data lines
  void data(std::string_view line) {
    switch (section_) {
      case Section::none:
        fail("data line outside of a section: " + quote(text::trim(line)));
      case Section::rows:
        rows_line(line);
        break;
      case Section::columns:
        columns_line(line);
        break;
      case Section::rhs:
        rhs_line(line, false);
        break;
      case Section::ranges:
        rhs_line(line, true);
        break;
      case Section::bounds:
        bounds_line(line);
        break;
      case Section::quad_lower:
      case Section::quad_full:
        quad_line(line);
        break;
      case Section::objsense:
        if (tok_.size() != 1) fail("expected MIN or MAX in OBJSENSE, got " + quote(line));
        set_sense(tok_[0]);
        section_ = Section::none;
        break;
      case Section::objname:
        if (tok_.size() != 1) fail("expected one row name in OBJNAME, got " + quote(line));
        objective_name_ = std::string(tok_[0]);
        section_ = Section::none;
        break;
    }
  }

  /// Tries the free-format reading first (the fixed one first once a line needed it), and the
  /// other one if the first does not give valid fields. `attempt` returns an error text or
  /// nothing, and applies the line only on success.
  template <class Attempt>
  void two_ways(std::string_view line, Attempt&& attempt) {
    std::array<std::string_view, 6> f;
    const bool fixed_ok = fixed_fields(line, f);
    if (prefer_fixed_ && fixed_ok) {
      const std::optional<std::string> fixed_err = attempt(true, f);
      if (!fixed_err) return;
      if (!attempt(false, f)) return;
      fail(*fixed_err);
    }
    const std::optional<std::string> free_err = attempt(false, f);
    if (!free_err) return;
    if (fixed_ok && !attempt(true, f)) {
      prefer_fixed_ = true;
      return;
    }
    fail(*free_err);
  }

  int find_row(std::string_view name) const {
    const auto it = row_index_.find(name);
    return it == row_index_.end() ? -1 : it->second;
  }
  int find_col(std::string_view name) const {
    if (name == last_col_name_ && last_col_ >= 0) return last_col_;
    const auto it = col_index_.find(name);
    return it == col_index_.end() ? -1 : it->second;
  }

  void rows_line(std::string_view line) {
    two_ways(
        line,
        [&](bool fixed, const std::array<std::string_view, 6>& f) -> std::optional<std::string> {
          std::string_view type;
          std::string_view name;
          if (fixed) {
            if (!f[2].empty() || !f[3].empty() || !f[4].empty() || !f[5].empty()) {
              return "expected a row type and a name, got " + quote(text::trim(line));
            }
            type = f[0];
            name = f[1];
          } else {
            if (tok_.size() != 2)
              return "expected a row type and a name, got " + quote(text::trim(line));
            type = tok_[0];
            name = tok_[1];
          }
          if (type.size() != 1 ||
              std::string_view("NELG").find(type[0]) == std::string_view::npos) {
            return "expected row type N, E, L or G, got " + quote(type);
          }
          if (name.empty()) return std::string("expected a row name, got nothing");
          if (find_row(name) >= 0) return "duplicate row name " + quote(name);
          Row row;
          row.name = std::string(name);
          row.type = type[0];
          row_index_.emplace(row.name, static_cast<int>(rows_.size()));
          if (row.type == 'N' && objective_row_ < 0 && objective_name_.empty()) {
            objective_row_ = static_cast<int>(rows_.size());
          }
          rows_.push_back(std::move(row));
          return std::nullopt;
        });
  }

  int add_column(std::string_view name) {
    const int j = static_cast<int>(col_names_.size());
    col_names_.emplace_back(name);
    col_index_.emplace(col_names_.back(), j);
    lb_.push_back(0.0);
    ub_.push_back(kInf);
    lb_set_.push_back(0);
    integer_.push_back(in_integer_block_ ? 1 : 0);
    return j;
  }

  void columns_line(std::string_view line) {
    // MARKER lines switch integer blocks on and off: NAME 'MARKER' 'INTORG' / 'INTEND'.
    if (std::find(tok_.begin(), tok_.end(), std::string_view("'MARKER'")) != tok_.end()) {
      if (std::find(tok_.begin(), tok_.end(), std::string_view("'INTORG'")) != tok_.end()) {
        if (in_integer_block_) fail("'INTORG' marker inside an integer block");
        in_integer_block_ = true;
      } else if (std::find(tok_.begin(), tok_.end(), std::string_view("'INTEND'")) != tok_.end()) {
        if (!in_integer_block_) fail("'INTEND' marker without a matching 'INTORG'");
        in_integer_block_ = false;
      } else {
        fail("expected 'INTORG' or 'INTEND' on a MARKER line, got " + quote(text::trim(line)));
      }
      return;
    }
    two_ways(
        line,
        [&](bool fixed, const std::array<std::string_view, 6>& f) -> std::optional<std::string> {
          std::string_view col;
          std::array<std::string_view, 2> row{};
          std::array<std::string_view, 2> val{};
          int pairs = 0;
          if (fixed) {
            col = f[1];
            row = {f[2], f[4]};
            val = {f[3], f[5]};
            pairs = f[4].empty() && f[5].empty() ? 1 : 2;
          } else {
            if (tok_.size() != 3 && tok_.size() != 5) {
              return "expected COLUMN ROW VALUE [ROW VALUE], got " + quote(text::trim(line));
            }
            col = tok_[0];
            row = {tok_[1], tok_.size() == 5 ? tok_[3] : std::string_view()};
            val = {tok_[2], tok_.size() == 5 ? tok_[4] : std::string_view()};
            pairs = tok_.size() == 5 ? 2 : 1;
          }
          if (col.empty()) return std::string("expected a column name, got nothing");
          std::array<int, 2> ri{};
          std::array<double, 2> vi{};
          for (int k = 0; k < pairs; ++k) {
            ri[k] = find_row(row[k]);
            if (ri[k] < 0) return "unknown row " + quote(row[k]) + " in COLUMNS";
            const auto v = parse_finite(val[k]);
            if (!v) return "expected a finite number, got " + quote(val[k]);
            vi[k] = *v;
          }
          int j = find_col(col);
          if (j < 0) j = add_column(col);
          last_col_ = j;
          last_col_name_ = col_names_[static_cast<std::size_t>(j)];
          for (int k = 0; k < pairs; ++k) {
            entries_.push_back({ri[k], j, vi[k], cursor_.line_number()});
          }
          return std::nullopt;
        });
  }

  /// RHS and RANGES share a layout: [SET] ROW VALUE [ROW VALUE].
  void rhs_line(std::string_view line, bool ranges) {
    two_ways(
        line,
        [&](bool fixed, const std::array<std::string_view, 6>& f) -> std::optional<std::string> {
          std::string_view set;
          std::array<std::string_view, 2> row{};
          std::array<std::string_view, 2> val{};
          int pairs = 0;
          if (fixed) {
            set = f[1];
            row = {f[2], f[4]};
            val = {f[3], f[5]};
            pairs = f[4].empty() && f[5].empty() ? 1 : 2;
          } else {
            const std::size_t n = tok_.size();
            if (n < 2 || n > 5) return "expected [SET] ROW VALUE [ROW VALUE], got " + quote(line);
            const std::size_t first = n % 2;  // odd count: a set name comes first
            if (first == 1) set = tok_[0];
            pairs = static_cast<int>((n - first) / 2);
            for (int k = 0; k < pairs; ++k) {
              row[k] = tok_[first + 2 * k];
              val[k] = tok_[first + 2 * k + 1];
            }
          }
          std::array<int, 2> ri{};
          std::array<double, 2> vi{};
          for (int k = 0; k < pairs; ++k) {
            ri[k] = find_row(row[k]);
            if (ri[k] < 0)
              return "unknown row " + quote(row[k]) + (ranges ? " in RANGES" : " in RHS");
            const auto v = parse_finite(val[k]);
            if (!v) return "expected a finite number, got " + quote(val[k]);
            vi[k] = *v;
          }
          // Only the first named set is used (the MPS rule); lines of other sets are skipped.
          std::string& chosen = ranges ? range_set_ : rhs_set_;
          if (!set.empty()) {
            if (chosen.empty()) chosen = std::string(set);
            if (set != chosen) return std::nullopt;
          }
          for (int k = 0; k < pairs; ++k) {  // check everything before changing anything
            const Row& r = rows_[static_cast<std::size_t>(ri[k])];
            if ((ranges ? r.has_range : r.has_rhs) || (pairs == 2 && ri[0] == ri[1])) {
              return std::string("duplicate ") + (ranges ? "RANGES" : "RHS") + " entry for row " +
                     quote(r.name);
            }
          }
          for (int k = 0; k < pairs; ++k) {
            Row& r = rows_[static_cast<std::size_t>(ri[k])];
            if (ranges) {
              if (r.type == 'N') continue;  // ranges on free rows mean nothing
              r.has_range = true;
              r.range = vi[k];
            } else {
              r.has_rhs = true;
              r.rhs = vi[k];
            }
          }
          return std::nullopt;
        });
  }

  void bounds_line(std::string_view line) {
    two_ways(
        line,
        [&](bool fixed, const std::array<std::string_view, 6>& f) -> std::optional<std::string> {
          std::string_view type;
          std::string_view set;
          std::string_view col;
          std::string_view val;
          type = fixed ? f[0] : tok_[0];
          static constexpr std::array<std::string_view, 10> kTypes = {"UP", "LO", "FX", "FR", "MI",
                                                                      "PL", "BV", "LI", "UI", "SC"};
          if (std::find(kTypes.begin(), kTypes.end(), type) == kTypes.end()) {
            return "expected bound type UP, LO, FX, FR, MI, PL, BV, LI, UI or SC, got " +
                   quote(type);
          }
          const bool needs_value = !(type == "FR" || type == "MI" || type == "PL" || type == "BV");
          if (fixed) {
            set = f[1];
            col = f[2];
            val = f[3];
            if (!f[4].empty() || !f[5].empty()) return "unexpected fields after the bound value";
          } else {
            const std::size_t n = tok_.size();
            if (n == 4) {
              set = tok_[1], col = tok_[2], val = tok_[3];
            } else if (n == 3 && needs_value) {
              col = tok_[1], val = tok_[2];
            } else if (n == 3) {
              // FR/MI/PL/BV: "TYPE SET COL" or "TYPE COL VALUE" (value ignored).
              if (find_col(tok_[1]) >= 0 && find_col(tok_[2]) < 0 && parse_finite(tok_[2])) {
                col = tok_[1], val = tok_[2];
              } else {
                set = tok_[1], col = tok_[2];
              }
            } else if (n == 2 && !needs_value) {
              col = tok_[1];
            } else {
              return "expected TYPE [SET] COLUMN" + std::string(needs_value ? " VALUE" : "") +
                     ", got " + quote(text::trim(line));
            }
          }
          const int j = find_col(col);
          if (j < 0) return "unknown column " + quote(col) + " in BOUNDS";
          if (type == "SC") {
            return std::string("semi-continuous bounds (SC) are not supported");
          }
          double v = 0.0;
          if (needs_value) {
            const auto parsed = parse_extended(val);
            if (!parsed) return "expected a number, got " + quote(val);
            v = *parsed;
            if (v >= kInfinityThreshold) v = kInf;
            if (v <= -kInfinityThreshold) v = -kInf;
          }
          if (!set.empty()) {
            if (bound_set_.empty()) bound_set_ = std::string(set);
            if (set != bound_set_) return std::nullopt;
          }
          apply_bound(type, static_cast<std::size_t>(j), v);
          return std::nullopt;
        });
  }

  void apply_bound(std::string_view type, std::size_t j, double v) {
    auto upper = [&] {
      if (v == -kInf) fail("expected an upper bound above -infinity, got -infinity");
      ub_[j] = v;
      // Convention (CPLEX, HiGHS, Gurobi): a negative upper bound on a column whose lower
      // bound was never set makes the lower bound -infinity instead of leaving [0, v] empty.
      if (v < 0.0 && !lb_set_[j]) lb_[j] = -kInf;
    };
    auto lower = [&] {
      if (v == kInf) fail("expected a lower bound below +infinity, got +infinity");
      lb_[j] = v;
      lb_set_[j] = 1;
    };
    if (type == "UP") {
      upper();
    } else if (type == "LO") {
      lower();
    } else if (type == "FX") {
      if (!std::isfinite(v)) fail("expected a finite FX value, got an infinite one");
      lb_[j] = ub_[j] = v;
      lb_set_[j] = 1;
    } else if (type == "FR") {
      lb_[j] = -kInf;
      ub_[j] = kInf;
      lb_set_[j] = 1;
    } else if (type == "MI") {
      lb_[j] = -kInf;
      lb_set_[j] = 1;
    } else if (type == "PL") {
      ub_[j] = kInf;
    } else if (type == "BV") {
      integer_[j] = 1;
      lb_[j] = 0.0;
      ub_[j] = 1.0;
      lb_set_[j] = 1;
    } else if (type == "LI") {
      integer_[j] = 1;
      lower();
    } else if (type == "UI") {
      integer_[j] = 1;
      upper();
    }
  }

  void quad_line(std::string_view line) {
    two_ways(
        line,
        [&](bool fixed, const std::array<std::string_view, 6>& f) -> std::optional<std::string> {
          std::string_view c1;
          std::string_view c2;
          std::string_view val;
          if (fixed) {
            if (!f[0].empty() || !f[4].empty() || !f[5].empty()) {
              return "expected COLUMN COLUMN VALUE, got " + quote(text::trim(line));
            }
            c1 = f[1], c2 = f[2], val = f[3];
          } else {
            if (tok_.size() != 3)
              return "expected COLUMN COLUMN VALUE, got " + quote(text::trim(line));
            c1 = tok_[0], c2 = tok_[1], val = tok_[2];
          }
          const int i = find_col(c1);
          if (i < 0) return "unknown column " + quote(c1) + " in the quadratic objective";
          const int j = find_col(c2);
          if (j < 0) return "unknown column " + quote(c2) + " in the quadratic objective";
          const auto v = parse_finite(val);
          if (!v) return "expected a finite number, got " + quote(val);
          quad_.push_back({i, j, *v, cursor_.line_number()});
          return std::nullopt;
        });
  }

  // ---------------------------------------------------------------- assembly
  /// Throws on a repeated (i, j) among `entries` (sorted in place by (i, j, line)).
  void check_duplicates(std::vector<Entry>& entries, const char* what) const {
    detail::check_duplicate_entries(entries, what, source_);
  }

  Problem build() {
    const int n = static_cast<int>(col_names_.size());
    if (n == 0) throw ParseError(source_, end_line_, "empty problem: no columns");
    Problem p;
    p.name = name_.empty() ? problem_stem(source_) : name_;
    p.var_names = col_names_;
    p.q = Eigen::VectorXd::Zero(n);
    p.lb = Eigen::Map<const Eigen::VectorXd>(lb_.data(), n);
    p.ub = Eigen::Map<const Eigen::VectorXd>(ub_.data(), n);
    for (int j = 0; j < n; ++j) {
      if (integer_[static_cast<std::size_t>(j)]) p.integer_vars.push_back(j);
    }
    if (objective_row_ >= 0) {
      const Row& obj = rows_[static_cast<std::size_t>(objective_row_)];
      p.r = obj.has_rhs ? -obj.rhs : 0.0;  // the objective row's RHS is minus the constant
    }

    // Row map: equality rows first (one zero cone), then the inequality sides (one nonnegative
    // cone), upper side before lower side within a row.
    const std::size_t nrows = rows_.size();
    std::vector<int> eq_index(nrows, -1), up_index(nrows, -1), lo_index(nrows, -1);
    std::vector<double> up_value(nrows, 0.0), lo_value(nrows, 0.0);
    int m_eq = 0;
    for (std::size_t i = 0; i < nrows; ++i) {
      const Row& r = rows_[i];
      if (r.type == 'E' && !(r.has_range && r.range != 0.0)) eq_index[i] = m_eq++;
    }
    int m = m_eq;
    for (std::size_t i = 0; i < nrows; ++i) {
      const Row& r = rows_[i];
      const double R = std::abs(r.range);
      bool has_up = false;
      bool has_lo = false;
      if (r.type == 'E' && eq_index[i] < 0) {  // E with a nonzero range: sign of R picks the side
        has_up = has_lo = true;
        up_value[i] = r.range > 0 ? r.rhs + R : r.rhs;
        lo_value[i] = r.range > 0 ? r.rhs : r.rhs - R;
      } else if (r.type == 'L') {
        has_up = true;
        up_value[i] = r.rhs;
        has_lo = r.has_range;
        lo_value[i] = r.rhs - R;
      } else if (r.type == 'G') {
        has_lo = true;
        lo_value[i] = r.rhs;
        has_up = r.has_range;
        up_value[i] = r.rhs + R;
      }
      if (has_up) up_index[i] = m++;
      if (has_lo) lo_index[i] = m++;
    }
    p.b.resize(m);
    p.row_names.resize(static_cast<std::size_t>(m));
    for (std::size_t i = 0; i < nrows; ++i) {
      const Row& r = rows_[i];
      const bool two = up_index[i] >= 0 && lo_index[i] >= 0;
      if (eq_index[i] >= 0) {
        p.b[eq_index[i]] = r.rhs;
        p.row_names[static_cast<std::size_t>(eq_index[i])] = r.name;
      }
      if (up_index[i] >= 0) {
        p.b[up_index[i]] = up_value[i];
        p.row_names[static_cast<std::size_t>(up_index[i])] = two ? r.name + ":upper" : r.name;
      }
      if (lo_index[i] >= 0) {
        p.b[lo_index[i]] = -lo_value[i];
        p.row_names[static_cast<std::size_t>(lo_index[i])] = two ? r.name + ":lower" : r.name;
      }
    }
    if (m_eq > 0) p.cones.push_back({ConeType::zero, m_eq});
    if (m > m_eq) p.cones.push_back({ConeType::nonnegative, m - m_eq});

    check_duplicates(entries_, "COLUMNS");
    std::vector<Triplet> triplets;
    triplets.reserve(entries_.size() + entries_.size() / 4);
    for (const Entry& e : entries_) {
      const auto i = static_cast<std::size_t>(e.i);
      if (e.i == objective_row_) {
        p.q[e.j] = e.value;
        continue;
      }
      if (e.value == 0.0) continue;
      if (eq_index[i] >= 0) triplets.emplace_back(eq_index[i], e.j, e.value);
      if (up_index[i] >= 0) triplets.emplace_back(up_index[i], e.j, e.value);
      if (lo_index[i] >= 0) triplets.emplace_back(lo_index[i], e.j, -e.value);
    }
    p.A.resize(m, n);
    p.A.setFromTriplets(triplets.begin(), triplets.end());

    triplets.clear();
    if (quad_full_) {
      // QMATRIX lists Q entry by entry; ½xᵀQx = ½xᵀ((Q + Qᵀ)/2)x, so each entry contributes half
      // to (i, j) and half to (j, i): an exactly symmetric listing reproduces Q.
      check_duplicates(quad_, "QMATRIX");
      for (const Entry& e : quad_) {
        if (e.value == 0.0) continue;
        triplets.emplace_back(e.i, e.j, 0.5 * e.value);
        triplets.emplace_back(e.j, e.i, 0.5 * e.value);
      }
    } else {
      // QUADOBJ lists the lower triangle; an entry given in the upper triangle is taken as its
      // mirror, and a pair given twice (in either orientation) is an error.
      for (Entry& e : quad_) {
        if (e.i < e.j) std::swap(e.i, e.j);
      }
      check_duplicates(quad_, "QUADOBJ (an off-diagonal pair listed twice?)");
      for (const Entry& e : quad_) {
        if (e.value == 0.0) continue;
        triplets.emplace_back(e.i, e.j, e.value);
        if (e.i != e.j) triplets.emplace_back(e.j, e.i, e.value);
      }
    }
    p.P.resize(n, n);
    p.P.setFromTriplets(triplets.begin(), triplets.end());

    if (maximize_) {
      p.P = -p.P;
      p.q = -p.q;
      p.r = -p.r;
    }
    return p;
  }

  std::string source_;
  text::LineCursor cursor_;
  std::vector<std::string_view> tok_;
  Section section_ = Section::none;
  bool prefer_fixed_ = false;
  int end_line_ = 0;

  bool seen_name_ = false, seen_rows_ = false, seen_columns_ = false, seen_rhs_ = false,
       seen_ranges_ = false, seen_bounds_ = false, seen_quad_ = false, seen_objsense_ = false,
       seen_objname_ = false;
  bool quad_full_ = false;
  bool maximize_ = false;
  bool in_integer_block_ = false;

  std::string name_;
  std::string objective_name_;
  int objective_row_ = -1;
  std::vector<Row> rows_;
  NameMap row_index_;
  std::vector<std::string> col_names_;
  NameMap col_index_;
  int last_col_ = -1;
  std::string last_col_name_;
  std::vector<double> lb_, ub_;
  std::vector<char> lb_set_, integer_;
  std::vector<Entry> entries_;
  std::vector<Entry> quad_;
  std::string rhs_set_, range_set_, bound_set_;
};

}  // namespace

Problem parse_qps(std::string_view text, const std::string& source_name) {
  return QpsParser(text, source_name).parse();
}

Problem read_qps(const std::string& path) { return parse_qps(read_text_file(path), path); }

}  // namespace fmpc::miqp
