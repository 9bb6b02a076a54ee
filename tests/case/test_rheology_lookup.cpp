// The sheared model's rheology lookup (src/case/rheology.cpp): the wall-layer law's curves from
// [material] keys or from the rheology table entry of the [dem] particles, matched by each wall's
// contact friction, and the rules its inputs break.

#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>

#include <catch2/catch.hpp>

#include "case_text.hpp"
#include "scratch.hpp"
#include "screwflow/case/case_io.hpp"

using namespace screwflow;

using namespace screwflow::testing;

namespace {

// A campaign-like case (its [dem] particles are the rheology table's first entry) with the
// sheared kinematics; screw friction 0.3 on the flights, none on the shaft.
const char* kSheared = R"(
name = "t"
[geometry]
barrel_diameter = 0.016
shaft_diameter = 0.0055
pitch_ratio = 3
[material]
solid_fraction = 0.56
particle_density = 2500
[friction]
barrel = 0.5
shaft = 0.0
flight = 0.3
[operation]
speed_rad_s = 20
[model]
kinematics = "sheared"
[dem]
particle_diameter = 0.001
normal_stiffness_mg_over_d = 1e4
tangential_stiffness_ratio = 0.2857142857142857
tangential_damping_ratio = 0.5
particle_friction = 0.5
)";

// A rheology table with one particle set: the case's, with wall entries for 0.5 (a curve) and
// 0.3 (extra, the curve given as integers and floats).
const char* kTable = R"(
[[particles]]
name = "test-set"
[particles.key]
particle_diameter = 0.001
particle_density = 2500
particle_friction = 0.5
normal_stiffness_mg_over_d = 1.0e4
[particles.bulk]
mu_s = 0.36
mu_2 = 0.8
I_0 = 0.5
[[particles.wall]]
friction = 0.5
slip_limit = 0.2
lateral_ratio = [0.5, 1.0, 2.0]
lateral_slip_limit = [0.18, 0.2, 0.38]
[[particles.wall]]
friction = 0.3
slip_limit = 0.25
lateral_ratio = [1, 2]
lateral_slip_limit = [0.22, 0.3]
strain_rate = [-0.05, 0, 0.05]
strain_rate_slip_limit = [0.3, 0.25, 0.2]
)";

// SCREWFLOW_DATA_DIR set to a directory holding `table` as rheology.toml for the object's life.
struct TableDir {
  testing::TempDir dir{"rheology_lookup"};
  std::optional<std::string> saved;
  explicit TableDir(const std::string& table) {
    std::ofstream((dir.path / "rheology.toml").string()) << table;
    if (const char* old = std::getenv("SCREWFLOW_DATA_DIR")) saved = old;
    ::setenv("SCREWFLOW_DATA_DIR", dir.path.string().c_str(), 1);
  }
  ~TableDir() {
    if (saved)
      ::setenv("SCREWFLOW_DATA_DIR", saved->c_str(), 1);
    else
      ::unsetenv("SCREWFLOW_DATA_DIR");
  }
};

}  // namespace

TEST_CASE("TheWallLawIsOffByDefaultAndTheTablesCurvesAreNotRead", "[io][rheology]") {
  const TableDir t(kTable);
  const CaseSpec c = parse_case(kSheared, "x.toml");
  CHECK_FALSE(c.model.wall_layer_law);
  CHECK(c.model.rheology.mu_s == Approx(0.36));
  CHECK(c.model.rheology.barrel_layer.empty());
  CHECK(c.model.rheology.flight_layer.empty());
}

TEST_CASE("TheLayerLawTakesEachWallsCurveByItsContactFriction", "[io][rheology]") {
  const TableDir t(kTable);
  const CaseSpec c = parse_case(kSheared, "x.toml", {"model.wall_law=layer"});
  const BulkRheology& b = c.model.rheology;
  CHECK(c.model.wall_layer_law);
  CHECK(b.barrel_layer.ratio == std::vector<double>{0.5, 1.0, 2.0});
  CHECK(b.barrel_layer.slip_limit == std::vector<double>{0.18, 0.2, 0.38});
  CHECK(b.flight_layer.ratio == std::vector<double>{1.0, 2.0});
  CHECK(b.flight_layer.slip_limit == std::vector<double>{0.22, 0.3});
  CHECK(b.shaft_layer.empty());  // frictionless: no law
  CHECK(b.wall_source.find("test-set") != std::string::npos);
  CHECK(b.wall_source.find("contact friction: shaft") != std::string::npos);
  // A contact friction with no entry keeps Coulomb; so does an entry without the arrays.
  const CaseSpec d =
      parse_case(kSheared, "x.toml", {"model.wall_law=layer", "friction.flight=0.4"});
  CHECK(d.model.rheology.flight_layer.empty());
  CHECK(d.model.rheology.wall_source.find("contact friction: shaft, flight") != std::string::npos);
  const TableDir bare(replace_once(replace_once(kTable, "lateral_ratio = [1, 2]", ""),
                                   "lateral_slip_limit = [0.22, 0.3]", ""));
  const CaseSpec e = parse_case(kSheared, "x.toml", {"model.wall_law=layer"});
  CHECK(e.model.rheology.flight_layer.empty());
  CHECK_FALSE(e.model.rheology.barrel_layer.empty());
}

TEST_CASE("MaterialCurvesOverrideTheTableWallByWall", "[io][rheology]") {
  const TableDir t(kTable);
  const CaseSpec c = parse_case(
      kSheared, "x.toml",
      {"model.wall_law=layer", "material.wall_lateral_slip_limit=[[1.0, 0.2], [2.5, 0.4]]",
       "material.barrel_lateral_slip_limit=[[1, 0.3]]"});
  const BulkRheology& b = c.model.rheology;
  CHECK(b.barrel_layer.ratio == std::vector<double>{1.0});
  CHECK(b.barrel_layer.slip_limit == std::vector<double>{0.3});
  CHECK(b.flight_layer.ratio == std::vector<double>{1.0, 2.5});
  CHECK(b.flight_layer.slip_limit == std::vector<double>{0.2, 0.4});
  CHECK(b.wall_source.find("[material]") != std::string::npos);
  // Without [dem]: the [material] keys (and mu_s) are all it needs.
  const std::string no_dem = kSheared;
  const CaseSpec n = parse_case(no_dem.substr(0, no_dem.find("[dem]")), "x.toml",
                                {"material.mu_s=0.4", "model.wall_law=layer",
                                 "material.wall_lateral_slip_limit=[[1.0, 0.2], [2.5, 0.4]]"});
  CHECK(n.model.rheology.barrel_layer.slip_limit == std::vector<double>{0.2, 0.4});
}

TEST_CASE("BadWallLawInputNamesTheFileKeyValueAndRule", "[io][rheology]") {
  const TableDir t(kTable);
  const std::string layer = "model.wall_law=layer";
  {
    const auto e =
        error_of(kSheared, {layer, "material.wall_lateral_slip_limit=[[1, 0.2], [1, 0.3]]"});
    CHECK(e.key() == "material.wall_lateral_slip_limit");
    CHECK(e.rule().find("strictly increasing") != std::string::npos);
  }
  {
    const auto e = error_of(kSheared, {layer, "material.shaft_lateral_slip_limit=[[1, -0.2]]"});
    CHECK(e.key() == "material.shaft_lateral_slip_limit");
    CHECK(e.rule().find(">= 0") != std::string::npos);
  }
  {
    const auto e = error_of(kSheared, {layer, "material.flight_lateral_slip_limit=[]"});
    CHECK(e.key() == "material.flight_lateral_slip_limit");
  }
  {
    const auto e = error_of(kSheared, {"material.wall_lateral_slip_limit=[[1, 0.2]]"});
    CHECK(e.key() == "material.wall_lateral_slip_limit");
    CHECK(e.rule().find("model.wall_law") != std::string::npos);
  }
  {
    const auto e = error_of(kSheared, {"model.wall_law=coulomb"});
    CHECK(e.key() == "model.wall_law");
  }
  {
    // The rigid plug has no wall layer: the keys would be ignored, so they are refused.
    const auto e = error_of(kSheared, {"model.kinematics=rigid-plug", layer});
    CHECK(e.key() == "model.wall_law");
    CHECK(e.rule().find("sheared") != std::string::npos);
    const auto f = error_of(kSheared, {"model.kinematics=rigid-plug",
                                       "material.barrel_strain_rate_slip_limit=[[0, 0.2]]"});
    CHECK(f.key() == "material.barrel_strain_rate_slip_limit");
    CHECK(f.rule().find("sheared") != std::string::npos);
  }
  {
    const std::string no_dem = kSheared;
    const auto e = error_of(no_dem.substr(0, no_dem.find("[dem]")), {"material.mu_s=0.4", layer});
    CHECK(e.key() == "model.wall_law");
    CHECK(e.rule().find("wall_lateral_slip_limit") != std::string::npos);
  }
  {
    const TableDir bad(replace_once(kTable, "lateral_slip_limit = [0.18, 0.2, 0.38]",
                                    "lateral_slip_limit = [0.18, 0.2]"));
    const auto e = error_of(kSheared, {layer});
    CHECK(e.file().find("rheology.toml") != std::string::npos);
    CHECK(e.key().find("lateral_slip_limit") != std::string::npos);
    CHECK(e.rule().find("as many values") != std::string::npos);
  }
  {
    const TableDir bad(
        replace_once(kTable, "lateral_ratio = [0.5, 1.0, 2.0]", "lateral_ratio = [0.5, 2.0, 1.0]"));
    const auto e = error_of(kSheared, {layer});
    CHECK(e.key().find("lateral_ratio") != std::string::npos);
    CHECK(e.value() == "1");
  }
}

TEST_CASE("TheStrainRateLawReadsItsOwnCurves", "[io][rheology]") {
  const TableDir t(kTable);
  const std::string rate = "model.wall_law=layer-rate";
  const CaseSpec c = parse_case(kSheared, "x.toml", {rate});
  CHECK(c.model.wall_layer_law);
  CHECK(c.model.wall_layer_rate);
  const BulkRheology& b = c.model.rheology;
  CHECK(b.flight_layer.ratio == std::vector<double>{-0.05, 0.0, 0.05});
  CHECK(b.flight_layer.slip_limit == std::vector<double>{0.3, 0.25, 0.2});
  CHECK(b.barrel_layer.empty());  // the 0.5 entry has lateral arrays only
  CHECK(b.wall_source.find("f(E)") != std::string::npos);
  const CaseSpec m = parse_case(
      kSheared, "x.toml", {rate, "material.wall_strain_rate_slip_limit=[[-0.1, 0.3], [0.1, 0.2]]"});
  CHECK(m.model.rheology.barrel_layer.ratio == std::vector<double>{-0.1, 0.1});
  // The other variable's keys are bad input with this law, and the other way round.
  CHECK(error_of(kSheared, {rate, "material.wall_lateral_slip_limit=[[1, 0.2]]"}).key() ==
        "material.wall_lateral_slip_limit");
  CHECK(error_of(kSheared,
                 {"model.wall_law=layer", "material.shaft_strain_rate_slip_limit=[[0, 0.2]]"})
            .key() == "material.shaft_strain_rate_slip_limit");
  const auto e =
      error_of(kSheared, {rate, "material.wall_strain_rate_slip_limit=[[0.1, 0.2], [-0.1, 0.3]]"});
  CHECK(e.rule().find("strain rates E") != std::string::npos);
  // Without [dem] it needs d_p for E.
  const std::string no_dem = std::string(kSheared).substr(0, std::string(kSheared).find("[dem]"));
  CHECK(error_of(no_dem,
                 {"material.mu_s=0.4", rate, "material.wall_strain_rate_slip_limit=[[0, 0.2]]"})
            .rule()
            .find("particle_diameter") != std::string::npos);
}

TEST_CASE("TheShearedChannelNeedsAShaftAndABarrelWithFriction", "[io][rheology]") {
  const TableDir t(kTable);
  {
    const auto e = error_of(kSheared, {"geometry.shaft_diameter=0"});
    CHECK(e.key() == "geometry.shaft_diameter");
    CHECK(e.value() == "0");
    CHECK(e.rule().find("shaft_diameter > 0") != std::string::npos);
  }
  {
    const auto e = error_of(kSheared, {"friction.barrel=0"});
    CHECK(e.key() == "friction.barrel");
    CHECK(e.value() == "0");
    CHECK(e.rule().find("barrel friction > 0") != std::string::npos);
  }
  // The rigid plug takes both (a shaftless screw, a frictionless barrel).
  CHECK_NOTHROW(
      parse_case(kSheared, "x.toml", {"model.kinematics=rigid-plug", "geometry.shaft_diameter=0"}));
  CHECK_NOTHROW(
      parse_case(kSheared, "x.toml", {"model.kinematics=rigid-plug", "friction.barrel=0"}));
}

// An entry pasted from a rheometry run with too few points has mu_fit_ok = false and no mu_s, mu_2,
// I_0: the refusal names mu_fit_ok and carries the fit's message.
TEST_CASE("AnEntryWithoutAMuOfIFitIsBadInputNamingWhy", "[io][rheology][hostile]") {
  std::string table = kTable;
  const std::string fitted = "mu_s = 0.36\nmu_2 = 0.8\nI_0 = 0.5\n";
  table.replace(table.find(fitted), fitted.size(),
                "mu_fit_ok = false\nmu_fit_message = \"not fitted: 3 distinct inertial "
                "number(s)\"\n");
  const TableDir t(table);
  CHECK_THROWS_WITH(parse_case(kSheared, "x.toml"), Catch::Contains("mu_fit_ok = false") &&
                                                        Catch::Contains("not fitted: 3") &&
                                                        Catch::Contains("test-set"));
}
