// Case keys set on a CaseSpec: the pitch / pitch-ratio pair, ordering of geometry, bad input.

#include <string>

#include <catch2/catch.hpp>

#include "design/design_cases.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/design/design.hpp"

using namespace screwflow;
using namespace screwflow::design;

TEST_CASE("PitchRatioCanBeSetOnACaseThatGivesThePitch", "[design]") {
  CaseSpec c = parse_case(testing::conveyor_case(0.5, 0.3, 0.3, "isotropic"), "t.toml");
  set_parameters(c, {{"geometry.pitch_ratio", 3.0}});
  CHECK(c.geometry.pitch_m == Approx(3.0 * 0.038).epsilon(1e-15));
  CHECK(c.geometry.pitch_ratio() == Approx(3.0).epsilon(1e-15));
}

TEST_CASE("RatiosAreAppliedAfterDiametersWhateverTheOrder", "[design]") {
  CaseSpec a = parse_case(testing::conveyor_case(0.5, 0.3, 0.3, "isotropic"), "t.toml");
  CaseSpec b = a;
  set_parameters(a, {{"pitch_ratio", 1.5}, {"geometry.barrel_diameter", 0.05}});
  set_parameters(b, {{"geometry.barrel_diameter", 0.05}, {"pitch_ratio", 1.5}});
  CHECK(a.geometry.pitch_m == Approx(0.075).epsilon(1e-15));
  CHECK(b.geometry.pitch_m == a.geometry.pitch_m);
  set_parameters(a, {{"shaft_ratio", 0.25}});
  CHECK(a.geometry.shaft_radius_m == Approx(0.25 * 0.025).epsilon(1e-15));
}

TEST_CASE("ShortKeysResolveToTheirSection", "[design]") {
  CHECK(canonical_key("pitch_ratio") == "geometry.pitch_ratio");
  CHECK(canonical_key("speed_rpm") == "operation.speed_rpm");
  CHECK(canonical_key("friction.flight") == "friction.flight");
  // barrel, shaft and flight exist only in [friction]; shaft_diameter only in [geometry].
  CHECK(canonical_key("shaft_diameter") == "geometry.shaft_diameter");
}

TEST_CASE("UnknownOrInvalidParametersAreInputErrors", "[design]") {
  CaseSpec c = parse_case(testing::conveyor_case(0.5, 0.3, 0.3, "isotropic"), "t.toml");
  CHECK_THROWS_AS(set_parameters(c, {{"geometry.pitchratio", 2.0}}), InputError);
  CHECK_THROWS_AS(set_parameters(c, {{"geometry.shaft_ratio", 1.0}}), InputError);
  CHECK_THROWS_AS(set_parameters(c, {{"geometry.shaft_diameter", 0.04}}), InputError);
  CHECK_THROWS_AS(set_parameters(c, {{"friction.barrel", -0.1}}), InputError);
  CHECK_THROWS_AS(set_parameters(c, {{"model.nodes", 2.5}}), InputError);
  CaseSpec d = parse_case(testing::conveyor_case(0.5, 0.3, 0.3, "isotropic"), "t.toml");
  SweepSpec s;
  s.param = {"geometry.pitch_ratio", 1.0, -1.0, 5};  // the last point is invalid: nothing is solved
  CHECK_THROWS_AS(run_sweep(d, s), InputError);
}

TEST_CASE("SweepValuesOfADecimalGridAreTheDecimalValues", "[design]") {
  const SweepAxis a{"geometry.pitch_ratio", 0.2, 6.0, 59};  // step 0.1
  const auto v = a.values();
  REQUIRE(v.size() == 59);
  CHECK(v.front() == 0.2);
  CHECK(v[14] == 1.6);  // from + t (to - from) alone gives 1.5999999999999999
  CHECK(v[28] == 3.0);
  CHECK(v.back() == 6.0);
  CHECK(SweepAxis{"friction.flight", 0.3, 0.3, 1}.values() == std::vector<double>{0.3});
}

namespace {

// The key of the InputError that setting key = v on a copy of c raises ("" when none is raised).
std::string refused_key(CaseSpec c, const std::string& key, double v) {
  try {
    set_parameters(c, {{key, v}});
  } catch (const InputError& e) {
    return e.key();
  }
  return "";
}

}  // namespace

TEST_CASE("ASweptShearedCaseKeepsAShaftAndBarrelFriction", "[design]") {
  CaseSpec c = parse_case(testing::conveyor_case(0.5, 0.3, 0.3, "isotropic"), "t.toml");
  c.model.kinematics = Kinematics::sheared;
  CHECK(refused_key(c, "geometry.shaft_diameter", 0.0) == "geometry.shaft_diameter");
  CHECK(refused_key(c, "friction.barrel", 0.0) == "friction.barrel");
  // The rigid plug takes both.
  CaseSpec r = parse_case(testing::conveyor_case(0.5, 0.3, 0.3, "isotropic"), "t.toml");
  CHECK_NOTHROW(set_parameters(r, {{"geometry.shaft_diameter", 0.0}}));
  CHECK_NOTHROW(set_parameters(r, {{"friction.barrel", 0.0}}));
}
