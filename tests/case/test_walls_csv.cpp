// The one walls.csv reader (screwflow/case/walls_csv.hpp): the rows in file order, every rule an
// InputError naming the source, the column and line, and the rule.

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "scratch.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/case/walls_csv.hpp"

using namespace screwflow;

namespace {
const std::string kHead = std::string(kWallsCsvHeader) + "\n";

// "key | rule" of the InputError parse_walls_csv_rows throws for text, "" when it accepts it.
std::string rule_of(const std::string& text) {
  try {
    parse_walls_csv_rows(text, "w.csv");
  } catch (const InputError& e) {
    CHECK(e.file() == "w.csv");
    return e.key() + " | " + e.rule();
  }
  return "";
}
}  // namespace

TEST_CASE("walls.csv rows come back in file order with every column", "[case][walls_csv]") {
  const auto rows = parse_walls_csv_rows(
      kHead + "trailing,0.0125,1500.5,12.25,-300,42\r\n\nbarrel,0.038,0,0,0.5,0\n", "w.csv");
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].surface == "trailing");
  CHECK(rows[0].coordinate_m == 0.0125);
  CHECK(rows[0].pressure_pa == 1500.5);
  CHECK(rows[0].pressure_stderr_pa == 12.25);
  CHECK(rows[0].shear_pa == -300);  // shear has a sign
  CHECK(rows[0].samples == 42);
  CHECK(rows[0].line == 2);
  CHECK(rows[1].surface == "barrel");
  CHECK(rows[1].line == 4);  // the empty line 3 is skipped, not renumbered
  CHECK(parse_walls_csv_rows(kHead, "w.csv").empty());
}

TEST_CASE("every walls.csv rule is an InputError naming column, line and rule",
          "[case][walls_csv]") {
  CHECK_THAT(rule_of(""), Catch::Contains("header"));
  CHECK_THAT(rule_of("surface,coordinate_m,pressure_pa\n"), Catch::Contains("must be exactly"));
  CHECK(rule_of(kHead + "barrel,0.01,5,0,0\n") == "line 2 | must have 6 comma-separated fields");
  CHECK(rule_of(kHead + "barrel,0.01,5,0,0,1,\n") == "line 2 | must have 6 comma-separated fields");
  CHECK(rule_of(kHead + "wall,0.01,1,0,0,1\n") ==
        "surface (line 2) | must be one of barrel, shaft, leading, trailing");
  CHECK(rule_of(kHead + "barrel,0.01,5,0,0,1\nshaft,x,1,0,0,1\n") ==
        "coordinate_m (line 3) | must be a number");
  CHECK(rule_of(kHead + "barrel,0.01,5 Pa,0,0,1\n") == "pressure_pa (line 2) | must be a number");
  CHECK(rule_of(kHead + "barrel,nan,1,0,0,1\n") == "coordinate_m (line 2) | must be finite");
  CHECK(rule_of(kHead + "barrel,0.01,1,0,inf,1\n") == "shear_pa (line 2) | must be finite");
  CHECK(rule_of(kHead + "barrel,0.01,-5,0,0,1\n") ==
        "pressure_pa (line 2) | must be >= 0 (contacts only push)");
  CHECK(rule_of(kHead + "barrel,0.01,5,-1,0,1\n") == "pressure_stderr_pa (line 2) | must be >= 0");
  for (const char* n : {"1.5", "-1", "2e15"})
    CHECK(rule_of(kHead + "barrel,0.01,5,0,0," + n + "\n") ==
          "samples (line 2) | must be a whole number in [0, 1e15]");
  CHECK(rule_of(kHead + "barrel,0.01,5,0,0,1e15\n").empty());
}

TEST_CASE("read_walls_csv_rows reads a file and refuses a missing one", "[case][walls_csv]") {
  const auto dir = testing::scratch_dir("case_walls_csv");
  const std::string path = (dir / "walls.csv").string();
  std::ofstream(path) << kHead << "leading,0.005,7,0.5,1,3\n";
  const auto rows = read_walls_csv_rows(path);
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].surface == "leading");
  CHECK(rows[0].samples == 3);
  CHECK_THROWS_AS(read_walls_csv_rows((dir / "none.csv").string()), InputError);
  std::ofstream(path) << kHead << "leading,0.005,7,0.5,1\n";
  try {
    read_walls_csv_rows(path);
    FAIL("a short row was accepted");
  } catch (const InputError& e) {
    CHECK(e.file() == path);
  }
}

TEST_CASE("a subnormal walls.csv cell is a number, an overflowing one is not finite",
          "[case][walls_csv]") {
  // std::stod threw for 1e-310 and the cell was "must be a number".
  const auto rows = parse_walls_csv_rows(kHead + "barrel,0.01,1e-310,0,0,1\n", "w.csv");
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].pressure_pa > 0);
  CHECK(rows[0].pressure_pa < 1e-300);
  CHECK_THAT(rule_of(kHead + "barrel,0.01,1e999,0,0,1\n"), Catch::Contains("must be finite"));
}
