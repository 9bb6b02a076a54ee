// `screwflow dem` through the real executable: files, formats, exit statuses, --resume.

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "cli/cli_runner.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/dem/output.hpp"

using namespace screwflow;
using namespace screwflow::testing;

namespace {
const std::string kCase = source_path("tests/dem/data/small.toml");

// A fresh scratch directory of this process (several test runs may share the machine).
std::filesystem::path scratch(const std::string& name) {
  return scratch_dir(name + "_" + std::to_string(::getpid()));
}
}  // namespace

TEST_CASE("screwflow dem writes summary.json, profiles.csv and walls.csv", "[dem][cli]") {
  const auto dir = scratch("cli_dem");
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
  CHECK(std::filesystem::exists(dir / "vtk" / "particles_000002000.vtp"));
  CHECK(slurp((dir / "walls.csv").string())
            .rfind("surface,coordinate_m,pressure_pa,pressure_stderr_pa,shear_pa,samples\n", 0) ==
        0);
  CHECK(slurp((dir / "profiles.csv").string())
            .rfind("r_m,solid_fraction,v_z_m_s,v_theta_m_s,pressure_pa\n", 0) == 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow dem --resume continues a stopped run to the same result", "[dem][cli]") {
  const auto a = scratch("cli_dem_a"), b = scratch("cli_dem_b");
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
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST_CASE("screwflow dem rejects bad input with status 2 and names the key", "[dem][cli]") {
  const auto dir = scratch("cli_dem_bad");
  const CliRun r = run_cli("dem " + kCase + " --out " + dir.string() + " --set dem.time_step=1.0");
  CHECK(r.status == 2);
  CHECK(r.err.find("dem.time_step") != std::string::npos);
  // --resume of a directory without a checkpoint, or of none at all, is bad input naming it.
  const CliRun q = run_cli("dem " + kCase + " --out " + dir.string() + " --resume " + dir.string());
  CHECK(q.status == 2);
  CHECK(q.err.find((dir / "checkpoint.bin").string()) != std::string::npos);
  const std::string missing = (dir / "no-such-run").string();
  const CliRun m = run_cli("dem " + kCase + " --out " + dir.string() + " --resume " + missing);
  CHECK(m.status == 2);
  CHECK(m.err.find(missing) != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow dem refuses absurd thread counts and particle counts with status 2",
          "[dem][cli]") {
  const auto dir = scratch("cli_dem_limits");
  const CliRun t = run_cli("dem " + kCase + " --out " + dir.string() + " --quiet --threads 100000");
  CHECK(t.status == 2);
  CHECK(t.err.find("--threads = 100000") != std::string::npos);
  CHECK(t.err.find(std::to_string(dem::kMaxThreads)) != std::string::npos);
  const CliRun p = run_cli("dem " + kCase + " --out " + dir.string() +
                           " --quiet --set dem.particle_diameter=1e-6");
  CHECK(p.status == 2);
  CHECK(p.err.find("dem.particle_diameter") != std::string::npos);
  CHECK(p.err.find(std::to_string(dem::kMaxParticles)) != std::string::npos);  // the limit
  CHECK(p.err.find("e+11 particles") != std::string::npos);                    // the count
  CHECK(std::count(p.err.begin(), p.err.end(), '\n') == 1);
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow dem refuses a corrupt or truncated checkpoint and resumes nothing",
          "[dem][cli]") {
  const auto dir = scratch("cli_dem_corrupt");
  const std::string out = dir.string();
  REQUIRE(run_cli("dem " + kCase + " --out " + out + " --quiet --stop-after-steps 1000").status ==
          0);
  const std::string ck = (dir / "checkpoint.bin").string();
  const std::string good = slurp(ck);
  REQUIRE(good.size() > 1000);
  auto put = [&](const std::string& bytes) {
    std::ofstream f(ck, std::ios::binary | std::ios::trunc);
    f << bytes;
  };
  auto resume = [&]() {
    return run_cli("dem " + kCase + " --out " + out + " --resume " + out + " --quiet");
  };
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x01);
  for (const std::string& bad : {flipped, good.substr(0, good.size() - 100)}) {
    put(bad);
    const CliRun r = resume();
    CHECK(r.status == 2);
    CHECK(r.err.find(ck) != std::string::npos);
    CHECK(r.err.find("checkpoint") != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    // Nothing resumed: no results, and the checkpoint is as it was.
    CHECK(!std::filesystem::exists(dir / "summary.json"));
    CHECK(slurp(ck) == bad);
  }
  // Into a new output directory: refused the same, and the directory is not left behind.
  const std::string fresh = (dir / "fresh").string();
  const CliRun f = run_cli("dem " + kCase + " --out " + fresh + " --resume " + out + " --quiet");
  CHECK(f.status == 2);
  CHECK(!std::filesystem::exists(fresh));
  // The intact checkpoint resumes; on another thread count it is refused, naming both.
  put(good);
  const CliRun two =
      run_cli("dem " + kCase + " --out " + out + " --resume " + out + " --quiet --threads 2");
  CHECK(two.status == 2);
  CHECK(two.err.find("threads = 2") != std::string::npos);
  CHECK(two.err.find("the 1 thread(s)") != std::string::npos);
  CHECK(resume().status == 0);
  CHECK(std::filesystem::exists(dir / "summary.json"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow dem takes a lock in its output directory and keeps other runs' results",
          "[dem][cli]") {
  const auto dir = scratch("cli_dem_lock");
  const std::string out = dir.string();
  const std::string quick = "dem " + kCase + " --out " + out + " --quiet --stop-after-steps 200";
  {
    // Another process holds the lock: refused, nothing written.
    const int fd = ::open((dir / "dem.lock").c_str(), O_RDWR | O_CREAT, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(::flock(fd, LOCK_EX | LOCK_NB) == 0);
    const CliRun r = run_cli(quick);
    CHECK(r.status == 2);
    CHECK(r.err.find("another screwflow dem") != std::string::npos);
    CHECK(r.err.find((dir / "dem.lock").string()) != std::string::npos);
    CHECK(!std::filesystem::exists(dir / "checkpoint.bin"));
    ::close(fd);
  }
  // The lock file left behind by a process that has ended does not block.
  REQUIRE(std::filesystem::exists(dir / "dem.lock"));
  REQUIRE(run_cli(quick).status == 0);
  REQUIRE(std::filesystem::exists(dir / "checkpoint.bin"));
  // A directory holding another run's files is refused ...
  const CliRun again = run_cli(quick);
  CHECK(again.status == 2);
  CHECK(again.err.find("--force") != std::string::npos);
  CHECK(again.err.find("checkpoint.bin") != std::string::npos);
  // ... unless continued with --resume (the same run) or replaced with --force.
  CHECK(run_cli("dem " + kCase + " --out " + out + " --quiet --resume " + out +
                " --stop-after-steps 400")
            .status == 0);
  {
    std::ofstream old((dir / "summary.json").string());
    old << "{}\n";
  }
  const CliRun forced = run_cli(quick + " --force");
  CHECK(forced.status == 0);
  CHECK(!std::filesystem::exists(dir / "summary.json"));
  CHECK(std::filesystem::exists(dir / "checkpoint.bin"));
  // A run started in a directory removes an old completion marker first: stopped again, the
  // directory holds an unfinished run.
  {
    std::ofstream old((dir / "summary.json").string());
    old << "{}\n";
  }
  CHECK(run_cli("dem " + kCase + " --out " + out + " --quiet --resume " + out +
                " --stop-after-steps 600")
            .status == 0);
  CHECK(!std::filesystem::exists(dir / "summary.json"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow dem: SIGHUP checkpoints and exits like SIGINT", "[dem][cli]") {
  const auto dir = scratch("cli_dem_hup");
  const std::string out = (dir / "run").string();
  // A long schedule, interrupted as soon as the run holds its lock (its handlers are in place).
  const std::string script = std::string(SCREWFLOW_CLI) + " dem " + kCase + " --out " + out +
                             " --quiet --set dem.turns_average=50 2>" + (dir / "err").string() +
                             " & p=$!; i=0; " + "while [ ! -e " + out +
                             "/dem.lock ] && [ $i -lt 400 ]; do sleep 0.02; i=$((i+1)); done; " +
                             "kill -HUP $p; wait $p; echo $? >" + (dir / "status").string();
  REQUIRE(std::system(("sh -c '" + script + "'").c_str()) == 0);
  const std::string err = slurp((dir / "err").string());
  INFO(err);
  CHECK(std::stoi(slurp((dir / "status").string())) == 129);
  CHECK(err.find("interrupted") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "run" / "checkpoint.bin"));
  CHECK(!std::filesystem::exists(dir / "run" / "summary.json"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow dem: a result that cannot be written is status 1 and no completion marker",
          "[dem][cli]") {
  const auto dir = scratch("cli_dem_full");
  const std::string out = (dir / "run").string();
  // A file size limit of 1 KiB (SIGXFSZ ignored: writes then fail with EFBIG, as on a full disk):
  // profiles.csv fits, walls.csv does not.
  const std::string script = "trap \"\" XFSZ; ulimit -f 1; exec " + std::string(SCREWFLOW_CLI) +
                             " dem " + kCase + " --out " + out +
                             " --quiet --set dem.turns_average=0.05 >" + (dir / "out").string() +
                             " 2>" + (dir / "err").string();
  const int raw = std::system(("sh -c '" + script + "'").c_str());
  const std::string err = slurp((dir / "err").string());
  INFO(err);
  CHECK(WIFEXITED(raw));
  CHECK(WEXITSTATUS(raw) == 1);
  CHECK(err.find("walls.csv") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "run" / "profiles.csv"));
  CHECK(!std::filesystem::exists(dir / "run" / "summary.json"));
  // Nothing temporary is left beside the results.
  for (const auto& e : std::filesystem::directory_iterator(dir / "run"))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow dem accepts a fraction of a turn", "[dem][cli]") {
  const auto dir = scratch("cli_dem_fraction");
  const CliRun r = run_cli("dem " + kCase + " --out " + dir.string() +
                           " --quiet --set dem.turns_startup=0.05 --set dem.turns_average=0.05");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const dem::DemSummary s = dem::read_dem_summary(dir.string());
  CHECK(s.samples == 10);  // one every 1/200 turn
  std::filesystem::remove_all(dir);
}

TEST_CASE("screwflow export-liggghts accepts a fraction of a turn as the DEM does", "[dem][cli]") {
  const auto dir = scratch("cli_dem_export_fraction");
  const std::string out = (dir / "deck").string();
  const CliRun r = run_cli("export-liggghts " + kCase + " --out " + out +
                           " --set dem.turns_startup=0.05 --set dem.turns_average=0.1");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::string deck = slurp(out + "/in.screwflow");
  std::smatch m;
  REQUIRE(std::regex_search(
      deck, m,
      std::regex(R"(\((\d+) steps per turn\): (\d+) start-up steps, then (\d+) averaging)")));
  const double per_turn = std::stod(m[1]);
  CHECK(std::stoll(m[2]) == std::llround(0.05 * per_turn));
  CHECK(std::stoll(m[3]) == std::llround(0.1 * per_turn));
  std::filesystem::remove_all(dir);
}

namespace {

// The JSON text good with the first value of "key" replaced by value (the text up to the next
// ',', newline or '}'); the key must be there.
std::string with_value(const std::string& good, const std::string& key, const std::string& value) {
  const auto at = good.find("\"" + key + "\":");
  REQUIRE(at != std::string::npos);
  const auto begin = good.find(':', at) + 1;
  const auto end = good.find_first_of(",\n}", begin);
  return good.substr(0, begin) + " " + value + good.substr(end);
}

// Writes the outputs of a run with result r into dir and returns the text of its summary.json.
std::string written_summary(const dem::DemResult& r, const std::string& dir) {
  dem::write_dem_outputs(r, dir);
  return slurp(dir + "/summary.json");
}

}  // namespace

// summary.json is read back by validate and by --replicas --resume: a file padded with NUL bytes
// (nlohmann's lexer takes a NUL for the end of input) or followed by junk, and counts that do not
// fit their type, are bad input naming the file and the rule.
TEST_CASE("read_dem_summary refuses trailing NULs, trailing junk and absurd counts",
          "[dem][output][hostile]") {
  TempDir tmp("dem_summary");
  const std::string dir = tmp.path.string();
  dem::DemResult r;
  r.summary.particles = 12;
  r.summary.threads = 1;
  const std::string good = written_summary(r, dir);
  const std::string path = dir + "/summary.json";
  REQUIRE(dem::read_dem_summary(dir).particles == 12);
  const auto refused = [&](const std::string& text, const std::string& rule) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
    INFO(rule);
    CHECK_THROWS_AS(dem::read_dem_summary(dir), InputError);
    CHECK_THROWS_WITH(dem::read_dem_summary(dir), Catch::Contains(path) && Catch::Contains(rule));
  };
  refused(good + std::string(8, '\0'), "NUL byte");
  refused(good + "junk", "not valid JSON");
  refused(good + "{}", "not valid JSON");
  refused("", "not valid JSON");
  refused("[1, 2]", "one JSON object");
  const auto with = [&](const std::string& key, const std::string& value) {
    return with_value(good, key, value);
  };
  refused(with("particles", "1e300"), "whole number");
  refused(with("particles", "-3"), "whole number");
  refused(with("threads", "2.5"), "whole number");
  refused(with("steps", "1e400"), "not valid JSON");  // nlohmann's own overflow
  refused(with("particles", "\"many\""), "must be a number");
  refused(with("seed", "-1"), "seed");
  // Trailing white space is JSON's own and is read.
  std::ofstream(path, std::ios::binary | std::ios::trunc) << good << "\n  \n";
  CHECK(dem::read_dem_summary(dir).particles == 12);
}

// Finite numbers far outside any run (V_a/(omega r_b) = -1e308 was printed by validate as a ratio of
// -inf, a moment of 1e308 overflowed its residual) are refused naming the key and the range.
TEST_CASE("read_dem_summary refuses numbers outside any run's range", "[dem][output][hostile]") {
  TempDir tmp("dem_summary_range");
  const std::string dir = tmp.path.string();
  dem::DemResult r;
  r.summary.speed_rad_s = 20;
  r.summary.scaled_axial_velocity = 0.3;
  const std::string good = written_summary(r, dir);
  const std::string path = dir + "/summary.json";
  REQUIRE(dem::read_dem_summary(dir).speed_rad_s == 20);
  for (const auto& [key, value] :
       {std::pair<std::string, std::string>{"scaled_axial_velocity", "-1e308"},
        {"scaled_axial_velocity_stderr", "-1"},
        {"speed_rad_s", "1e308"},
        {"solid_fraction", "2"},
        {"phi_b_deg", "1e5"},
        {"pb0", "1e308"},
        {"barrel", "-5"}}) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << with_value(good, key, value);
    INFO(key << " = " << value);
    CHECK_THROWS_WITH(dem::read_dem_summary(dir), Catch::Contains(path) && Catch::Contains(key) &&
                                                      Catch::Contains("must be in"));
  }
}

// --resume takes the checkpoint's directory or the file itself; the file in --out was refused as
// "the results of another run".
TEST_CASE("screwflow dem --resume DIR/checkpoint.bin continues the run in DIR", "[dem][cli]") {
  TempDir tmp("dem_resume_file");
  const std::string out = (tmp.path / "run").string();
  REQUIRE(run_cli("dem " + kCase + " --out " + out + " --quiet --stop-after-steps 100").status ==
          0);
  const CliRun r = run_cli("dem " + kCase + " --out " + out + " --resume " + out +
                           "/checkpoint.bin --quiet --stop-after-steps 200");
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(r.err.find("stopped at step 200") != std::string::npos);
}
