// The catalogue of bad input: each entry runs the real CLI and checks the exit status
// (2), that stderr is one line naming the problem, that stdout is empty and that no output file
// appears.

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "cli/cli_runner.hpp"

using namespace screwflow::testing;

namespace {

const char* const kGood = R"(name = "catalogue"
[geometry]
barrel_diameter = 0.038
shaft_diameter = 0.013
pitch_ratio = 2.0
[material]
solid_fraction = 0.6
particle_density = 2500
[friction]
barrel = 0.5
shaft = 0.3
flight = 0.3
[operation]
speed_rpm = 60
[model]
closure = "isotropic"
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

struct Bad {
  const char* what;
  std::string text;
  std::vector<std::string> needles;  // all must appear in the message
};

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("EveryKindOfBadCaseFileIsRejectedWithStatusTwo", "[cli][hardening]") {
  const std::string g = kGood;
  const Bad bads[] = {
      {"malformed TOML", replace(g, "[material]", "[material"), {"line 6", "column"}},
      {"malformed number", replace(g, "= 0.038", "= 0.038.1"), {"line 3"}},
      {"unknown key",
       replace(g, "barrel = 0.5", "barel = 0.5"),
       {"friction.barel", "did you mean", "barrel"}},
      {"unknown section",
       g + "[geometri]\nclearance = 0\n",
       {"geometri", "did you mean", "geometry"}},
      {"wrong type", replace(g, "= 0.038", "= \"wide\""), {"geometry.barrel_diameter", "number"}},
      {"wrong type (bool)",
       replace(g, "solid_fraction = 0.6", "solid_fraction = true"),
       {"material.solid_fraction"}},
      {"missing key",
       replace(g, "particle_density = 2500\n", ""),
       {"material.particle_density", "required"}},
      {"missing section", replace(g, "[operation]\nspeed_rpm = 60\n", ""), {"operation"}},
      {"contradictory pitch keys",
       replace(g, "pitch_ratio = 2.0", "pitch_ratio = 2.0\npitch = 0.07"),
       {"pitch", "not both"}},
      {"contradictory speed keys",
       replace(g, "speed_rpm = 60", "speed_rpm = 60\nspeed_rad_s = 6"),
       {"speed", "not both"}},
      {"shaft wider than barrel",
       replace(g, "shaft_diameter = 0.013", "shaft_diameter = 0.05"),
       {"geometry.shaft_diameter", "smaller"}},
      {"pitch <= 0",
       replace(g, "pitch_ratio = 2.0", "pitch_ratio = 0"),
       {"geometry.pitch_ratio", "> 0"}},
      {"negative friction", replace(g, "shaft = 0.3", "shaft = -0.1"), {"friction.shaft", ">= 0"}},
      {"solid fraction 0",
       replace(g, "solid_fraction = 0.6", "solid_fraction = 0"),
       {"material.solid_fraction"}},
      {"solid fraction > 1",
       replace(g, "solid_fraction = 0.6", "solid_fraction = 1.2"),
       {"material.solid_fraction"}},
      {"NaN", replace(g, "= 0.038", "= nan"), {"geometry.barrel_diameter", "finite"}},
      {"infinity",
       replace(g, "pitch_ratio = 2.0", "pitch_ratio = inf"),
       {"geometry.pitch_ratio", "finite"}},
      {"-infinity", replace(g, "barrel = 0.5", "barrel = -inf"), {"friction.barrel"}},
      {"no friction anywhere",
       replace(replace(replace(g, "barrel = 0.5", "barrel = 0"), "shaft = 0.3", "shaft = 0"),
               "flight = 0.3", "flight = 0"),
       {"friction", "undetermined"}},
      {"unknown closure",
       replace(g, "\"isotropic\"", "\"isotropc\""),
       {"model.closure", "isotropic"}},
      {"too few nodes", g + "nodes = 1\n", {"model.nodes"}},
      // Solved, then refused as "the result holds a non-finite number" (exit 1).
      {"a head whose pressure overflows",
       replace(g, "speed_rpm = 60", "speed_rpm = 60\ninlet_head = 1e308"),
       {"operation.inlet_head", "infinite barrel pressure"}},
      // The sheared solver ran for minutes at 1e5 before it failed.
      {"nonlocal amplitude beyond 100",
       g + "nonlocal_amplitude = 1e5\n",
       {"model.nonlocal_amplitude", "[0, 100]"}},
      {"name not a string", "name = 3\n" + replace(g, "name = \"catalogue\"\n", ""), {"name"}},
      {"bad size distribution",
       g + "[dem]\nsize_distribution = [[1.0, 0.5]]\n",
       {"dem.size_distribution", "sum to 1"}},
      {"contradictory stiffness",
       g + "[dem]\nnormal_stiffness = 10\nnormal_stiffness_mg_over_d = 1e4\n",
       {"dem.normal_stiffness_mg_over_d"}},
      {"restitution out of range", g + "[dem]\nrestitution = 1.5\n", {"dem.restitution"}},
      {"fractional bins", g + "[dem]\nradial_bins = 1.5\n", {"dem.radial_bins"}},
      {"conveyor length and turns",
       g + "[conveyor]\nlength = 1\nturns = 3\ninlet_pressure = 1e3\n"
           "outlet_pressure = 1e3\n",
       {"conveyor.turns"}},
      {"profile not increasing",
       g + "[conveyor]\nlength = 1\ninlet_pressure = 1e3\noutlet_pressure = 1e3\n"
           "pitch_profile = [[0, 0.07], [0, 0.08], [1, 0.08]]\n",
       {"conveyor.pitch_profile", "increase"}},
  };
  const auto dir = scratch_dir("catalogue");
  const auto out = dir / "out.json";
  for (const auto& b : bads) {
    INFO(b.what);
    write(dir / "bad.toml", b.text);
    const CliRun r = run_cli("solve " + (dir / "bad.toml").string() + " --out " + out.string());
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Catch::Contains("bad.toml"));
    for (const auto& n : b.needles) CHECK_THAT(r.err, Catch::Contains(n, Catch::CaseSensitive::No));
    CHECK(r.out.empty());
    CHECK_FALSE(std::filesystem::exists(out));
  }
}

TEST_CASE("BadOverridesFilesAndOutputsAreRejectedWithStatusTwo", "[cli][hardening]") {
  const auto dir = scratch_dir("catalogue_cli");
  write(dir / "good.toml", kGood);
  const std::string good = (dir / "good.toml").string();
  struct Bad {
    const char* what;
    std::string args;
    std::string needle;
  };
  write(dir / "a_file", "x");
  const Bad bads[] = {
      {"override of an unknown key", "solve " + good + " --set friction.shaf=0.2", "friction.shaf"},
      {"override without =", "solve " + good + " --set friction.shaft", "friction.shaft"},
      {"override out of range", "solve " + good + " --set friction.shaft=-1", "friction.shaft"},
      {"override of the wrong type", "solve " + good + " --set geometry.pitch_ratio=[1]",
       "geometry.pitch_ratio"},
      {"missing file", "solve " + (dir / "nope.toml").string(), "nope.toml"},
      {"a directory as case file", "solve " + dir.string(), dir.string()},
      {"output directory missing", "solve " + good + " --out " + (dir / "no/such/r.json").string(),
       "does not exist"},
      {"output under a file", "solve " + good + " --out " + (dir / "a_file/r.json").string(),
       "a_file"},
      {"output is a directory", "solve " + good + " --out " + dir.string(), "directory"},
      {"negative thread count", "--threads -1 solve " + good, "threads"},
      {"unknown option", "solve " + good + " --frobnicate", "frobnicate"},
      {"unknown command", "frobnicate", "frobnicate"},
      {"no command", "", "subcommand"},
      // An empty value was read as 0 (a number) or standard output (--out).
      {"an empty number", "sweep " + good + " --param friction.shaft --from 0 --to 1 --points ''",
       "--points: an empty value"},
      {"an empty output path", "solve " + good + " --out ''", "--out: an empty value"},
      {"an empty case path", "solve ''", "case: an empty value"},
      {"an empty thread count", "--threads '' solve " + good, "--threads: an empty value"},
      // CLI11 dropped an empty list element: rheometry --points 0.1,,0.2 ran two points.
      {"an empty list element",
       "rheometry " + good + " --points 0.1,,0.2 --out " + (dir / "rh").string(),
       "--points: an empty element in '0.1,,0.2'"},
      {"a trailing list delimiter",
       "rheometry " + good + " --points=0.1, --out " + (dir / "rh").string(), "an empty element"},
  };
  for (const auto& b : bads) {
    INFO(b.what);
    const CliRun r = run_cli(b.args);
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(b.needle, Catch::CaseSensitive::No));
    CHECK(r.out.empty());
  }
  CHECK_FALSE(std::filesystem::exists(dir / "no"));
}

TEST_CASE("APriorCsvWithWrongColumnsIsBadInput", "[cli][hardening]") {
  const auto dir = scratch_dir("catalogue_prior");
  write(dir / "prior.csv", "surface,zeta,pressure\nbarrel,0,1\n");
  write(dir / "case.toml", replace(kGood, "closure = \"isotropic\"",
                                   "closure = \"least-squares\"\nprior = \"prior.csv\""));
  const auto out = dir / "r.json";
  const CliRun r = run_cli("solve " + (dir / "case.toml").string() + " --out " + out.string());
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("prior.csv"));
  CHECK_THAT(r.err, Catch::Contains("header"));
  CHECK(lines(r.err) == 1);
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("AnUnreadableCaseFileIsBadInput", "[cli][hardening]") {
  // Permission bits do not stop root: as root (CI) the command runs as the unprivileged user
  // nobody, in a directory it may enter, on a file it may not read.
  const auto dir = scratch_dir("catalogue_perm");
  write(dir / "locked.toml", kGood);
  ::chmod(dir.c_str(), 0755);
  ::chmod((dir / "locked.toml").c_str(), 0);
  std::string prefix;
  if (::geteuid() == 0) {
    REQUIRE(std::system("command -v setpriv >/dev/null 2>&1") == 0);
    prefix = "--version >/dev/null; exec setpriv --reuid=nobody --regid=nogroup --clear-groups " +
             std::string(SCREWFLOW_CLI) + " ";
    // The executable and the directories above it must be open to nobody.
    REQUIRE(std::system(("setpriv --reuid=nobody --regid=nogroup --clear-groups " +
                         std::string(SCREWFLOW_CLI) + " --version >/dev/null 2>&1")
                            .c_str()) == 0);
  }
  const CliRun r = run_cli(prefix + "solve " + (dir / "locked.toml").string());
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(lines(r.err) == 1);
  CHECK_THAT(r.err, Catch::Contains("locked.toml") && Catch::Contains("Permission denied"));
  // The same user can read a readable one.
  ::chmod((dir / "locked.toml").c_str(), 0644);
  CHECK(run_cli(prefix + "solve " + (dir / "locked.toml").string()).status == 0);
}
