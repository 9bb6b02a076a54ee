#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "case_text.hpp"
#include "screwflow/case/case_io.hpp"

using namespace screwflow;

using namespace screwflow::testing;

namespace {
const char* kGood = R"(
name = "t"
[geometry]
barrel_diameter = 0.038
shaft_diameter = 0.013
pitch = 0.076
[material]
solid_fraction = 0.6
particle_density = 2500
[friction]
barrel = 0.5
shaft = 0.1
flight = 0.2
[operation]
speed_rpm = 60
)";

}  // namespace

TEST_CASE("AGoodCaseIsReadInSIUnits", "[io]") {
  const CaseSpec c = parse_case(kGood, "x.toml");
  CHECK(c.name == "t");
  CHECK(c.geometry.barrel_radius_m == Approx(0.019));
  CHECK(c.geometry.shaft_radius_m == Approx(0.0065));
  CHECK(c.geometry.pitch_m == Approx(0.076));
  CHECK(c.operation.speed_rad_s == Approx(2 * kPi));
  CHECK(c.friction.flight == Approx(0.2));
  CHECK(c.model.closure == Closure::frictionless);
  CHECK(c.model.nodes == 41);
}

TEST_CASE("PitchAndPitchRatioDescribeTheSameScrew", "[io]") {
  const CaseSpec a = parse_case(kGood, "x.toml");
  const CaseSpec b = parse_case(replace_once(kGood, "pitch = 0.076", "pitch_ratio = 2"), "x.toml");
  CHECK(b.geometry.pitch_m == Approx(a.geometry.pitch_m).epsilon(1e-15));
  const CaseSpec r =
      parse_case(replace_once(kGood, "speed_rpm = 60", "speed_rad_s = 6.283185307179586"), "x");
  CHECK(r.operation.speed_rad_s == Approx(a.operation.speed_rad_s).epsilon(1e-15));
}

TEST_CASE("OverridesReplaceKeysAndAreCheckedLikeTheFile", "[io]") {
  const CaseSpec c =
      parse_case(kGood, "x.toml", {"friction.shaft=0.25", "model.closure=isotropic"});
  CHECK(c.friction.shaft == Approx(0.25));
  CHECK(c.model.closure == Closure::isotropic);
  const InputError e = error_of(kGood, {"friction.shaft=-0.1"});
  CHECK(e.key() == "friction.shaft");
  CHECK(e.rule() == "must be >= 0");
  CHECK(error_of(kGood, {"noequals"}).key() == "--set");
}

TEST_CASE("UnknownKeysAreRejectedWithASuggestion", "[io]") {
  const InputError e = error_of(replace_once(kGood, "shaft = 0.1", "shaftt = 0.1\nshaft = 0.1"));
  CHECK(e.key() == "friction.shaftt");
  CHECK_THAT(e.rule(), Catch::Contains("did you mean 'friction.shaft'"));
  CHECK(error_of(replace_once(kGood, "[operation]", "[operations]\nx=1\n[operation]")).key() ==
        "operations");
}

TEST_CASE("WrongTypesMissingKeysAndImpossibleValuesNameKeyAndRule", "[io]") {
  CHECK(error_of(replace_once(kGood, "barrel = 0.5", "barrel = \"high\"")).rule() ==
        "must be a number");
  CHECK(error_of(replace_once(kGood, "barrel = 0.5", "")).rule() == "is required");
  CHECK(error_of(replace_once(kGood, "shaft_diameter = 0.013", "shaft_diameter = 0.04")).key() ==
        "geometry.shaft_diameter");
  CHECK(error_of(replace_once(kGood, "pitch = 0.076", "pitch = 0")).rule() == "must be > 0");
  CHECK(error_of(replace_once(kGood, "pitch = 0.076", "pitch = -1")).key() == "geometry.pitch");
  CHECK(error_of(replace_once(kGood, "solid_fraction = 0.6", "solid_fraction = 0")).rule() ==
        "must be in (0, 1]");
  CHECK(error_of(replace_once(kGood, "solid_fraction = 0.6", "solid_fraction = 1.2")).key() ==
        "material.solid_fraction");
  CHECK(parse_case(replace_once(kGood, "solid_fraction = 0.6", "solid_fraction = 1.0"), "x")
            .material.solid_fraction == 1.0);
  CHECK(error_of(replace_once(kGood, "flight = 0.2", "flight = nan")).rule() ==
        "must be a finite number");
  CHECK(error_of(replace_once(kGood, "flight = 0.2", "flight = inf")).value() == "inf");
  CHECK_THAT(
      error_of(replace_once(kGood, "pitch = 0.076", "pitch = 0.076\npitch_ratio = 2")).rule(),
      Catch::Contains("not both"));
  CHECK(error_of(replace_once(kGood, "[material]", "")).rule() != "");
  CHECK_THAT(error_of(std::string(kGood) + "[model]\nclosure = \"isotropc\"\n").rule(),
             Catch::Contains("did you mean \"isotropic\""));
}

TEST_CASE("MalformedTomlReportsLineAndColumn", "[io]") {
  const InputError e = error_of("name = \"x\"\n[geometry\nbarrel_diameter = 1\n");
  CHECK_THAT(e.rule(), Catch::Contains("line 2"));
  CHECK_THAT(e.rule(), Catch::Contains("column"));
}

TEST_CASE("MissingFileIsBadInput", "[io]") {
  CHECK_THROWS_AS(load_case("/nonexistent/case.toml"), InputError);
}

TEST_CASE("DemAndConveyorSectionsAreRead", "[io]") {
  const std::string text =
      std::string(kGood) +
      "[dem]\nparticle_diameter = 0.002\nrestitution = 0.7\nturns_average = 3\n"
      "[conveyor]\nturns = 4\ninlet_pressure = 100\noutlet_pressure = 400\n";
  const CaseSpec c = parse_case(text, "x");
  CHECK(c.dem.present);
  CHECK(c.dem.particle_diameter_m == Approx(0.002));
  CHECK(c.dem.restitution.value() == Approx(0.7));
  CHECK(c.dem.turns_average == 3);
  CHECK(c.conveyor.present);
  CHECK(c.conveyor.length_m == Approx(4 * 0.076));
  CHECK(c.conveyor.outlet_pressure_pa == Approx(400));
  CHECK(error_of(text + "", {"dem.restitution=1.5"}).key() == "dem.restitution");
  CHECK(error_of(text, {"dem.size_distribution=[[1.0, 0.5]]"}).rule() ==
        "number fractions must sum to 1");
}

TEST_CASE("TOML keys of too many dotted parts are refused before parsing", "[case][toml]") {
  const auto rule_of = [](const std::string& text) -> std::string {
    try {
      check_toml_nesting(text, "t.toml");
    } catch (const InputError& e) {
      CHECK(e.file() == "t.toml");
      return e.rule();
    }
    return "";
  };
  std::string key = "a";
  for (std::size_t k = 1; k < kMaxTomlKeyParts; ++k) key += ".a";  // kMaxTomlKeyParts parts
  CHECK(rule_of("[" + key + "]\n").empty());
  CHECK(rule_of(key + " = 1\n").empty());
  CHECK_THAT(rule_of("x = 1\n[" + key + ".a]\n"),
             Catch::Contains("line 2") && Catch::Contains("dotted parts"));
  CHECK_THAT(rule_of(key + ".a = 1\n"), Catch::Contains("line 1"));
  // The key is named by its first 40 characters.
  try {
    check_toml_nesting("x = 1\n  [" + key + ".a]\n", "t.toml");
    FAIL("not refused");
  } catch (const InputError& e) {
    CHECK(e.key() == key.substr(0, 40) + "...");
  }
  // Dots in strings, comments and values are no key parts.
  const std::string dots(1000, '.');
  CHECK(rule_of("name = \"" + dots + "\"\n").empty());
  CHECK(rule_of("name = '" + dots + "'\n").empty());
  CHECK(rule_of("name = \"\"\"\n" + dots + "\n\"\"\"\n").empty());
  CHECK(rule_of("# " + dots + "\nx = 1\n").empty());
  std::string floats = "x = [";
  for (int k = 0; k < 1000; ++k) floats += "1.5, ";
  CHECK(rule_of(floats + "2.5]\n").empty());
  // A quoted key part with dots inside counts as one part.
  CHECK(rule_of("\"" + dots + "\" = 1\n").empty());
}

TEST_CASE("utf8_prefix never splits a character", "[case]") {
  const std::string e = "\xc3\xa9";  // U+00E9, two bytes
  CHECK(utf8_prefix("abc", 10) == "abc");
  CHECK(utf8_prefix("a" + e + "b", 2) == "a");  // the cut would fall inside the character
  CHECK(utf8_prefix("a" + e + "b", 3) == "a" + e);
  CHECK(utf8_prefix("\xe2\x82\xac\xe2\x82\xac", 5) == "\xe2\x82\xac");  // U+20AC, three bytes
  CHECK(utf8_prefix(e, 0).empty());
}

TEST_CASE("printable shows control characters as escapes and leaves the rest", "[case]") {
  CHECK(printable("x\033[2Jy") == "x\\x1b[2Jy");
  CHECK(printable("a\nb\tc\x7f") == "a\\nb\\tc\\x7f");
  CHECK(printable("pd3_mu0.3 \\ ok") == "pd3_mu0.3 \\ ok");
}

// [dem] ratios at the edges of the double range: a diameter ratio of 1e300 gave no particle at
// all (blamed on dem.solid_fraction_target), 1e-300 an infinite count, and a tangential spring of
// 1e308 k_n was accepted although the time step is the normal contact's.
TEST_CASE("DemRatiosOutsideTheirRangeNameTheKey", "[io][hostile]") {
  for (const char* set :
       {"dem.size_distribution=[[1e300, 1.0]]", "dem.size_distribution=[[1e-300, 1.0]]",
        "dem.size_distribution=[[1.0, 2.0], [1.1, -1.0]]", "dem.tangential_stiffness_ratio=1e308",
        "dem.tangential_stiffness_ratio=1.5", "dem.tangential_damping_ratio=1e308"}) {
    INFO(set);
    const InputError e = error_of(kGood, {set});
    const std::string s = set;
    CHECK(e.key() == s.substr(0, s.find('=')));
    CHECK((e.rule().find("[0.1, 10]") != std::string::npos ||
           e.rule().find("[0, 1]") != std::string::npos));
  }
  const CaseSpec c =
      parse_case(kGood, "x.toml",
                 {"dem.size_distribution=[[0.1, 0.5], [10, 0.5]]",
                  "dem.tangential_stiffness_ratio=1", "dem.tangential_damping_ratio=0"});
  CHECK(c.dem.size_distribution.size() == 2);
  CHECK(c.dem.tangential_stiffness_ratio == 1);
}

// An unknown key of 100000 characters was quoted whole (a 100 kB message line).
TEST_CASE("AHugeUnknownKeyIsNamedByItsStart", "[io][hostile]") {
  const std::string key(100000, 'k');
  const InputError e = error_of(kGood, {"dem." + key + "=1"});
  CHECK(e.key().find("kkkk") != std::string::npos);
  CHECK(e.key().find("(100000 bytes)") != std::string::npos);
  CHECK(std::string(e.what()).size() < 2000);
}

// A barrel of 1e308 m is a finite number whose pitch volume and barrel speed are not: solve
// reported a non-finite result (exit 1) and the DEM "-nan particles"; now the case is refused.
TEST_CASE("ASizeWhoseVolumeOrSpeedOverflowsIsBadInput", "[io][hostile]") {
  CHECK(error_of(kGood, {"geometry.barrel_diameter=1e308", "geometry.pitch=0.076"}).key() ==
        "geometry.barrel_diameter");
  CHECK(error_of(kGood, {"geometry.pitch=1e308", "geometry.barrel_diameter=1e3"}).key() ==
        "geometry.pitch");
  CHECK(error_of(kGood, {"geometry.barrel_diameter=1e308", "geometry.pitch=0.076"})
            .rule()
            .find("infinite") != std::string::npos);
  // Finite volume and barrel speed whose product with the density overflows: solve failed at
  // discharge_kg_s (exit 1).
  const InputError e =
      error_of(kGood, {"operation.speed_rpm=1e306", "geometry.barrel_diameter=2000"});
  CHECK(e.key() == "operation.speed_rad_s");
  CHECK(e.rule().find("infinite discharge") != std::string::npos);
}
