// The walls.csv reader (include/screwflow/case/walls_csv.hpp).

#include "screwflow/case/walls_csv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "screwflow/case/case_io.hpp"

namespace screwflow {

namespace {

// The comma-separated cells of a line; a trailing comma gives a last, empty cell.
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string at_line(const std::string& key, int line) {
  return key + " (line " + std::to_string(line) + ")";
}

double number(const std::string& cell, const std::string& source, const std::string& key,
              int line) {
  // strtod, not stod: stod throws for a subnormal number (1e-310), which is a number.
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  const std::size_t used = static_cast<std::size_t>(end - cell.c_str());
  if (used == 0 || used != cell.size())
    throw InputError(source, at_line(key, line), "\"" + cell + "\"", "must be a number");
  if (!std::isfinite(v)) throw InputError(source, at_line(key, line), cell, "must be finite");
  return v;
}

}  // namespace

std::vector<WallsCsvRow> parse_walls_csv_rows(const std::string& text, const std::string& source) {
  std::istringstream is(text);
  std::string line;
  if (!std::getline(is, line))
    throw InputError(source, "header", "(empty file)", std::string("must be ") + kWallsCsvHeader);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kWallsCsvHeader)
    throw InputError(source, "header", "\"" + line + "\"",
                     std::string("must be exactly ") + kWallsCsvHeader);
  std::vector<WallsCsvRow> rows;
  int lineno = 1;
  while (std::getline(is, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto c = split(line);
    if (c.size() != 6)
      throw InputError(source, "line " + std::to_string(lineno), "\"" + line + "\"",
                       "must have 6 comma-separated fields");
    WallsCsvRow r;
    r.line = lineno;
    r.surface = c[0];
    if (std::find(kWallsCsvSurfaces.begin(), kWallsCsvSurfaces.end(), r.surface) ==
        kWallsCsvSurfaces.end())
      throw InputError(source, at_line("surface", lineno), "\"" + r.surface + "\"",
                       "must be one of barrel, shaft, leading, trailing");
    r.coordinate_m = number(c[1], source, "coordinate_m", lineno);
    r.pressure_pa = number(c[2], source, "pressure_pa", lineno);
    r.pressure_stderr_pa = number(c[3], source, "pressure_stderr_pa", lineno);
    r.shear_pa = number(c[4], source, "shear_pa", lineno);
    const double n = number(c[5], source, "samples", lineno);
    if (r.pressure_pa < 0)
      throw InputError(source, at_line("pressure_pa", lineno), c[2],
                       "must be >= 0 (contacts only push)");
    if (r.pressure_stderr_pa < 0)
      throw InputError(source, at_line("pressure_stderr_pa", lineno), c[3], "must be >= 0");
    // 1e15 < 2^53: every whole number up to it is exact in a double and fits a long long.
    if (n < 0 || n > 1e15 || n != std::floor(n))
      throw InputError(source, at_line("samples", lineno), c[5],
                       "must be a whole number in [0, 1e15]");
    r.samples = static_cast<long long>(n);
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<WallsCsvRow> read_walls_csv_rows(const std::string& path, const std::string& what) {
  return parse_walls_csv_rows(read_input_file(path, kMaxDataFileBytes, what), path);
}

}  // namespace screwflow
