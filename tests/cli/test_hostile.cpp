// Hostile and unlucky use of the real command line: names that try to run commands, outputs onto
// FIFOs, devices, symlinks, directories and sockets, unbounded inputs, a full stdout, a full disk,
// a gnuplot that dies early. Each expects exit status 2 (bad input) or 1 (could not compute or
// write), one line on stderr, no partial file and nothing left in the temporary directory.

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

using namespace screwflow::testing;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// A shell word.
std::string q(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

int sh(const std::string& cmd) {
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

const std::string kCli = SCREWFLOW_CLI;

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A bundled case with its name line replaced by name_line (TOML text).
std::string bundled(const std::string& file, const std::string& name_line) {
  std::string text = slurp(source_path("cases/" + file));
  std::string out = name_line + "\n";
  std::size_t at = 0;
  while (at < text.size()) {
    const auto nl = text.find('\n', at);
    const std::string line = text.substr(at, nl == std::string::npos ? nl : nl - at + 1);
    if (line.rfind("name", 0) != 0) out += line;
    if (nl == std::string::npos) break;
    at = nl + 1;
  }
  return out;
}

// A tiny exported deck in dir/deck (no LIGGGHTS run) and the path of the particle dump that
// import-liggghts reads first, for tests that write that dump themselves.
struct ExportedDeck {
  std::string deck, dump;
};
ExportedDeck export_small_deck(const fs::path& dir) {
  write(dir / "d.toml", bundled("paper_pd2.toml", "name = \"d\"") +
                            "[dem]\nparticle_diameter = 0.004\nturns_average = 1\n");
  ExportedDeck e;
  e.deck = (dir / "deck").string();
  REQUIRE(run_cli("export-liggghts " + (dir / "d.toml").string() + " --out " + e.deck +
                  " --fill-steps 10 --settle-steps 10 --run-steps 20")
              .status == 0);
  const auto meta = nlohmann::json::parse(slurp(e.deck + "/screwflow_export.json"));
  e.dump = e.deck + "/post/particles_" +
           std::to_string(meta["average_start_step"].get<long long>()) + ".dump";
  return e;
}

bool have_gnuplot() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

// Names in the directory (to show that nothing was left behind).
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

std::set<std::string> gnuplot_leftovers() {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path())) {
    const std::string n = e.path().filename().string();
    if (n.rfind("screwflow_gnuplot_", 0) == 0 || n.rfind("screwflow_plot_", 0) == 0) out.insert(n);
  }
  return out;
}

// A gnuplot stand-in script.
std::string stand_in(const fs::path& dir, const std::string& name, const std::string& body) {
  const fs::path p = dir / name;
  write(p, "#!/bin/sh\n" + body + "\n");
  fs::permissions(p, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                         fs::perms::others_read | fs::perms::others_exec);
  return p.string();
}

CliRun run_with_gnuplot(const std::string& exe, const std::string& args) {
  ::setenv("SCREWFLOW_GNUPLOT", exe.c_str(), 1);
  CliRun r = run_cli(args);
  ::unsetenv("SCREWFLOW_GNUPLOT");
  return r;
}

}  // namespace

TEST_CASE("HostileNamesRunNothingInAnyWriter", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_names");
  const fs::path flag = dir / "F";
  // Each tries to create F: gnuplot backquotes, a quote that ends a string, a shell, a macro.
  const std::vector<std::string> names = {
      "x`touch " + flag.string() + "`y",
      "a' . system('touch " + flag.string() + "') . 'b",
      "a\\\" . system(\\\"touch " + flag.string() + "\\\") . \\\"b",
      "$(touch " + flag.string() + ") @x ${y}",
  };
  const bool gp = have_gnuplot();
  if (!gp) WARN("gnuplot is not installed: the --plot writers are skipped (the --script one runs)");
  for (const auto& name : names) {
    INFO(name);
    // The name as a TOML literal string needs no escapes except for the one with a quote.
    const std::string line = "name = \"" + name + "\"";
    write(dir / "s.toml", bundled("paper_pd2.toml", line));
    write(dir / "c.toml", bundled("conveyor_backpressure.toml", line));
    write(dir / "d.toml", bundled("paper_pd2.toml", line) +
                              "[dem]\nparticle_diameter = 0.004\nturns_average = 1\n");
    // Loads (the name is printable) ...
    const CliRun load = run_cli("solve " + (dir / "s.toml").string() + " --json");
    INFO(load.err);
    REQUIRE(load.status == 0);
    if (gp) {
      const CliRun sweep =
          run_cli("sweep " + (dir / "s.toml").string() +
                  " --param geometry.pitch_ratio --from 1 --to 3 --points 3 "
                  "--csv " +
                  (dir / "s.csv").string() + " --plot " + (dir / "s.svg").string());
      INFO(sweep.err);
      CHECK(sweep.status == 0);
      CHECK(fs::exists(dir / "s.svg"));
      const CliRun ch = run_cli("characteristic " + (dir / "c.toml").string() +
                                " --outlet-pressure 2000:4000:3 --csv " + (dir / "c.csv").string() +
                                " --plot " + (dir / "c.svg").string());
      INFO(ch.err);
      CHECK(ch.status == 0);
      CHECK(fs::exists(dir / "c.svg"));
    }
    const CliRun script = run_cli(
        "characteristic " + (dir / "c.toml").string() + " --outlet-pressure 2000:4000:3 --csv " +
        (dir / "c.csv").string() + " --script " + (dir / "c.gp").string());
    CHECK(script.status == 0);
    if (gp)  // the script as a user would run it
      sh("cd " + q(dir.string()) + " && (echo \"set terminal dumb; set output '/dev/null'\"; cat " +
         "c.gp) | gnuplot >/dev/null 2>&1");
    const CliRun deck =
        run_cli("export-liggghts " + (dir / "d.toml").string() + " --out " +
                (dir / "deck").string() + " --fill-steps 10 --settle-steps 10 --run-steps 20");
    INFO(deck.err);
    CHECK(deck.status == 0);
    // In the deck the name only appears in comments and the data file's title line.
    std::ifstream in(dir / "deck" / "in.screwflow");
    for (std::string l; std::getline(in, l);) {
      INFO(l);
      CHECK(l.rfind("shell", 0) != 0);
      if (l.find("touch") != std::string::npos) CHECK(l.rfind("#", 0) == 0);
    }
    fs::remove_all(dir / "deck");
    CHECK_FALSE(fs::exists(flag));
  }
}

TEST_CASE("NamesWithControlCharactersAreBadInput", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_control");
  for (const std::string esc : {"\\n", "\\t", "\\u001b", "\\u007f", "\\u2028"}) {
    INFO(esc);
    write(dir / "n.toml", bundled("paper_pd2.toml", "name = \"t" + esc + "shell touch F\""));
    for (const std::string cmd : {"solve", "export-liggghts"}) {
      const CliRun r =
          run_cli(cmd + " " + (dir / "n.toml").string() + " --out " + (dir / "out").string());
      INFO(r.err);
      CHECK(r.status == 2);
      CHECK(lines(r.err) == 1);
      CHECK_THAT(r.err, Catch::StartsWith("screwflow: bad input:"));
      CHECK_THAT(r.err, Catch::Contains("name") && Catch::Contains("control characters"));
      CHECK_FALSE(fs::exists(dir / "out"));
    }
  }
  // Too long: the documented limit is 200 bytes.
  write(dir / "n.toml", bundled("paper_pd2.toml", "name = \"" + std::string(201, 'x') + "\""));
  const CliRun r = run_cli("solve " + (dir / "n.toml").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("at most 200 bytes"));
  write(dir / "n.toml", bundled("paper_pd2.toml", "name = \"" + std::string(200, 'x') + "\""));
  CHECK(run_cli("solve " + (dir / "n.toml").string()).status == 0);
}

TEST_CASE("OutputsOntoFifosDevicesSymlinksDirectoriesAndSockets", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_targets");
  const std::string c = source_path("cases/paper_pd2.toml");
  const CliRun ref = run_cli("solve " + c + " --json");
  REQUIRE(ref.status == 0);
  const auto expected = nlohmann::json::parse(ref.out);

  // A FIFO is written through, like stdout, and stays a FIFO.
  const fs::path fifo = dir / "fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  const fs::path got = dir / "got.json";
  const int st =
      sh("cat " + q(fifo.string()) + " > " + q(got.string()) + " & " + q(kCli) + " solve " + q(c) +
         " --out " + q(fifo.string()) + " >/dev/null 2>&1; rc=$?; wait; exit $rc");
  CHECK(st == 0);
  struct stat sb {};
  REQUIRE(::lstat(fifo.c_str(), &sb) == 0);
  CHECK(S_ISFIFO(sb.st_mode));
  CHECK(nlohmann::json::parse(slurp(got.string()))["phi_b_deg"] == expected["phi_b_deg"]);

  // A character device (a null device made here, never the real /dev) is written through.
  if (::geteuid() == 0) {
    const fs::path null = dir / "null";
    REQUIRE(::mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0);
    const CliRun r = run_cli("solve " + c + " --out " + null.string());
    INFO(r.err);
    CHECK(r.status == 0);
    REQUIRE(::lstat(null.c_str(), &sb) == 0);
    CHECK(S_ISCHR(sb.st_mode));
    const CliRun s =
        run_cli("sweep " + c + " --param geometry.pitch_ratio --from 1 --to 2 --points 2 --csv " +
                null.string());
    CHECK(s.status == 0);
    REQUIRE(::lstat(null.c_str(), &sb) == 0);
    CHECK(S_ISCHR(sb.st_mode));
    if (have_gnuplot()) {
      const CliRun p =
          run_cli("sweep " + c + " --param geometry.pitch_ratio --from 1 --to 2 --points 2 --csv " +
                  (dir / "s.csv").string() + " --plot " + null.string() + ".svg");
      // null.svg does not exist: a regular file is made; the device itself stays.
      CHECK(p.status == 0);
    }
  } else {
    WARN("not running as root: the device-node part is skipped (mknod needs root)");
  }

  // A symlink is followed: the file it points to is replaced, the link stays.
  write(dir / "real.json", "old");
  fs::create_symlink("real.json", dir / "link.json");
  CHECK(run_cli("solve " + c + " --out " + (dir / "link.json").string()).status == 0);
  CHECK(fs::is_symlink(dir / "link.json"));
  CHECK(nlohmann::json::parse(slurp((dir / "real.json").string()))["phi_b_deg"] ==
        expected["phi_b_deg"]);
  // /dev/stdout (and /proc/self/fd/1) of a pipe links to 'pipe:[N]': written through, not refused.
  for (const char* name : {"/dev/stdout", "/proc/self/fd/1"}) {
    const fs::path piped = dir / "piped.json", rc = dir / "rc";
    sh("( " + q(kCli) + " solve " + q(c) + " --out " + name + " 2>/dev/null; echo $? > " +
       q(rc.string()) + " ) | cat > " + q(piped.string()));
    INFO(name);
    CHECK(slurp(rc.string()) == "0\n");
    // The result, then solve's own summary line on the same standard output.
    const std::string text = slurp(piped.string());
    const auto end = text.find("\n}\n");
    REQUIRE(end != std::string::npos);
    CHECK(nlohmann::json::parse(text.substr(0, end + 2))["phi_b_deg"] == expected["phi_b_deg"]);
    fs::remove(piped);
    fs::remove(rc);
  }
  // A dangling one creates its target.
  fs::create_symlink("made.json", dir / "dangling.json");
  CHECK(run_cli("solve " + c + " --out " + (dir / "dangling.json").string()).status == 0);
  CHECK(fs::is_regular_file(dir / "made.json"));

  // Refused with exit 2, before any work: a directory, a socket, a symlink loop.
  fs::create_directory(dir / "adir");
  const fs::path sock = dir / "sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  REQUIRE(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0);
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  struct Refused {
    fs::path target;
    const char* needle;
  };
  for (const Refused& t : {Refused{dir / "adir", "is a directory"}, Refused{sock, "socket"},
                           Refused{dir / "loop_a", "symbolic links"}}) {
    for (const std::string& args :
         {"solve " + c + " --out ", "sweep " + c +
                                        " --param geometry.pitch_ratio --from 1 --to 2 --points "
                                        "2 --csv "}) {
      const CliRun r = run_cli(args + t.target.string());
      INFO(args << t.target);
      INFO(r.err);
      CHECK(r.status == 2);
      CHECK(lines(r.err) == 1);
      CHECK_THAT(r.err, Catch::StartsWith("screwflow: bad input:") && Catch::Contains(t.needle));
      CHECK(r.out.empty());
    }
  }
  ::close(fd);
  CHECK(fs::is_directory(dir / "adir"));
  CHECK(fs::is_empty(dir / "adir"));
  // Nothing else appeared (no temporaries).
  const std::set<std::string> expected_names = {
      "fifo", "got.json", "real.json", "link.json", "dangling.json", "made.json", "adir",
      "sock", "loop_a",   "loop_b",    "null",      "null.svg",      "s.csv"};
  for (const auto& n : listing(dir)) {
    INFO(n);
    CHECK(expected_names.count(n) == 1);
  }
}

TEST_CASE("InputsThatAreNotRegularFilesOrTooLargeAreBadInput", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_inputs");
  const std::string c = source_path("cases/paper_pd2.toml");
  struct Bad {
    std::string path;
    const char* needle;
  };
  const fs::path fifo = dir / "fifo.toml";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  { std::ofstream big(dir / "big.toml"); }
  fs::resize_file(dir / "big.toml", (std::uintmax_t{16} << 20) + 1);  // sparse
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  const std::string long_path = dir.string() + "/" + std::string(300, 'x') + ".toml";
  const Bad bads[] = {
      {"/dev/zero", "device"},
      {fifo.string(), "FIFO"},
      {dir.string(), "directory"},
      {(dir / "big.toml").string(), "16 MiB"},
      {(dir / "loop_a").string(), "symbolic links"},
      {long_path, "too long"},
      {(dir / "none.toml").string(), "no such file"},
  };
  for (const Bad& b : bads) {
    INFO(b.path);
    const CliRun r = run_cli("solve " + b.path);
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Catch::StartsWith("screwflow: bad input:"));
    CHECK_THAT(r.err, Catch::Contains(b.path.substr(0, 40)));
    CHECK_THAT(r.err, Catch::Contains(b.needle, Catch::CaseSensitive::No));
  }
  // The case from standard input, with the same limit.
  const CliRun in = run_cli("solve - --json < " + c);
  REQUIRE(in.status == 0);
  CHECK(nlohmann::json::parse(in.out)["phi_b_deg"] ==
        nlohmann::json::parse(run_cli("solve " + c + " --json").out)["phi_b_deg"]);
  const CliRun flood = run_cli("solve - < /dev/zero");
  CHECK(flood.status == 2);
  CHECK_THAT(flood.err, Catch::Contains("stdin") && Catch::Contains("16 MiB"));
  // A prior that is a device or too large: bad input naming model.prior.
  for (const std::string& prior : {std::string("/dev/zero"), fifo.string()}) {
    const CliRun r =
        run_cli("solve " + c + " --set model.closure=least-squares --set model.prior=" + q(prior));
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains("model.prior"));
  }
}

TEST_CASE("LiggghtsDumpsBeyondTheLimitsAreBadInput", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_dumps");
  const ExportedDeck exported = export_small_deck(dir);
  const std::string &deck = exported.deck, &dump = exported.dump;
  // A dump claiming 10^12 atoms in a few bytes: refused before anything is allocated.
  write(dump,
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1000000000000\nITEM: BOX BOUNDS\nITEM: ATOMS id "
        "radius x y z vx vy vz omegax omegay omegaz f_force_wbarrel[1] f_force_wbarrel[2] "
        "f_force_wbarrel[3] f_force_wscrew[1] f_force_wscrew[2] f_force_wscrew[3] c_str[1] "
        "c_str[2] c_str[3] c_str[4] c_str[5] c_str[6]\n");
  const std::string import = "import-liggghts " + deck + " --case " + (dir / "d.toml").string() +
                             " --out " + (dir / "res").string();
  CliRun r = run_cli(import);
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("NUMBER OF ATOMS") && Catch::Contains("can hold"));
  // A dump beyond the 1 GiB data-file limit (sparse: nothing is written to disk).
  fs::resize_file(dump, (std::uintmax_t{1} << 30) + 1);
  r = run_cli(import);
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("1 GiB"));
  // A dump that is a FIFO does not block.
  fs::remove(dump);
  REQUIRE(::mkfifo(dump.c_str(), 0644) == 0);
  r = run_cli(import);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("FIFO"));
  CHECK_FALSE(fs::exists(dir / "res"));
}

TEST_CASE("AFullStdoutIsAFailedWrite", "[cli][hostile]") {
  if (!fs::exists("/dev/full")) {
    WARN("/dev/full is missing: skipped");
    return;
  }
  const auto dir = scratch_dir("hostile_full");
  const std::string c = source_path("cases/paper_pd2.toml");
  const std::string err = (dir / "err").string();
  for (const std::string& args :
       {"solve " + c, "solve " + c + " --json",
        "sweep " + c + " --param geometry.pitch_ratio --from 1 --to 2 --points 2",
        "export-liggghts " + c + " --set geometry.flight_thickness=0.002 --set " +
            "dem.particle_diameter=0.004 --out " + (dir / "deck").string() +
            " --fill-steps 10 --settle-steps 10 --run-steps 20"}) {
    INFO(args);
    const int st = sh(q(kCli) + " " + args + " > /dev/full 2> " + q(err));
    const std::string msg = slurp(err);
    INFO(msg);
    CHECK(st == 1);
    CHECK(lines(msg) == 1);
    CHECK_THAT(msg, Catch::StartsWith("screwflow: error:") && Catch::Contains("standard output"));
  }
}

TEST_CASE("AGnuplotThatDiesEarlyIsAFailureWithNothingLeft", "[cli][hostile]") {
  // Deterministic: the stand-ins exit at once, and the sweep's script (2000 points, about 100 kB
  // of inline data) is larger than a pipe buffer, so screwflow writes into a closed pipe.
  const auto dir = scratch_dir("hostile_gnuplot");
  const std::string c = source_path("cases/paper_pd2.toml");
  const auto before = gnuplot_leftovers();
  struct Stand {
    std::string exe, needle;
  };
  const Stand stands[] = {
      {stand_in(dir, "exit0.sh", "exit 0"), "before reading its whole script"},
      {stand_in(dir, "exit3.sh", "exit 3"), "exited with status 3"},
      {stand_in(dir, "kill.sh", "kill -9 $$"), "killed by signal 9"},
      {(dir / "missing").string(), "exited with status 127"},
  };
  for (const Stand& s : stands) {
    INFO(s.exe);
    const CliRun r = run_with_gnuplot(
        s.exe, "sweep " + c + " --param geometry.pitch_ratio --from 1 --to 3 --points 2000 --csv " +
                   (dir / "s.csv").string() + " --plot " + (dir / "s.svg").string());
    INFO(r.err);
    CHECK(r.status == 1);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Catch::StartsWith("screwflow: error: gnuplot failed to draw") &&
                          Catch::Contains(s.needle));
    CHECK_FALSE(fs::exists(dir / "s.svg"));
  }
  // A gnuplot that reads everything and writes a truncated image (as on a full disk).
  write(dir / "c.toml", bundled("conveyor_backpressure.toml", "name = \"c\""));
  const std::string trunc =
      stand_in(dir, "trunc.sh",
               "out=$(sed -n \"s/^set output '\\(.*\\)'$/\\1/p\")\nprintf '<svg><g>' > \"$out\"");
  const CliRun r =
      run_with_gnuplot(trunc, "characteristic " + (dir / "c.toml").string() +
                                  " --outlet-pressure 2000:4000:3 --csv " +
                                  (dir / "c.csv").string() + " --plot " + (dir / "c.svg").string());
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Contains("incomplete"));
  CHECK_FALSE(fs::exists(dir / "c.svg"));
  const std::set<std::string> expected = {"exit0.sh", "exit3.sh", "kill.sh", "trunc.sh",
                                          "s.csv",    "c.toml",   "c.csv"};
  CHECK(listing(dir) == expected);
  CHECK(gnuplot_leftovers() == before);
}

TEST_CASE("APlotLeavesNothingInTheTemporaryDirectory", "[cli][hostile]") {
  if (!have_gnuplot()) {
    WARN("gnuplot is not installed: skipped");
    return;
  }
  const auto dir = scratch_dir("hostile_plot_tmp");
  const auto before = gnuplot_leftovers();
  const CliRun r = run_cli("sweep " + source_path("cases/paper_pd2.toml") +
                           " --param geometry.pitch_ratio --from 1 --to 3 --points 5 --csv " +
                           (dir / "s.csv").string() + " --plot " + (dir / "s.png").string());
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(gnuplot_leftovers() == before);
  CHECK(listing(dir) == std::set<std::string>{"s.csv", "s.png"});
}

TEST_CASE("AFullDiskIsAFailedWriteWithNoPartialOutput", "[cli][hostile]") {
  if (::geteuid() != 0) {
    WARN("not running as root: the small tmpfs cannot be mounted; skipped");
    return;
  }
  const auto dir = scratch_dir("hostile_disk");
  const fs::path mnt = dir / "mnt";
  fs::create_directory(mnt);
  if (sh("mount -t tmpfs -o size=64k tmpfs " + q(mnt.string()) + " 2>/dev/null") != 0) {
    WARN("mounting a tmpfs is not permitted here: skipped");
    return;
  }
  struct Unmount {
    std::string path;
    ~Unmount() { sh("umount " + q(path) + " 2>/dev/null"); }
  } unmount{mnt.string()};
  const std::string c = source_path("cases/paper_pd2.toml");
  // Fill the disk, leaving a little room.
  sh("dd if=/dev/zero of=" + q((mnt / "filler").string()) + " bs=1k count=1000 2>/dev/null");
  const std::string sets =
      " --set geometry.flight_thickness=0.002 --set "
      "dem.particle_diameter=0.004";
  const std::vector<std::string> runs = {
      "solve " + c + " --out " + (mnt / "r.json").string(),
      "sweep " + c + " --param geometry.pitch_ratio --from 1 --to 3 --points 50 --csv " +
          (mnt / "s.csv").string(),
      "export-liggghts " + c + sets + " --out " + (mnt / "deck").string() +
          " --fill-steps 10 --settle-steps 10 --run-steps 20",
  };
  for (const auto& args : runs) {
    INFO(args);
    const CliRun r = run_cli(args);
    INFO(r.err);
    CHECK(r.status == 1);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Catch::StartsWith("screwflow: error:") &&
                          Catch::Contains("No space left on device"));
    CHECK(listing(mnt) == std::set<std::string>{"filler"});
  }
  if (have_gnuplot()) {
    // Room for the CSV but not the plot.
    sh("rm -f " + q((mnt / "filler").string()) +
       " && dd if=/dev/zero of=" + q((mnt / "filler").string()) + " bs=1k count=48 2>/dev/null");
    const CliRun r =
        run_cli("sweep " + c + " --param geometry.pitch_ratio --from 1 --to 3 --points 200 --csv " +
                (dir / "s.csv").string() + " --plot " + (mnt / "s.svg").string());
    INFO(r.err);
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Catch::Contains("s.svg"));
    CHECK(listing(mnt) == std::set<std::string>{"filler"});
  }
}

TEST_CASE("ExportLiggghtsWritesAWholeDirectoryOrNone", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_export");
  const std::string c = source_path("cases/paper_pd2.toml") +
                        " --set geometry.flight_thickness=0.002 --set dem.particle_diameter=0.004";
  const std::string opts = " --fill-steps 10 --settle-steps 10 --run-steps 20";
  const std::string deck = (dir / "deck").string();
  REQUIRE(run_cli("export-liggghts " + c + " --out " + deck + opts).status == 0);
  CHECK(listing(dir) == std::set<std::string>{"deck"});
  // An earlier deck is kept unless --force.
  const CliRun again = run_cli("export-liggghts " + c + " --out " + deck + opts);
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Catch::Contains("--force"));
  write(dir / "deck" / "post" / "mine.dump", "x");
  CHECK(run_cli("export-liggghts " + c + " --out " + deck + opts + " --force").status == 0);
  CHECK_FALSE(fs::exists(dir / "deck" / "post" / "mine.dump"));
  CHECK(fs::exists(dir / "deck" / "in.screwflow"));
  // A directory of other files is never replaced, not even with --force.
  fs::create_directory(dir / "home");
  write(dir / "home" / "precious", "x");
  CHECK(run_cli("export-liggghts " + c + " --out " + (dir / "home").string() + opts + " --force")
            .status == 2);
  CHECK(fs::exists(dir / "home" / "precious"));
  // A flight without thickness cannot be a closed STL solid: the key is named, exit 2.
  const CliRun thin =
      run_cli("export-liggghts " + source_path("cases/paper_pd2.toml") +
              " --set geometry.flight_thickness=0 --out " + (dir / "thin").string());
  CHECK(thin.status == 2);
  CHECK_THAT(thin.err, Catch::Contains("geometry.flight_thickness"));
  CHECK(listing(dir) == std::set<std::string>{"deck", "home"});
}

namespace {

// Exit status 2 with one line on stderr that names needle, nothing on stdout.
void expect_bad_input(const std::string& args, const std::string& needle) {
  INFO(args);
  const CliRun r = run_cli(args);
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(lines(r.err) == 1);
  CHECK_THAT(r.err, Catch::StartsWith("screwflow: bad input:"));
  CHECK_THAT(r.err, Catch::Contains(needle));
  CHECK(r.out.empty());
}

std::string dotted(int parts) {
  std::string s = "a";
  for (int k = 1; k < parts; ++k) s += ".a";
  return s;
}

}  // namespace

TEST_CASE("TomlKeysOfTensOfThousandsOfPartsAreBadInputNotACrash", "[cli][hostile]") {
  // The TOML parser recursed once a dotted part and overflowed the stack (a segfault, status
  // 139) on a table header or a key of 50000 parts.
  const auto dir = scratch_dir("hostile_toml_depth");
  const std::string good = slurp(source_path("cases/paper_pd2.toml"));
  write(dir / "header.toml", good + "[" + dotted(50000) + "]\n");
  write(dir / "key.toml", good + dotted(50000) + " = 1\n");
  for (const char* f : {"header.toml", "key.toml"})
    expect_bad_input("solve " + (dir / f).string(), "dotted parts");
  // 128 parts is TOML like any other (an unknown key), a dotted name in a string is no key.
  write(dir / "fine.toml", good + "[" + dotted(128) + "]\n");
  expect_bad_input("solve " + (dir / "fine.toml").string(), "is not a known key");
  write(dir / "string.toml", bundled("paper_pd2.toml", "name = \"" + dotted(500) + "\""));
  expect_bad_input("solve " + (dir / "string.toml").string(), "at most 200 bytes");
  // An override's key.
  expect_bad_input("solve " + source_path("cases/paper_pd2.toml") + " --set " + dotted(200) + "=1",
                   "dotted parts");
  // An override of 50000 parts: the message clips the key (it was a 100 KB line on stderr).
  const CliRun big =
      run_cli("solve " + source_path("cases/paper_pd2.toml") + " --set " + dotted(50000) + "=1");
  CHECK(big.status == 2);
  CHECK_THAT(big.err, Catch::Contains("dotted parts"));
  CHECK(big.err.size() < 400);
  // A file's key is named by its first 40 characters.
  expect_bad_input("solve " + (dir / "key.toml").string(), dotted(20) + "...");
  // The campaign settings of validate.
  fs::create_directory(dir / "campaign");
  write(dir / "campaign" / "datasets.toml", dotted(50000) + " = 1\n");
  expect_bad_input("validate " + (dir / "campaign").string(), "dotted parts");
}

TEST_CASE("RunTablesNestedTooDeeplyWithNulBytesOrKeysTwiceAreRefused", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_tables");
  const std::string c = source_path("cases/paper_pd2.toml");
  // A JSON row nested 100000 deep crashed the JSON parser (segfault): now that row is bad input.
  std::string deep;
  for (int k = 0; k < 100000; ++k) deep += "{\"a\":";
  deep += "1" + std::string(100000, '}');
  write(dir / "deep.jsonl", "{\"friction.barrel\": 0.3}\n" + deep + "\n");
  CliRun r = run_cli("batch " + c + " --table " + (dir / "deep.jsonl").string());
  INFO(r.err);
  CHECK(r.status == 1);  // one of the two rows is not solved
  CHECK(lines(r.err) == 1);
  REQUIRE(lines(r.out) == 2);
  const auto second = nlohmann::json::parse(r.out.substr(r.out.find('\n') + 1));
  CHECK(second["status"] == "bad input");
  CHECK_THAT(second["message"].get<std::string>(), Catch::Contains("nested deeper"));
  // A key given twice in a row, or a column twice in the header: the last one silently won.
  write(dir / "twice.jsonl", "{\"friction.barrel\": 0.3, \"friction.barrel\": 0.4}\n");
  r = run_cli("batch " + c + " --table " + (dir / "twice.jsonl").string());
  CHECK(r.status == 1);
  CHECK_THAT(nlohmann::json::parse(r.out)["message"].get<std::string>(),
             Catch::Contains("appears twice"));
  write(dir / "twice.csv", "friction.barrel,friction.barrel\n0.3,0.4\n");
  expect_bad_input("batch " + c + " --table " + (dir / "twice.csv").string(), "appears twice");
  // A NUL byte was dropped from the cell ("0.3\0" ran as 0.3).
  write(dir / "nul.csv", std::string("friction.barrel\n0.3\0\n", 21));
  expect_bad_input("batch " + c + " --table " + (dir / "nul.csv").string(), "NUL byte");
  // A spreadsheet's byte order mark is not part of the first key.
  write(dir / "bom.csv",
        "\xEF\xBB\xBF"
        "friction.barrel\r\n0.3\r\n");
  r = run_cli("batch " + c + " --table " + (dir / "bom.csv").string());
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(nlohmann::json::parse(r.out)["case"]["friction"]["barrel"] == 0.3);
}

TEST_CASE("NumbersAtTheEdgesOfTheDoubleRangeAreValuesOrBadInput", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_numbers");
  const std::string c = source_path("cases/paper_pd2.toml");
  // A subnormal sweep end was "error: stod" (exit 1): it is a value.
  const CliRun sub =
      run_cli("sweep " + c + " --param friction.barrel --from 1e-310 --to 0.5 --points 2");
  INFO(sub.err);
  CHECK(sub.status == 0);
  CHECK(lines(sub.out) == 3);
  // An infinite constraint was accepted and the report then refused its own number (exit 1).
  expect_bad_input("optimize " + c + " --max-power inf --set operation.barrel_pressure=1000",
                   "--max-power");
  expect_bad_input("optimize " + c + " --min-discharge inf", "--min-discharge");
  expect_bad_input("optimize " + c + " --xtol inf", "--xtol");
  // --bounds: a subnormal bound was "must be a number"; "=LO,HI" (no name) was taken.
  const CliRun tiny =
      run_cli("optimize " + c + " --vary friction.shaft --bounds 1e-310,0.5 --json");
  INFO(tiny.err);
  CHECK(tiny.status == 0);
  expect_bad_input("optimize " + c + " --bounds =1,2", "must be LO,HI or VAR=LO,HI");
  // dem: checkpoint intervals and stops that mean nothing were taken (nan, -1, -2).
  const std::string small = source_path("tests/dem/data/small.toml");
  const std::string out = " --out " + (dir / "dem").string();
  for (const char* v : {"nan", "inf", "-1"})
    expect_bad_input("dem " + small + out + " --checkpoint-every " + v, "--checkpoint-every");
  expect_bad_input("dem " + small + out + " --stop-after-steps -2", "--stop-after-steps");
  // export-liggghts: a chord tolerance of 1e-9 m meshed for minutes into more than 10 GB; nan
  // was taken as the default.
  for (const char* v : {"1e-9", "1e-308", "nan", "-1"})
    expect_bad_input("export-liggghts " + small + " --out " + (dir / "deck").string() +
                         " --chord-tolerance " + v,
                     "--chord-tolerance");
  CHECK(listing(dir).empty());
}

TEST_CASE("RheometryStrainsStepCountsAndResumedRowsAreChecked", "[cli][hostile]") {
  const auto dir = scratch_dir("hostile_rheometry");
  const std::string c = source_path("tests/dem/data/small.toml");
  const std::string out = (dir / "r").string();
  const std::string quick =
      " --replicas 1 --points 0.1 --no-wall --particles 100 --pressure 428 --transient-strain 0.2 "
      "--average-strain 0.2 --quiet --out " +
      out;
  // A strain of inf or 1e308 overflowed the step count (exit 1 with nothing on stderr, or exit 0
  // after ten steps); 2^31 ran for days; I = 1e-308 needed infinitely many steps.
  for (const char* bad : {" --transient-strain inf", " --transient-strain 2147483648",
                          " --average-strain 1e308", " --average-strain nan"})
    expect_bad_input("rheometry " + c + quick + bad, "strain");
  expect_bad_input("rheometry " + c + quick + " --points 1e-308", "time steps a cell");
  expect_bad_input("rheometry " + c + " --no-bulk --wall-points 1e-308 --out " + out,
                   "--wall-points");
  CHECK_FALSE(fs::exists(out));
  // A failed cell: exit 1 and a line that says so (there was none under --quiet).
  // (A tangential spring of 1e308 k_n did it; that is bad input now.)
  CliRun r = run_cli("rheometry " + c + quick +
                     " --set dem.particle_friction=1e308 --set dem.time_step_fraction=0.5");
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK(lines(r.err) == 1);
  CHECK_THAT(r.err, Catch::StartsWith("screwflow: error: rheometry: 1 of 1 cells failed"));
  fs::remove_all(out);
  // --resume with a corrupted points.csv: bad input naming the column (an unparsable seed was
  // "error: stoull", exit 1; a nan in a completed row was averaged in).
  REQUIRE(run_cli("rheometry " + c + quick).status == 0);
  const std::string csv = slurp(out + "/points.csv");
  const auto row = csv.find('\n') + 1;
  const std::string header = csv.substr(0, row);
  std::vector<std::string> cells;
  {
    std::stringstream ss(csv.substr(row, csv.find('\n', row) - row));
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  }
  REQUIRE(cells.size() > 8);
  REQUIRE(cells[6] == "completed");
  // The first row with cell k replaced by text.
  const auto with = [&](std::size_t k, const std::string& text) {
    std::string line;
    for (std::size_t q = 0; q < cells.size(); ++q)
      line += (q ? "," : "") + (q == k ? text : cells[q]);
    return header + line + "\n";
  };
  const struct {
    std::string text, column;
  } corrupt[] = {
      {with(5, "x"), "seed"},   // the seed column
      {with(5, "-5"), "seed"},  //
      {with(4, "1e300"), "replica"},
      {with(8, "nan"), "I_se"},
  };
  for (const auto& k : corrupt) {
    write(out + "/points.csv", k.text);
    expect_bad_input("rheometry " + c + quick + " --resume", "column " + k.column);
  }
}

TEST_CASE("OutputDirectoriesOntoOrUnderAFileAreBadInput", "[cli][hostile]") {
  // rheometry --out FILE and dem / rheometry --out FILE/sub were 'error: cannot create' (exit 1,
  // as if the disk had failed) while export-liggghts and import-liggghts called them bad input.
  const auto dir = scratch_dir("hostile_out_dirs");
  write(dir / "file", "x");
  const std::string c = source_path("tests/dem/data/small.toml");
  const std::string rheo =
      "rheometry " + c +
      " --replicas 1 --points 0.1 --no-wall --particles 100 --pressure 428 --transient-strain 0.2 "
      "--average-strain 0.2 --quiet --out ";
  const std::string dem = "dem " + c + " --set dem.turns_average=0.05 --quiet --out ";
  for (const std::string& target : {(dir / "file").string(), (dir / "file" / "sub").string()}) {
    expect_bad_input(rheo + target, target);
    expect_bad_input(dem + target, target);
  }
  CHECK(slurp((dir / "file").string()) == "x");
  CHECK(listing(dir) == std::set<std::string>{"file"});
}

TEST_CASE("StandardInputAndOutputWhereTheyCannotBe", "[cli][hostile]") {
  // --out - made a directory named '-' holding the results (import-liggghts, dem, rheometry,
  // export-liggghts): '-' is standard output everywhere else.
  const auto dir = scratch_dir("hostile_dash");
  const std::string c = source_path("tests/dem/data/small.toml");
  const std::string in_dir = "cd " + q(dir.string()) + " && " + kCli + " ";
  for (const std::string& cmd :
       {"dem " + c + " --quiet --out -", "rheometry " + c + " --no-wall --points 0.1 --out -",
        "export-liggghts " + c + " --out -",
        "import-liggghts " + dir.string() + " --case " + c + " --out -"}) {
    INFO(cmd);
    const int status = sh(in_dir + cmd + " >/dev/null 2>&1");
    CHECK(status == 2);
  }
  expect_bad_input("dem " + c + " --quiet --out -", "standard output");
  CHECK(listing(dir).empty());
  // The case and the run table cannot both be standard input (the table was read as empty).
  expect_bad_input("batch - --table - < " + source_path("cases/paper_pd2.toml"), "both '-'");
}

TEST_CASE("TheDemEstimateNamesTheThreadsItCountsAndTheCores", "[cli][hostile]") {
  // dem.threads = 1024 on two cores was announced at 1e+07 particle-steps/s "on 1024 thread(s)":
  // the rate counts the threads up to the cores, and the text says so.
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores == 0 || cores >= 1024) {
    WARN("the core count is unknown or >= 1024: the capped estimate is not reached here");
    return;
  }
  const CliRun r = run_cli("dem " + source_path("tests/dem/data/small.toml") +
                           " --dry-run --set dem.threads=1024");
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err,
             Catch::Contains("on " + std::to_string(cores) + " thread(s), " +
                             std::to_string(cores) + " core(s), of the 1024 thread(s) asked"));
}

TEST_CASE("DemTimeStepsThatOverflowTheStepCountsAreBadInput", "[cli][hostile]") {
  // dem.time_step_fraction = 1e-300 gave export-liggghts a deck of -9223372036854775808 steps a
  // turn (exit 0) and dem a message of -461168601842738816 samples; a stiffness of 1e300 m g / d_p
  // the same through the contact time.
  const auto dir = scratch_dir("hostile_dem_steps");
  const std::string c = source_path("tests/dem/data/small.toml");
  for (const std::string& set :
       {std::string("dem.time_step_fraction=1e-300"), std::string("dem.time_step_fraction=1e-12"),
        std::string("dem.normal_stiffness_mg_over_d=1e300")}) {
    expect_bad_input("dem " + c + " --dry-run --set " + set, "steps a screw turn");
    expect_bad_input("export-liggghts " + c + " --set " + set + " --out " + (dir / "d").string(),
                     "steps a screw turn");
  }
  expect_bad_input("dem " + source_path("cases/paper_pd2.toml") +
                       " --dry-run --set dem.particle_diameter=0.004 --set dem.time_step=1e-300",
                   "dem.time_step = 1e-300");
  // A slow screw makes the turn long: the message names the speed beside the time step.
  for (const std::string& cmd :
       {"dem " + c + " --dry-run", "export-liggghts " + c + " --out " + (dir / "d").string()}) {
    expect_bad_input(cmd + " --set operation.speed_rad_s=1e-9", "operation.speed = 1e-09 rad/s");
    expect_bad_input(cmd + " --set operation.speed_rad_s=1e-9", "steps a screw turn");
  }
  CHECK(listing(dir).empty());
}

TEST_CASE("ValidateShowsNoNumbersForAPredictionThatFailed", "[cli][hostile]") {
  // A garbled walls.csv fails the least-squares-dem prediction; its row read "0.0000 0.0%", a
  // perfect match to the eye, beside the status failed/failed.
  const auto dir = scratch_dir("hostile_validate");
  copy_campaign(dir);
  write(dir / "pd3_mu0.3" / "walls.csv", "\x01garbage\n");
  const CliRun r = run_cli("validate " + dir.string());
  INFO(r.out << r.err);
  REQUIRE((r.status == 0 || r.status == 1));  // 1: a case fails its tolerance, as documented
  int failed_rows = 0;
  std::istringstream in(r.out);
  for (std::string l; std::getline(in, l);)
    if (l.find("least-squares-dem") != std::string::npos &&
        l.find("failed/failed") != std::string::npos) {
      ++failed_rows;
      CHECK(l.find("0.0000") == std::string::npos);
      CHECK(l.find(" - ") != std::string::npos);
    }
  CHECK(failed_rows == 1);
}

TEST_CASE("LiggghtsDumpRowsWithANegativeRadiusAreBadInput", "[cli][hostile]") {
  // A dump row with radius -1 was averaged in (a negative volume in the solid fraction), exit 0.
  const auto dir = scratch_dir("hostile_dump_rows");
  const ExportedDeck exported = export_small_deck(dir);
  const std::string &deck = exported.deck, &dump = exported.dump;
  const std::string header =
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff pp\n-1 1\n-1 1\n0 1\n"
      "ITEM: ATOMS id radius x y z vx vy vz omegax omegay omegaz f_force_wbarrel[1] "
      "f_force_wbarrel[2] f_force_wbarrel[3] f_force_wscrew[1] f_force_wscrew[2] "
      "f_force_wscrew[3] c_str[1] c_str[2] c_str[3] c_str[4] c_str[5] c_str[6]\n";
  write(dump, header + "1 -1 0.01 0 0.01 0 0 0.1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
  expect_bad_input("import-liggghts " + deck + " --case " + (dir / "d.toml").string() + " --out " +
                       (dir / "res").string(),
                   "(atom 1, line 10): must have a radius in (0, 1000) m");
  CHECK_FALSE(fs::exists(dir / "res"));
}

TEST_CASE("SweepsAndGridsTooLargeToHoldAreBadInput", "[cli][hostile]") {
  // Every point is built and kept before anything is written: a 100000 x 100000 sweep and a
  // 13-variable optimize grid (3^13 points) were std::bad_alloc or the machine's memory.
  const std::string c = source_path("cases/friction_isotropic.toml");
  expect_bad_input("sweep " + c +
                       " --param geometry.pitch_ratio --from 1 --to 3 --points 100000 --param2 "
                       "friction.barrel --from2 0.1 --to2 0.5 --points2 100000",
                   "at most 100000 points");
  expect_bad_input("sweep " + c +
                       " --param geometry.pitch_ratio --from 1 --to 3 --points 100000 --closures "
                       "frictionless,isotropic",
                   "at most 100000 points");
  std::string vary = "geometry.pitch_ratio", bounds = " --bounds 1,3";
  for (const char* k :
       {"friction.barrel", "friction.shaft", "friction.flight", "material.solid_fraction",
        "geometry.shaft_ratio", "operation.speed_rpm", "model.lateral_stress_ratio",
        "material.particle_density", "geometry.flight_thickness", "geometry.clearance"}) {
    vary += std::string(",") + k;
    bounds +=
        std::string(" --bounds ") + k + "=" +
        (std::string(k) == "material.particle_density" ? "2000,3000"
         : std::string(k) == "operation.speed_rpm"     ? "50,60"
         : std::string(k).rfind("geometry.", 0) == 0 && std::string(k) != "geometry.shaft_ratio"
             ? "0.001,0.002"
             : "0.2,0.3");
  }
  // 11 variables: 3^11 = 177147 grid points, more than a sweep's 1e5 (10 would be 59049).
  expect_bad_input("optimize " + c + " --vary " + vary + bounds, "at most 10");
}

TEST_CASE("AnOutputOntoItsOwnInputOrAnotherOutputIsBadInput", "[cli][hostile]") {
  // solve x.toml --out x.toml replaced the case file with its JSON result; batch --force over its
  // own --table emptied the table; convey --out f --csv f kept only the CSV.
  const auto dir = scratch_dir("hostile_same_file");
  const std::string own = slurp(source_path("cases/paper_pd2.toml"));
  write(dir / "x.toml", own);
  fs::create_symlink("x.toml", dir / "link.json");
  write(dir / "t.csv", "friction.barrel\n0.3\n");
  const std::string x = (dir / "x.toml").string(), t = (dir / "t.csv").string();
  const std::string conv = source_path("cases/conveyor_backpressure.toml");
  const std::string f = (dir / "f").string();
  expect_bad_input("solve " + x + " --out " + x, "would replace its input");
  expect_bad_input("solve " + x + " --out " + (dir / "link.json").string(), "is the case");
  expect_bad_input("sweep " + x + " --param friction.shaft --from 0 --to 1 --points 2 --csv " + x,
                   "would replace its input");
  expect_bad_input("optimize " + x + " --out " + x, "would replace its input");
  expect_bad_input("batch " + x + " --table " + t + " --out " + t + " --force", "is the --table");
  expect_bad_input("convey " + conv + " --out " + f + " --csv " + f, "are the same file");
  expect_bad_input("characteristic " + conv + " --outlet-pressure 2000:4000:3 --csv " + f +
                       " --script " + dir.string() + "/./f",
                   "are the same file");
  CHECK(slurp(x) == own);
  CHECK(slurp(t) == "friction.barrel\n0.3\n");
  CHECK_FALSE(fs::exists(f));
  // A hard link of the case is another name: the result is renamed over that name only, and the
  // case stays as it was.
  fs::create_hard_link(dir / "x.toml", dir / "hard.json");
  CHECK(run_cli("solve " + x + " --out " + (dir / "hard.json").string()).status == 0);
  CHECK(slurp(x) == own);
  CHECK(nlohmann::json::parse(slurp((dir / "hard.json").string())).contains("phi_b_deg"));
  fs::remove(dir / "hard.json");
  // export-liggghts --force replaced a deck directory with the case file in it, deleting the case.
  const std::string small = slurp(source_path("tests/dem/data/small.toml"));
  fs::create_directory(dir / "deck");
  write(dir / "deck" / "c.toml", small);
  write(dir / "deck" / "screwflow_export.json", "{}");
  expect_bad_input("export-liggghts " + (dir / "deck" / "c.toml").string() + " --out " +
                       (dir / "deck").string() + " --force",
                   "holds the case file");
  CHECK(slurp((dir / "deck" / "c.toml").string()) == small);
  // A device is written through, not replaced: /dev/null twice is fine.
  CHECK(run_cli("convey " + conv + " --out /dev/null --csv /dev/null").status == 0);
}

TEST_CASE("ACampaignWithALinkLoopOrAnEscapeInADatasetNameIsHandled", "[cli][hostile]") {
  // A symbolic-link loop among the datasets was an uncaught filesystem_error (exit 1, 'error:
  // filesystem error'); a dataset directory named with an escape sequence reached the terminal.
  const auto dir = scratch_dir("hostile_campaign");
  copy_campaign(dir);
  fs::create_symlink("loop", dir / "loop");
  const CliRun r = run_cli("validate " + dir.string());
  INFO(r.err);
  CHECK((r.status == 0 || r.status == 1));  // judged as without the link
  CHECK(r.err.find("filesystem") == std::string::npos);
  CHECK_THAT(r.out, Catch::Contains("pd3_mu0.3"));
  fs::copy(fs::path(source_path("validation/campaign")) / "pd1_mu0", dir / "x\033[2Jy",
           fs::copy_options::recursive);
  expect_bad_input("validate " + dir.string(), "x\\x1b[2Jy");
}

// An absurd thread count reached libgomp, which printed its own "Thread creation failed" and
// exited, and OMP_NUM_THREADS=100000 crashed (SIGSEGV) in the first parallel region: both are now
// refused before OpenMP starts a thread, above 4 a core (at least 64, at most 1024).
TEST_CASE("ThreadCountsBeyondTheLimitAreBadInputBeforeOpenMpSeesThem", "[cli][hostile]") {
  const std::string sweep = "sweep " + source_path("cases/paper_pd1.toml") +
                            " --param friction.barrel --from 0.2 --to 0.4 --points 2";
  for (const char* n : {"4096", "1025", "99999999999", "2147483648"}) {
    INFO(n);
    const CliRun r = run_cli(std::string("--threads ") + n + " " + sweep);
    CHECK(r.status == 2);
    CHECK(r.err.find("--threads") != std::string::npos);
    CHECK(r.err.find(n) != std::string::npos);
    CHECK(r.err.find("Thread creation") == std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.out.empty());
  }
  CHECK(run_cli("--threads 2 " + sweep).status == 0);
  // Hexadecimal and exponents: the option read 0x100000 as 1048576, its check as 0.
  for (const char* n : {"0x100000", "0x41", "1e3", "+2"}) {
    INFO(n);
    const CliRun r = run_cli(std::string("--threads '") + n + "' " + sweep);
    CHECK(r.status == 2);
    CHECK(r.err.find("--threads") != std::string::npos);
    CHECK(r.err.find("OMP_NUM_THREADS") == std::string::npos);
  }
  // The environment's count, the same rule; --threads overrides it.
  const char* before = std::getenv("OMP_NUM_THREADS");
  const std::string saved = before ? before : "";
  ::setenv("OMP_NUM_THREADS", "100000", 1);
  const CliRun env = run_cli(sweep);
  const CliRun overridden = run_cli("--threads 2 " + sweep);
  if (before)
    ::setenv("OMP_NUM_THREADS", saved.c_str(), 1);
  else
    ::unsetenv("OMP_NUM_THREADS");
  CHECK(env.status == 2);
  CHECK(env.err.find("OMP_NUM_THREADS = 100000") != std::string::npos);
  CHECK(std::count(env.err.begin(), env.err.end(), '\n') == 1);
  CHECK(overridden.status == 0);
}

// A message quoting a huge input stays a line of at most some 4000 bytes.
TEST_CASE("AHugeKeyOrValueGivesAShortMessage", "[cli][hostile]") {
  const std::string big(100000, 'k');  // below the 128 kB of one argument
  const CliRun r =
      run_cli("solve " + source_path("cases/paper_pd1.toml") + " --set 'dem." + big + "=1'");
  CHECK(r.status == 2);
  CHECK(r.err.size() < 5000);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  const CliRun v =
      run_cli("solve " + source_path("cases/paper_pd1.toml") + " --set 'name=\"" + big + "\"'");
  CHECK(v.status == 2);
  CHECK(v.err.size() < 5000);
}
