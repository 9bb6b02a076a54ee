// `screwflow dem` through the real executable: files, formats, exit statuses, --resume.

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "cli/cli_runner.hpp"
#include "screwflow/dem/output.hpp"

using namespace screwflow;
using namespace screwflow::testing;

namespace {
const std::string kCase = source_path("tests/dem/data/small.toml");
}

TEST_CASE("screwflow dem writes summary.json, profiles.csv and walls.csv", "[dem][cli]") {
  const auto dir = scratch_dir("cli_dem");
  const CliRun r = run_cli("dem " + kCase + " --out " + dir.string() + " --quiet --vtk-every 2000");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("V_a/(omega r_b)") != std::string::npos);
  const dem::DemSummary s = dem::read_dem_summary(dir.string());
  CHECK(s.name == "dem-small");
  CHECK(s.particles > 200);
  CHECK(s.threads == 1);
  CHECK(s.moments.pb0 > 0);
  CHECK(s.scaled_axial_velocity > 0);
  const auto walls = dem::read_dem_walls(dir.string());
  CHECK(walls.size() == 2 * 8 + 2 * 4);  // barrel and shaft: p / d_p bins; flights: radial_bins
  CHECK(dem::read_dem_profiles(dir.string()).size() == 4);
  CHECK(std::filesystem::exists(dir / "vtk" / "particles_000002000.vtk"));
  CHECK(slurp((dir / "walls.csv").string())
            .rfind("surface,coordinate_m,pressure_pa,pressure_stderr_pa,shear_pa,samples\n", 0) ==
        0);
  CHECK(slurp((dir / "profiles.csv").string())
            .rfind("r_m,solid_fraction,v_z_m_s,v_theta_m_s,pressure_pa\n", 0) == 0);
}

TEST_CASE("screwflow dem --resume continues a stopped run to the same result", "[dem][cli]") {
  const auto a = scratch_dir("cli_dem_a"), b = scratch_dir("cli_dem_b");
  REQUIRE(run_cli("dem " + kCase + " --out " + a.string() + " --quiet").status == 0);
  const CliRun stop =
      run_cli("dem " + kCase + " --out " + b.string() + " --quiet --stop-after-steps 3000");
  REQUIRE(stop.status == 0);
  REQUIRE(std::filesystem::exists(b / "checkpoint.bin"));
  CHECK(!std::filesystem::exists(b / "summary.json"));
  REQUIRE(run_cli("dem " + kCase + " --out " + b.string() + " --resume " + b.string() + " --quiet")
              .status == 0);
  CHECK(slurp((a / "walls.csv").string()) == slurp((b / "walls.csv").string()));
  CHECK(slurp((a / "profiles.csv").string()) == slurp((b / "profiles.csv").string()));
  const dem::DemSummary sa = dem::read_dem_summary(a.string());
  const dem::DemSummary sb = dem::read_dem_summary(b.string());
  CHECK(sa.scaled_axial_velocity == sb.scaled_axial_velocity);
  CHECK(sa.steps == sb.steps);
}

TEST_CASE("screwflow dem rejects bad input with status 2 and names the key", "[dem][cli]") {
  const auto dir = scratch_dir("cli_dem_bad");
  const CliRun r = run_cli("dem " + kCase + " --out " + dir.string() + " --set dem.time_step=1.0");
  CHECK(r.status == 2);
  CHECK(r.err.find("dem.time_step") != std::string::npos);
  const CliRun q = run_cli("dem " + kCase + " --out " + dir.string() + " --resume " + dir.string());
  CHECK(q.status == 1);  // no checkpoint there: a file that cannot be read
}
