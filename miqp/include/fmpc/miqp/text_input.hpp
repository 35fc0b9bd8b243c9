#pragma once
/// @file text_input.hpp
/// Shared plumbing of the problem-file readers (QPS/MPS, CBF): the ParseError they throw,
/// whole-file reading (plain or gzip through zlib), a line cursor that counts lines, whitespace
/// splitting and strict number parsing. See docs/miqp_readers.md.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp {

/// Malformed problem file. what() is "FILE:LINE: message"; line 0 means the file as a whole
/// (cannot be opened, gzip stream broken), and an error at the end of the input names the line
/// just after the last one.
class ParseError : public std::invalid_argument {
 public:
  ParseError(std::string file, int line, const std::string& message);
  /// File (or source name) the error was found in.
  const std::string& file() const { return file_; }
  /// 1-based line number, 0 for errors about the whole file.
  int line() const { return line_; }
  /// The message without the "FILE:LINE: " prefix.
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_;
  std::string message_;
};

/// Reads a whole file; a gzip stream (any file, whatever its name) is inflated with zlib
/// (gzopen/gzread read plain files transparently). Throws ParseError (line 0) when the file
/// cannot be opened or the gzip stream is corrupt or truncated.
std::string read_text_file(const std::string& path);

/// Reads a problem file, choosing the reader by extension (case-insensitive, after stripping a
/// final ".gz"): .qps, .mps, .sif -> read_qps; .cbf -> read_cbf. Throws ParseError (line 0) for
/// any other extension.
Problem read_problem(const std::string& path);

/// File name without directories and without the extensions ".gz" and then one more (".qps"...).
std::string problem_stem(std::string_view path);

namespace text {

/// Iterates over the lines of a text buffer (LF or CRLF), counting them from 1.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {}
  /// Next line without its terminator; false at the end of the input.
  bool next(std::string_view& line);
  /// Number of the line last returned by next() (0 before the first call).
  int line_number() const { return line_; }
  /// Line number to report for "unexpected end of input": the line after the last one.
  int end_line() const { return line_ + 1; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

/// Splits at blanks (space, tab, and the other ASCII white space); appends the tokens to `out`
/// after clearing it.
void split_blanks(std::string_view line, std::vector<std::string_view>& out);

/// Removes leading and trailing ASCII white space.
std::string_view trim(std::string_view s);

/// Strict decimal floating-point number: the whole token must be a number (an optional leading
/// '+' or '-'); "nan", "inf" and out-of-range values are refused (std::nullopt).
std::optional<double> parse_finite(std::string_view token);

/// Like parse_finite but also accepts "inf", "infinity" (any case, with sign), giving ±infinity.
std::optional<double> parse_extended(std::string_view token);

/// Strict decimal integer in [lo, hi] (whole token, optional sign).
std::optional<std::int64_t> parse_integer(std::string_view token, std::int64_t lo, std::int64_t hi);

/// Printable, length-limited copy of an input token for error messages (arbitrary bytes are
/// escaped as \xHH, long tokens are cut with "...").
std::string quote(std::string_view token);

}  // namespace text
}  // namespace fmpc::miqp
