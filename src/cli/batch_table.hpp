#pragma once
// The run table of `screwflow batch`: CSV (a header of dotted case keys, one row per run) or JSON
// Lines (one object of overrides per line), turned into one list of "key=value" overrides per row.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "screwflow/case/case.hpp"

namespace screwflow::cli {

struct BatchRow {
  std::size_t line = 0;           // line of the table the row came from (1-based), for messages
  std::vector<std::string> sets;  // "key=value" in the --set syntax (TOML value, bare word)
  nlohmann::json overrides;       // the same as given: {"key": value}, echoed in the output
  std::string error;              // non-empty: the row itself is malformed (reported in its line)
};

// CSV: RFC 4180 quoting ("a,b" and "" inside quotes); an empty cell leaves that key at the case's
// value; a row with more cells than the header is malformed. JSON Lines: blank lines are skipped,
// strings become TOML strings, numbers and booleans their literal, anything else makes the row
// malformed. The format is chosen by the first non-blank character ('{' = JSON Lines).
// Throws UsageError for a table that cannot be read at all (no header, a bad header key).
std::vector<BatchRow> parse_batch_table(const std::string& text, const std::string& source);

// JSON text nested deeper than this (objects and arrays) is refused before it is parsed: a row is
// a flat object whose values are at most arrays of arrays (dem.size_distribution), and the parser
// and the destructor of the parsed value recurse once a level, so 100000 levels overflow the stack.
inline constexpr int kMaxJsonDepth = 32;
// True if text (one JSON value) nests objects and arrays deeper than max_depth, strings skipped.
bool json_nested_deeper_than(const std::string& text, int max_depth);

// What each row runs: `solve` (the solve --json object) or `convey` (the convey --json object).
enum class BatchCommand { solve, convey };
const char* to_string(BatchCommand c);
BatchCommand parse_batch_command(const std::string& s);  // throws UsageError

// The base case of a batch, read once: its text, its source name (the path, or "<stdin>") and the
// overrides that apply to every row (--set), before the row's own.
struct BatchCase {
  std::string text;
  std::string source;
  std::vector<std::string> sets;
};
BatchCase read_batch_case(const std::string& path, const std::vector<std::string>& sets);

// The output object of one row: the solve --json (or convey --json) object of the case with the
// row's overrides, plus "index" and "overrides"; a row that is bad input gives {"status": "bad
// input", "message"}, a computation that throws {"status": "failed", "message"} (each with
// schema_version, screwflow_version, index and overrides). solver.seconds is left out unless
// timings, so that a batch's output is reproducible byte for byte. solved: the row's result is
// usable (converged or another usable status). Never throws for a row's own problem.
nlohmann::json batch_row_json(const BatchCase& base, std::size_t index, const BatchRow& row,
                              BatchCommand command, bool timings, bool& solved);

}  // namespace screwflow::cli
