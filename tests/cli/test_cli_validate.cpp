// screwflow validate's outputs: never over the campaign it reads, and no numbers for a prediction
// that did not solve, in the table or in the JSON.

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

using namespace screwflow::testing;
namespace fs = std::filesystem;

TEST_CASE("validate refuses a report over the campaign's own files", "[cli][validate]") {
  // validate camp --out camp/datasets.toml replaced the campaign's settings with its report.
  const auto dir = scratch_dir("validate_own_input");
  copy_campaign(dir);
  const std::string settings = slurp((dir / "datasets.toml").string());
  const std::string summary = slurp((dir / "pd3_mu0.3" / "summary.json").string());
  const std::string data = (dir / "pd3_mu0.3").string();
  for (const std::string& option :
       {" --out " + (dir / "datasets.toml").string(), " --out " + data + "/summary.json",
        " --out " + data + "/report.json", " --plot " + data + "/figure.svg"}) {
    const CliRun r = run_cli("validate " + dir.string() + option);
    INFO(option << ": " << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.rfind("screwflow: bad input: ", 0) == 0);
  }
  CHECK(slurp((dir / "datasets.toml").string()) == settings);
  CHECK(slurp((dir / "pd3_mu0.3" / "summary.json").string()) == summary);
  CHECK_FALSE(fs::exists(dir / "pd3_mu0.3" / "report.json"));
  CHECK_FALSE(fs::exists(dir / "pd3_mu0.3" / "figure.svg"));
  // Beside the datasets (the campaign's own validate.json) is fine.
  const CliRun ok = run_cli("validate " + dir.string() + " --out " + (dir / "v.json").string());
  CHECK((ok.status == 0 || ok.status == 1));  // 1: a case fails its tolerance, as documented
  CHECK(fs::exists(dir / "v.json"));
}

TEST_CASE("validate --json gives null, not 0, for a prediction that did not solve",
          "[cli][validate]") {
  const auto dir = scratch_dir("validate_json_failed");
  copy_campaign(dir);
  std::ofstream(dir / "pd3_mu0.3" / "walls.csv") << "\x01garbage\n";
  const CliRun r = run_cli("validate " + dir.string() + " --json");
  INFO(r.err);
  REQUIRE((r.status == 0 || r.status == 1));
  const auto j = nlohmann::json::parse(r.out);
  int failed = 0;
  for (const auto& c : j.at("cases"))
    for (const auto& [key, m] : c.at("model").items()) {
      const std::string status = m.at("status");
      if (status == "converged" || status == "stick") {
        CHECK(m.at("scaled_axial_velocity").is_number());
      } else {
        ++failed;
        CHECK(m.at("scaled_axial_velocity").is_null());
        CHECK(m.at("relative_error").is_null());
      }
    }
  CHECK(failed >= 1);
}
