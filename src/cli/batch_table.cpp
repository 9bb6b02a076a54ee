#include "batch_table.hpp"

#include <algorithm>
#include <cctype>

#include <fmt/format.h>

#include "common.hpp"
#include "convey_json.hpp"
#include "result_json.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/model/solve.hpp"
#include "screwflow/transport/transport.hpp"

namespace screwflow::cli {

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// Splits the text into lines (LF or CRLF), keeping 1-based line numbers.
std::vector<std::pair<std::size_t, std::string>> lines_of(const std::string& text) {
  std::vector<std::pair<std::size_t, std::string>> out;
  std::size_t start = 0, number = 1;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out.emplace_back(number++, std::move(line));
    start = end + 1;
  }
  return out;
}

// One CSV record; false if a quoted field is not closed.
bool split_csv(const std::string& line, std::vector<std::string>& cells) {
  cells.clear();
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        cell += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      cells.push_back(trim(cell));
      cell.clear();
    } else {
      cell += ch;
    }
  }
  cells.push_back(trim(cell));
  return !quoted;
}

void check_key(const std::string& key, const std::string& where) {
  bool ok = !key.empty() && key.front() != '.' && key.back() != '.';
  for (char ch : key)
    ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.');
  if (!ok)
    throw UsageError(
        fmt::format("{}: column '{}' is not a dotted case key such as "
                    "friction.shaft (letters, digits, '_' and '.')",
                    where, key));
}

// The header's keys, each once.
void check_header(const std::vector<std::string>& header, const std::string& where) {
  for (std::size_t k = 0; k < header.size(); ++k) {
    check_key(header[k], where);
    for (std::size_t q = 0; q < k; ++q)
      if (header[q] == header[k])
        throw UsageError(
            fmt::format("{}: column '{}' appears twice in the header (columns {} and {})", where,
                        header[k], q + 1, k + 1));
  }
}

std::vector<BatchRow> parse_csv(const std::vector<std::pair<std::size_t, std::string>>& lines,
                                const std::string& source) {
  std::vector<BatchRow> rows;
  std::vector<std::string> header, cells;
  bool have_header = false;
  for (const auto& [number, line] : lines) {
    if (trim(line).empty()) continue;
    const std::string where = fmt::format("{}:{}", source, number);
    if (!have_header) {
      if (!split_csv(line, header)) throw UsageError(where + ": unclosed quote in the header");
      check_header(header, where);
      have_header = true;
      continue;
    }
    BatchRow row;
    row.line = number;
    row.overrides = nlohmann::json::object();
    if (!split_csv(line, cells)) {
      row.error = where + ": unclosed quote";
    } else if (cells.size() > header.size()) {
      row.error = fmt::format("{}: {} cells for {} columns", where, cells.size(), header.size());
    } else {
      for (std::size_t k = 0; k < cells.size(); ++k) {
        if (cells[k].empty()) continue;
        row.sets.push_back(header[k] + "=" + cells[k]);
        row.overrides[header[k]] = cells[k];
      }
    }
    rows.push_back(std::move(row));
  }
  if (!have_header) throw UsageError(source + ": the table has no header row");
  return rows;
}

// A JSON value in the --set syntax (TOML): strings quoted, numbers and booleans literal.
bool toml_literal(const nlohmann::json& v, std::string& out) {
  if (v.is_string()) {
    out = nlohmann::json(v.get<std::string>()).dump();  // a JSON string is a TOML basic string
    return true;
  }
  if (v.is_boolean() || v.is_number_integer() || v.is_number_unsigned()) {
    out = v.dump();
    return true;
  }
  if (v.is_number_float()) {
    out = fmt::format("{}", v.get<double>());
    return true;
  }
  return false;
}

std::vector<BatchRow> parse_jsonl(const std::vector<std::pair<std::size_t, std::string>>& lines,
                                  const std::string& source) {
  std::vector<BatchRow> rows;
  for (const auto& [number, line] : lines) {
    if (trim(line).empty()) continue;
    const std::string where = fmt::format("{}:{}", source, number);
    BatchRow row;
    row.line = number;
    row.overrides = nlohmann::json::object();
    if (json_nested_deeper_than(line, kMaxJsonDepth)) {
      row.error = fmt::format("{}: nested deeper than {} levels (a row is one object of case keys)",
                              where, kMaxJsonDepth);
      rows.push_back(std::move(row));
      continue;
    }
    // The keys of the row's object, to refuse one given twice (the parser keeps the last).
    std::vector<std::string> keys;
    std::string twice;
    const nlohmann::json::parser_callback_t each = [&](int depth, nlohmann::json::parse_event_t ev,
                                                       nlohmann::json& parsed) {
      if (ev == nlohmann::json::parse_event_t::key && depth == 1 && parsed.is_string()) {
        const std::string k = parsed.get<std::string>();
        if (twice.empty() && std::find(keys.begin(), keys.end(), k) != keys.end()) twice = k;
        keys.push_back(k);
      }
      return true;
    };
    const nlohmann::json j = nlohmann::json::parse(line, each, /*allow_exceptions=*/false);
    if (!j.is_object()) {
      row.error = where + ": not a JSON object of case keys";
    } else if (!twice.empty()) {
      row.error = fmt::format("{}: key '{}' appears twice", where, twice);
    } else {
      row.overrides = j;
      for (auto it = j.begin(); it != j.end() && row.error.empty(); ++it) {
        std::string literal;
        try {
          check_key(it.key(), where);
        } catch (const UsageError& e) {
          row.error = e.what();
          break;
        }
        if (!toml_literal(it.value(), literal))
          row.error = fmt::format("{}: '{}' must be a string, number or boolean", where, it.key());
        else
          row.sets.push_back(it.key() + "=" + literal);
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

bool json_nested_deeper_than(const std::string& text, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (in_string) {
      if (ch == '\\')
        ++i;
      else if (ch == '"')
        in_string = false;
    } else if (ch == '"') {
      in_string = true;
    } else if (ch == '{' || ch == '[') {
      if (++depth > max_depth) return true;
    } else if (ch == '}' || ch == ']') {
      --depth;
    }
  }
  return false;
}

std::vector<BatchRow> parse_batch_table(const std::string& table, const std::string& source) {
  // A UTF-8 byte order mark (spreadsheets write one) is not part of the first key.
  const std::string text = table.rfind("\xEF\xBB\xBF", 0) == 0 ? table.substr(3) : table;
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw UsageError(fmt::format("{}:{}: holds a NUL byte (a table is text)", source,
                                 1 + std::count(text.begin(), text.begin() + nul, '\n')));
  const auto lines = lines_of(text);
  for (const auto& [number, line] : lines) {
    const std::string t = trim(line);
    if (t.empty()) continue;
    return t.front() == '{' ? parse_jsonl(lines, source) : parse_csv(lines, source);
  }
  throw UsageError(source + ": the table is empty");
}

const char* to_string(BatchCommand c) {
  return c == BatchCommand::convey ? "convey" : "solve";
}

BatchCommand parse_batch_command(const std::string& s) {
  if (s == "solve") return BatchCommand::solve;
  if (s == "convey") return BatchCommand::convey;
  throw UsageError("--command = '" + s + "': must be solve or convey");
}

BatchCase read_batch_case(const std::string& path, const std::vector<std::string>& sets) {
  BatchCase b;
  b.text = read_input_file(path, kMaxCaseFileBytes, "case file");
  b.source = path == "-" ? std::string(kStdinSource) : path;
  b.sets = sets;
  (void)parse_case(b.text, b.source, b.sets);  // a bad case or --set is bad input before any row
  return b;
}

nlohmann::json batch_row_json(const BatchCase& base, std::size_t index, const BatchRow& row,
                              BatchCommand command, bool timings, bool& solved) {
  nlohmann::json j;
  solved = false;
  try {
    if (!row.error.empty()) throw UsageError(row.error);
    std::vector<std::string> sets = base.sets;
    sets.insert(sets.end(), row.sets.begin(), row.sets.end());
    const CaseSpec c = parse_case(base.text, base.source, sets);
    if (command == BatchCommand::convey) {
      const ConveyResult r = convey(c);
      j = convey_json(c, r);
      solved = r.usable();
    } else {
      const SolveResult r = solve(c);
      j = result_json(c, r);
      solved = r.usable();
    }
    require_finite(j);
    if (!timings) j["solver"].erase("seconds");
  } catch (const InputError& e) {
    j = {{"status", "bad input"}, {"message", e.what()}};
    solved = false;
  } catch (const UsageError& e) {
    j = {{"status", "bad input"}, {"message", e.what()}};
    solved = false;
  } catch (const std::exception& e) {
    j = {{"status", "failed"}, {"message", e.what()}};
    solved = false;
  }
  add_version_keys(j);
  j["index"] = index;
  j["overrides"] = row.overrides;
  return j;
}

}  // namespace screwflow::cli
