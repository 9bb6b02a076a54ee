// `screwflow rheometry` through the real executable: files, exit statuses, --resume.

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "cli/cli_runner.hpp"
#include "screwflow/rheometry/rheometry.hpp"

using namespace screwflow;
using namespace screwflow::testing;

namespace {
const std::string kCase = source_path("tests/dem/data/small.toml");
// Tiny, soft and short: four points (the fewest the mu(I) fit takes), one replica, 100 particles.
const std::string kQuick =
    " --replicas 1 --points 0.02,0.05,0.1,0.2 --wall-points 0.05 --particles 100 --wall-particles "
    "120"
    " --pressure 428 --transient-strain 0.5 --average-strain 0.5 --quiet";
}  // namespace

TEST_CASE("screwflow rheometry writes rheology.toml, points.csv and the plot", "[rheometry][cli]") {
  const auto dir = scratch_dir("rheometry_files");
  const CliRun r = run_cli("rheometry " + kCase + " --out " + dir.string() + kQuick);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("mu_s = ") != std::string::npos);
  const std::string toml = slurp((dir / "rheology.toml").string());
  for (const char* key : {"mu_s = ", "mu_s_se = ", "mu_2 = ", "I_0_se = ", "phi_0 = ",
                          "phi_slope = ", "[wall.barrel]", "slip_limit = ",
                          "particle_friction = 0.5", "commit = ", "screwflow_version = "})
    CHECK(toml.find(key) != std::string::npos);
  const auto rows = rheometry::parse_csv(slurp((dir / "points.csv").string()), "points.csv");
  CHECK(rows.size() == 5);  // 4 bulk + 1 barrel (shaft and flight are frictionless)
  CHECK(std::filesystem::file_size(dir / "rheology.png") > 1000);
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow rheometry --resume skips the finished rows", "[rheometry][cli]") {
  const auto dir = scratch_dir("rheometry_resume");
  REQUIRE(run_cli("rheometry " + kCase + " --out " + dir.string() + kQuick + " --no-wall").status ==
          0);
  const std::string before = slurp((dir / "points.csv").string());
  // A fifth point (a repeated --points adds to the list: 0.3 alone is the new one).
  const CliRun r = run_cli("rheometry " + kCase + " --out " + dir.string() + kQuick +
                           " --no-wall --resume --points 0.3");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::string after = slurp((dir / "points.csv").string());
  CHECK(after.substr(0, before.size()) == before);  // the four old rows, untouched
  CHECK(rheometry::parse_csv(after, "points.csv").size() == 5);
  // Rows measured at another normal stress are not mixed with new ones.
  std::string at_1000 = kQuick;
  at_1000.replace(at_1000.find("--pressure 428"), 14, "--pressure 1000");
  const CliRun other =
      run_cli("rheometry " + kCase + " --out " + dir.string() + at_1000 + " --no-wall --resume");
  CHECK(other.status == 2);
  CHECK(other.err.find("normal stress") != std::string::npos);
  CHECK(slurp((dir / "points.csv").string()) == after);
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow rheometry stops cleanly on SIGINT and keeps what is done",
          "[rheometry][cli]") {
  const auto dir = scratch_dir("rheometry_sigint");
  // A slow point (I = 1e-4 at 2000 particles), interrupted once points.csv exists (the handlers are
  // installed before it is first written).
  const CliRun r =
      run_cli("rheometry " + kCase + " --out " + dir.string() +
              " --points 1e-4 --particles 2000 --no-wall --quiet 2>" + (dir / "err.txt").string() +
              " & pid=$!; n=0; while [ ! -f " + (dir / "points.csv").string() +
              " ] && [ $n -lt 100 ]; do sleep 0.1; n=$((n+1)); done; kill -INT $pid; wait $pid;"
              " exit $?");
  const std::string err = slurp((dir / "err.txt").string());
  INFO(err);
  CHECK(r.status == 130);
  CHECK(err.find("interrupted") != std::string::npos);
  CHECK(slurp((dir / "points.csv").string()) == rheometry::csv_header());  // nothing finished
  CHECK_FALSE(std::filesystem::exists(dir / "rheology.toml"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow rheometry rejects bad input with status 2", "[rheometry][cli]") {
  const auto dir = scratch_dir("rheometry_bad");
  for (const std::string bad :
       {" --points 0,0.1", " --points 2", " --replicas 0", " --threads 0", " --pressure -1",
        " --pressure inf", " --pressure nan", " --pressure 1e300", " --pressure 1e-9",
        " --set dem.particle_friction=-1", " --particles 5", " --wall-lateral-ratios 0.05",
        " --wall-lateral-ratios 1,11", " --wall-lateral-direction diagonal",
        " --wall-stiffness-number 1", " --wall-lateral-rate-cap 0", " --no-bulk --no-wall"}) {
    const CliRun r = run_cli("rheometry " + kCase + " --out " + dir.string() + bad + " --quiet");
    INFO(bad << ": " << r.err);
    CHECK(r.status == 2);
    CHECK_FALSE(std::filesystem::exists(dir / "rheology.toml"));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow rheometry --wall-lateral-ratios writes the lateral series",
          "[rheometry][cli]") {
  const auto dir = scratch_dir("rheometry_lateral");
  const CliRun r = run_cli("rheometry " + kCase + " --out " + dir.string() + kQuick +
                           " --no-bulk --wall-lateral-ratios 1.2,0.8 --wall-lateral-direction "
                           "transverse --wall-stiffness-number 400");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("transverse K imposed 0.8") != std::string::npos);
  const std::string toml = slurp((dir / "rheology.toml").string());
  for (const char* key : {"natural_lateral_ratio = ", "natural_transverse_ratio_se = ",
                          "transverse_ratio_imposed = [0.8, 1.2]", "transverse_ratio = [",
                          "transverse_slip_limit = [", "transverse_slip_limit_se = [",
                          "transverse_stiffness_number = 400", "wall_stiffness_number = 400"})
    CHECK(toml.find(key) != std::string::npos);
  CHECK(toml.find("lateral_ratio = [") == std::string::npos);  // no slip-direction series
  // P = k_n / (kappa d_p), k_n = 1e4 m g / d_p of the case's d_p = 1 mm, rho_p = 2500 kg/m^3.
  const double p = 1e4 * 2500 * 3.14159265358979 / 6 * 1e-9 * 9.81 / 1e-3 / (400 * 1e-3);
  const auto at = toml.find("wall_pressure_pa = ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(toml.substr(at + 19, 20)) == Approx(p).epsilon(1e-3));
  const auto rows = rheometry::parse_csv(slurp((dir / "points.csv").string()), "points.csv");
  REQUIRE(rows.size() == 3);  // the uncontrolled barrel cell and two held ones, no bulk
  int held = 0;
  for (const auto& w : rows) {
    CHECK(w.kind == "wall");
    held += w.lateral == rheometry::Lateral::transverse;
  }
  CHECK(held == 2);
  std::filesystem::remove_all(dir);
}

// Three points: measured and written, but rheology.toml holds no mu_s, mu_2, I_0 (mu_fit_ok =
// false and a message saying four are needed), stdout says so, and the status is 0 (the points
// asked for were measured).
TEST_CASE("screwflow rheometry with fewer than four points writes no mu(I) fit",
          "[rheometry][cli][hostile]") {
  const auto dir = scratch_dir("rheometry_three");
  std::string three = kQuick;
  three.replace(three.find("0.02,0.05,0.1,0.2"), 17, "0.02,0.05,0.1");
  const CliRun r = run_cli("rheometry " + kCase + " --out " + dir.string() + three + " --no-wall");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("mu(I) not fitted: 3 distinct inertial number(s)") != std::string::npos);
  CHECK(r.out.find("mu_s = ") == std::string::npos);
  const std::string toml = slurp((dir / "rheology.toml").string());
  CHECK(toml.find("mu_fit_ok = false") != std::string::npos);
  CHECK(toml.find("needs at least 4") != std::string::npos);
  CHECK(toml.find("\nmu_s = ") == std::string::npos);
  CHECK(toml.find("\nI_0 = ") == std::string::npos);
  CHECK(toml.find("phi_0 = ") != std::string::npos);
  CHECK(toml.find("points_mu = [") != std::string::npos);
  std::filesystem::remove_all(dir);
}

// An inertial number given twice ran its cells twice and counted once in the fits; one point
// alone has no phi(I) line either, and none is written (phi_0 = 0 +- 0 was printed).
TEST_CASE("screwflow rheometry refuses a point given twice and writes no fit of one point",
          "[rheometry][cli][hostile]") {
  const auto dir = scratch_dir("rheometry_twice");
  for (const char* twice : {" --points 0.1,0.05,0.1", " --wall-points 0.05,0.05"}) {
    std::string args = kQuick;
    if (std::string(twice).find("--wall") != std::string::npos)
      args.replace(args.find(" --wall-points 0.05"), 19, twice);
    else
      args.replace(args.find(" --points 0.02,0.05,0.1,0.2"), 27, twice);
    const CliRun r = run_cli("rheometry " + kCase + " --out " + dir.string() + args);
    INFO(twice << ": " << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find("is given twice") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "points.csv"));
  }
  std::string one = kQuick;
  one.replace(one.find(" --points 0.02,0.05,0.1,0.2"), 27, " --points 0.1");
  const CliRun r = run_cli("rheometry " + kCase + " --out " + dir.string() + one + " --no-wall");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("phi(I) not fitted") != std::string::npos);
  const std::string toml = slurp((dir / "rheology.toml").string());
  CHECK(toml.find("phi_fit_ok = false") != std::string::npos);
  CHECK(toml.find("\nphi_0 = ") == std::string::npos);
  std::filesystem::remove_all(dir);
}
