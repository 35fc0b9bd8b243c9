#include "fmpc/miqp/cbf_reader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include "reader_entries.hpp"

// CBF (Conic Benchmark Format) as specified by H. A. Friberg, "CBLIB 2014: a benchmark library
// for conic mixed-integer and continuous optimization", Math. Prog. Comp. 8 (2016), and the
// format pages of cblib.zib.de (versions 1-3): keyword blocks, each keyword on its own line
// followed by a header line and the announced number of entry lines; '#' starts a comment line.

namespace fmpc::miqp {
namespace {

using text::parse_finite;
using text::parse_integer;
using text::quote;

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Largest dimension or entry count accepted (keeps a tiny malicious header from asking for
/// gigabytes; CBLIB's largest instances are far below).
constexpr std::int64_t kMaxCount = 10'000'000;

enum class CbfCone { free, nonneg, nonpos, zero, soc, rsoc };

struct ConeBlock {
  CbfCone type = CbfCone::free;
  int dim = 0;
};

// An OBJACOORD, ACOORD or BCOORD entry with its line.
using Coord = detail::Entry;

class CbfParser {
 public:
  CbfParser(std::string_view text, const std::string& source) : source_(source), cursor_(text) {}

  Problem parse() {
    std::string_view line;
    while (next_content(line)) {
      if (tok_.size() != 1) fail("expected a keyword on its own line, got " + quote(line));
      keyword(tok_[0]);
    }
    if (!seen_ver_) fail_end("empty file: expected VER");
    if (!seen_var_) fail_end("missing VAR section");
    return build();
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw ParseError(source_, cursor_.line_number(), message);
  }
  [[noreturn]] void fail_end(const std::string& message) const {
    throw ParseError(source_, cursor_.end_line(), message);
  }

  /// Next line that is not blank and not a comment, split into tok_.
  bool next_content(std::string_view& line) {
    while (cursor_.next(line)) {
      text::split_blanks(line, tok_);
      if (tok_.empty() || tok_[0].front() == '#') continue;
      return true;
    }
    return false;
  }

  /// Reads the next content line of a block, which must hold `count` tokens.
  void expect_line(const char* what, std::size_t count) {
    std::string_view line;
    if (!next_content(line)) fail_end(std::string("unexpected end of file: expected ") + what);
    if (tok_.size() != count) {
      fail(std::string("expected ") + what + " (" + std::to_string(count) +
           (count == 1 ? " field" : " fields") + "), got " + quote(text::trim(line)));
    }
  }

  std::int64_t integer(std::string_view token, std::int64_t lo, std::int64_t hi,
                       const char* what) const {
    const auto v = parse_integer(token, lo, hi);
    if (!v) {
      fail(std::string("expected ") + what + " (an integer in [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]), got " + quote(token));
    }
    return *v;
  }

  double number(std::string_view token) const {
    const auto v = parse_finite(token);
    if (!v) fail("expected a finite number, got " + quote(token));
    return *v;
  }

  void once(bool& seen, std::string_view key) const {
    if (seen) fail("duplicate section " + std::string(key));
    seen = true;
  }

  void keyword(std::string_view key) {
    if (!seen_ver_ && key != "VER") fail("expected VER as the first keyword, got " + quote(key));
    if (key == "VER") {
      once(seen_ver_, key);
      expect_line("the format version", 1);
      const auto v = parse_integer(tok_[0], 0, std::numeric_limits<int>::max());
      if (!v || *v < 1 || *v > 3) {
        fail("unsupported CBF version " + quote(tok_[0]) + " (expected 1, 2 or 3)");
      }
    } else if (key == "OBJSENSE") {
      once(seen_objsense_, key);
      expect_line("MIN or MAX", 1);
      if (tok_[0] == "MAX") {
        maximize_ = true;
      } else if (tok_[0] != "MIN") {
        fail("expected MIN or MAX, got " + quote(tok_[0]));
      }
    } else if (key == "VAR") {
      once(seen_var_, key);
      num_vars_ = cones(var_cones_, "VAR", true);
    } else if (key == "CON") {
      once(seen_con_, key);
      num_cons_ = cones(con_cones_, "CON", false);
    } else if (key == "INT") {
      once(seen_int_, key);
      need(seen_var_, "INT", "VAR");
      expect_line("the number of integer variables", 1);
      const auto count = integer(tok_[0], 0, num_vars_, "the number of integer variables");
      std::vector<char> marked(static_cast<std::size_t>(num_vars_), 0);
      for (std::int64_t k = 0; k < count; ++k) {
        expect_line("an integer variable index", 1);
        const auto j = integer(tok_[0], 0, num_vars_ - 1, "a variable index");
        if (marked[static_cast<std::size_t>(j)])
          fail("duplicate integer variable " + quote(tok_[0]));
        marked[static_cast<std::size_t>(j)] = 1;
        integer_vars_.push_back(static_cast<int>(j));
      }
    } else if (key == "OBJACOORD") {
      once(seen_objacoord_, key);
      need(seen_var_, "OBJACOORD", "VAR");
      expect_line("the number of OBJACOORD entries", 1);
      const auto count = integer(tok_[0], 0, num_vars_, "the number of OBJACOORD entries");
      for (std::int64_t k = 0; k < count; ++k) {
        expect_line("an OBJACOORD entry 'j value'", 2);
        const auto j = integer(tok_[0], 0, num_vars_ - 1, "a variable index");
        obj_.push_back({0, static_cast<int>(j), number(tok_[1]), cursor_.line_number()});
      }
    } else if (key == "OBJBCOORD") {
      once(seen_objbcoord_, key);
      expect_line("the objective constant", 1);
      obj_constant_ = number(tok_[0]);
    } else if (key == "ACOORD") {
      once(seen_acoord_, key);
      need(seen_var_, "ACOORD", "VAR");
      need(seen_con_, "ACOORD", "CON");
      expect_line("the number of ACOORD entries", 1);
      const auto count = integer(tok_[0], 0, kMaxCount * 10, "the number of ACOORD entries");
      for (std::int64_t k = 0; k < count; ++k) {
        expect_line("an ACOORD entry 'i j value'", 3);
        const auto i = integer(tok_[0], 0, num_cons_ - 1, "a constraint index");
        const auto j = integer(tok_[1], 0, num_vars_ - 1, "a variable index");
        a_.push_back(
            {static_cast<int>(i), static_cast<int>(j), number(tok_[2]), cursor_.line_number()});
      }
    } else if (key == "BCOORD") {
      once(seen_bcoord_, key);
      need(seen_con_, "BCOORD", "CON");
      expect_line("the number of BCOORD entries", 1);
      const auto count = integer(tok_[0], 0, num_cons_, "the number of BCOORD entries");
      for (std::int64_t k = 0; k < count; ++k) {
        expect_line("a BCOORD entry 'i value'", 2);
        const auto i = integer(tok_[0], 0, num_cons_ - 1, "a constraint index");
        b_.push_back({static_cast<int>(i), 0, number(tok_[1]), cursor_.line_number()});
      }
    } else if (key == "PSDVAR" || key == "PSDCON" || key == "OBJFCOORD" || key == "FCOORD" ||
               key == "HCOORD" || key == "DCOORD") {
      fail("unsupported CBF section " + std::string(key) +
           " (semidefinite parts are not supported by the convex core)");
    } else if (key == "POWCONES" || key == "POW*CONES") {
      fail("unsupported CBF section " + std::string(key) + " (power cones are not supported)");
    } else if (key == "CHANGE") {
      fail("unsupported CBF section CHANGE (instance sequences are not supported)");
    } else {
      fail("unknown CBF keyword " + quote(key));
    }
  }

  void need(bool seen, const char* key, const char* before) const {
    if (!seen) fail(std::string(key) + " must come after " + before);
  }

  /// VAR / CON block: "count k" then k lines "CONE dim" whose dims add up to count.
  int cones(std::vector<ConeBlock>& out, const char* key, bool is_var) {
    const std::string what = std::string("'") + (is_var ? "n" : "m") + " k' after " + key;
    expect_line(what.c_str(), 2);
    const auto total = integer(tok_[0], 0, kMaxCount, "a dimension");
    const auto k = integer(tok_[1], 0, total, "a number of cones");
    std::int64_t sum = 0;
    for (std::int64_t c = 0; c < k; ++c) {
      expect_line("a cone 'NAME dim'", 2);
      const std::string_view name = tok_[0];
      ConeBlock blk;
      if (name == "F") {
        blk.type = CbfCone::free;
      } else if (name == "L+") {
        blk.type = CbfCone::nonneg;
      } else if (name == "L-") {
        blk.type = CbfCone::nonpos;
      } else if (name == "L=") {
        blk.type = CbfCone::zero;
      } else if (name == "Q") {
        blk.type = CbfCone::soc;
      } else if (name == "QR") {
        blk.type = CbfCone::rsoc;
      } else if (name == "EXP" || name == "EXP*" || name.find("POW") != std::string_view::npos) {
        fail("unsupported cone " + quote(name) +
             " (exponential and power cones are not supported)");
      } else if (name == "SVECPSD") {
        fail("unsupported cone SVECPSD (semidefinite cones are not supported)");
      } else {
        fail("unknown cone " + quote(name) + " (expected F, L+, L-, L=, Q or QR)");
      }
      blk.dim = static_cast<int>(integer(tok_[1], 1, total - sum, "a cone dimension"));
      if (blk.type == CbfCone::rsoc && blk.dim < 2) {
        fail("expected a QR cone of dimension >= 2, got " + std::to_string(blk.dim));
      }
      sum += blk.dim;
      out.push_back(blk);
    }
    if (sum != total) {
      fail(std::string("expected ") + key + " cone dimensions adding up to " +
           std::to_string(total) + ", got " + std::to_string(sum));
    }
    return static_cast<int>(total);
  }

  void check_duplicates(std::vector<Coord>& coords, const char* what) const {
    detail::check_duplicate_entries(coords, what, source_);
  }

  /// Appends the rows of one cone block on g = G x + h (rows g_start..g_start+dim-1 of G) to the
  /// transform T, so that s = T g; pushes the resulting cones.
  void emit_block(const ConeBlock& blk, int g_start, std::vector<Triplet>& t, int& rows,
                  std::vector<Cone>& cones) const {
    auto push = [&](ConeType type, int dim) {
      if (type != ConeType::second_order && !cones.empty() && cones.back().type == type) {
        cones.back().dim += dim;  // adjacent linear blocks of one kind merge
      } else {
        cones.push_back({type, dim});
      }
    };
    const int d = blk.dim;
    switch (blk.type) {
      case CbfCone::free:
        return;
      case CbfCone::nonneg:
      case CbfCone::zero:
      case CbfCone::nonpos: {
        const double sign = blk.type == CbfCone::nonpos ? -1.0 : 1.0;  // L-: s = -g ≥ 0
        for (int k = 0; k < d; ++k) t.emplace_back(rows + k, g_start + k, sign);
        rows += d;
        push(blk.type == CbfCone::zero ? ConeType::zero : ConeType::nonnegative, d);
        return;
      }
      case CbfCone::soc:
        for (int k = 0; k < d; ++k) t.emplace_back(rows + k, g_start + k, 1.0);
        rows += d;
        push(d == 1 ? ConeType::nonnegative : ConeType::second_order, d);  // Q^1 = {t ≥ 0}
        return;
      case CbfCone::rsoc: {
        if (d == 2) {  // 2 g1 g2 ≥ 0 with g1, g2 ≥ 0: just the orthant
          t.emplace_back(rows, g_start, 1.0);
          t.emplace_back(rows + 1, g_start + 1, 1.0);
          rows += 2;
          push(ConeType::nonnegative, 2);
          return;
        }
        // (t, t1) = ((g1 + g2)/√2, (g1 - g2)/√2): t² - t1² = 2 g1 g2 ≥ ‖g3..‖² and t ≥ |t1|
        // is g1, g2 ≥ 0, so the rotated cone is the standard one in these coordinates.
        const double h = 1.0 / std::sqrt(2.0);
        t.emplace_back(rows, g_start, h);
        t.emplace_back(rows, g_start + 1, h);
        t.emplace_back(rows + 1, g_start, h);
        t.emplace_back(rows + 1, g_start + 1, -h);
        for (int k = 2; k < d; ++k) t.emplace_back(rows + k, g_start + k, 1.0);
        rows += d;
        push(ConeType::second_order, d);
        return;
      }
    }
  }

  Problem build() {
    const int n = num_vars_;
    if (n == 0) fail_end("empty problem: no variables");
    check_duplicates(obj_, "OBJACOORD");
    check_duplicates(a_, "ACOORD");
    check_duplicates(b_, "BCOORD");

    Problem p;
    p.name = problem_stem(source_);
    p.q = Eigen::VectorXd::Zero(n);
    for (const Coord& c : obj_) p.q[c.j] = c.value;
    p.r = obj_constant_;
    p.P.resize(n, n);
    std::sort(integer_vars_.begin(), integer_vars_.end());
    p.integer_vars = integer_vars_;

    // Variable cones: the linear ones are bounds, the quadratic ones become rows on g = x.
    Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -kInf);
    Eigen::VectorXd ub = Eigen::VectorXd::Constant(n, kInf);
    bool bounded = false;
    std::vector<Triplet> g;  // G = [A_cbf; rows selecting the variables in Q / QR cones]
    g.reserve(a_.size());
    for (const Coord& c : a_) {
      if (c.value != 0.0) g.emplace_back(c.i, c.j, c.value);
    }
    std::vector<std::pair<ConeBlock, int>> blocks;  // (cone, first row of G)
    int g_rows = 0;
    for (const ConeBlock& blk : con_cones_) {
      blocks.emplace_back(blk, g_rows);
      g_rows += blk.dim;
    }
    int var = 0;
    for (const ConeBlock& blk : var_cones_) {
      for (int k = var; k < var + blk.dim; ++k) {
        if (blk.type == CbfCone::nonneg || blk.type == CbfCone::zero) lb[k] = 0.0, bounded = true;
        if (blk.type == CbfCone::nonpos || blk.type == CbfCone::zero) ub[k] = 0.0, bounded = true;
      }
      if (blk.type == CbfCone::soc || blk.type == CbfCone::rsoc) {
        blocks.emplace_back(blk, g_rows);
        for (int k = 0; k < blk.dim; ++k) g.emplace_back(g_rows + k, var + k, 1.0);
        g_rows += blk.dim;
      }
      var += blk.dim;
    }
    if (bounded) {
      p.lb = lb;
      p.ub = ub;
    }
    Eigen::VectorXd h = Eigen::VectorXd::Zero(g_rows);
    for (const Coord& c : b_) h[c.i] = c.value;

    std::vector<Triplet> t;
    int rows = 0;
    for (const auto& [blk, start] : blocks) emit_block(blk, start, t, rows, p.cones);
    SparseMatrix G(g_rows, n);
    G.setFromTriplets(g.begin(), g.end());
    SparseMatrix T(rows, g_rows);
    T.setFromTriplets(t.begin(), t.end());
    // s = T g = T (G x + h) ∈ K  <=>  A x + s = b with A = -T G, b = T h.
    p.A = -(T * G);
    p.A.prune(0.0);
    p.b = T * h;

    if (maximize_) {
      p.q = -p.q;
      p.r = -p.r;
    }
    return p;
  }

  std::string source_;
  text::LineCursor cursor_;
  std::vector<std::string_view> tok_;

  bool seen_ver_ = false, seen_objsense_ = false, seen_var_ = false, seen_con_ = false,
       seen_int_ = false, seen_objacoord_ = false, seen_objbcoord_ = false, seen_acoord_ = false,
       seen_bcoord_ = false;
  bool maximize_ = false;
  int num_vars_ = 0;
  int num_cons_ = 0;
  std::vector<ConeBlock> var_cones_, con_cones_;
  std::vector<int> integer_vars_;
  std::vector<Coord> obj_, a_, b_;
  double obj_constant_ = 0.0;
};

}  // namespace

Problem parse_cbf(std::string_view text, const std::string& source_name) {
  return CbfParser(text, source_name).parse();
}

Problem read_cbf(const std::string& path) { return parse_cbf(read_text_file(path), path); }

}  // namespace fmpc::miqp
