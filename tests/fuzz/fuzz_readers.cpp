// libFuzzer target for the problem-file readers: the same bytes go to the QPS/MPS reader and to
// the CBF reader. A ParseError (or any std::invalid_argument from the readers) is the expected
// outcome for malformed input; anything else (a crash, a sanitizer report, another exception,
// a Problem with inconsistent sizes) is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "fmpc/miqp/cbf_reader.hpp"
#include "fmpc/miqp/qps_reader.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace {

/// Sizes of a successfully read Problem must agree with each other.
void check_shape(const fmpc::miqp::Problem& p) {
  const int n = p.num_vars();
  const int m = p.num_rows();
  long dims = 0;
  for (const fmpc::miqp::Cone& c : p.cones) dims += c.dim;
  const bool ok = n > 0 && p.P.rows() == n && p.P.cols() == n && p.A.rows() == m &&
                  p.A.cols() == n && dims == m && (p.lb.size() == 0 || p.lb.size() == n) &&
                  p.lb.size() == p.ub.size();
  if (!ok) std::abort();
  for (int j : p.integer_vars) {
    if (j < 0 || j >= n) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    check_shape(fmpc::miqp::parse_qps(text, "fuzz.qps"));
  } catch (const fmpc::miqp::ParseError&) {
  }
  try {
    check_shape(fmpc::miqp::parse_cbf(text, "fuzz.cbf"));
  } catch (const fmpc::miqp::ParseError&) {
  }
  return 0;
}
