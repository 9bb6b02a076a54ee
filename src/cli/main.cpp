// screwflow: command-line front end. Each subcommand lives in its own cmd_*.cpp.

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "screwflow/core/version.hpp"
#include "screwflow/report/gnuplot.hpp"
#include "screwflow/report/interrupt.hpp"

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// For an option CLI11 did not know ("--jsn"): the closest option of the command, or "".
std::string suggestion(CLI::App& app, int argc, char** argv) {
  std::vector<const CLI::App*> apps{&app};
  for (const CLI::App* sub : app.get_subcommands()) apps.push_back(sub);
  std::vector<std::string> names;
  for (const CLI::App* a : apps)
    for (const CLI::Option* o : a->get_options()) {
      for (const auto& l : o->get_lnames()) names.push_back("--" + l);
      for (const auto& sn : o->get_snames()) names.push_back("-" + sn);
    }
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word.size() < 2 || word[0] != '-') continue;
    word = word.substr(0, word.find('='));
    if (std::find(names.begin(), names.end(), word) != names.end()) continue;
    std::string best;
    std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (const auto& n : names) {
      const std::size_t d = edit_distance(word, n);
      if (d < best_d) {
        best_d = d;
        best = n;
      }
    }
    if (!best.empty()) return " (did you mean " + best + "?)";
  }
  return "";
}

// Results go to stdout: a write that failed there (a full disk, /dev/full) is a failed command.
int finish(int code) {
  std::cout.flush();
  if (std::fflush(stdout) != 0 || std::ferror(stdout) || std::cout.fail()) {
    if (code == 0) {
      std::cerr << "screwflow: error: cannot write to standard output: "
                << (errno ? std::strerror(errno) : "write failed") << "\n";
      return screwflow::cli::kExitFailed;
    }
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "screwflow: granular flow through screw conveyors (rigid-plug model of Gupta and Nott,\n"
      "closures, reference DEM, design). SI units throughout; case keys in cases/README.md.\n"
      "Exit status: 0 success, 1 a computation failed, 2 bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("screwflow ") + screwflow::version() + " (commit " +
                                        screwflow::git_commit() + ")");
  // Applied as soon as it is parsed, so before any subcommand runs; accepted after the subcommand
  // too.
  app.add_option_function<int>(
         "--threads", [](const int& n) { screwflow::cli::apply_threads(n); },
         "OpenMP threads for parallel work (0 = OMP_NUM_THREADS or all cores; at most 4 a core, "
         "at least 64 and at most 1024, as OMP_NUM_THREADS); results do not depend on it")
      ->default_str("0")
      ->trigger_on_parse();
  // Global, before or after the command: progress and notes on stderr for every command.
  app.add_flag_callback(
         "-q,--quiet", []() { screwflow::cli::set_verbosity(screwflow::cli::Verbosity::quiet); },
         "No progress or notes on stderr (errors and warnings are still printed)")
      ->trigger_on_parse();
  app.add_flag_callback(
         "-v,--verbose",
         []() { screwflow::cli::set_verbosity(screwflow::cli::Verbosity::verbose); },
         "Also print what each command does and how long it took, on stderr")
      ->trigger_on_parse();
  app.fallthrough();
  // Every option's default is shown in --help (options declared after this inherit it).
  app.option_defaults()->always_capture_default();
  screwflow::install_interrupt_handlers();
  screwflow::cli::add_all_commands(app);
  // An empty list has no default to show ("=[]" would only be noise).
  for (CLI::App* sub : app.get_subcommands({}))
    for (CLI::Option* o : sub->get_options())
      if (o->get_default_str() == "[]") o->default_str("");
  // An empty value ("" or an unset shell variable) is no value: CLI11 reads it as 0 for a number
  // and "" as standard output for --out. Every option that takes a value refuses it.
  const CLI::Validator non_empty(
      [](std::string& s) { return s.empty() ? std::string("an empty value is not a value") : ""; },
      "", "non-empty");
  std::vector<CLI::App*> apps = app.get_subcommands({});
  apps.push_back(&app);
  for (CLI::App* a : apps)
    for (CLI::Option* o : a->get_options())
      if (o->get_type_size() != 0) o->check(non_empty);
  // After non_empty, so that --threads '' is named an empty value rather than out of range.
  app.get_option("--threads")
      ->check(CLI::Validator(
          [](std::string& s) {
            // Decimal digits only: std::stoll stops at the first other character, so "0x100000"
            // read as 0 here while the option itself took it as hexadecimal.
            const bool digits =
                !s.empty() && s.size() <= 18 &&
                std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
            if (!digits) return std::string("must be a whole number (decimal digits)");
            const long long n = std::stoll(s);
            const std::string rule = screwflow::cli::thread_count_rule(n);
            return rule.empty() ? rule : "value " + s + " " + rule;
          },
          "INT in [0, " + std::to_string(screwflow::cli::thread_limit()) + "]", "thread count"));
  // CLI11 drops the empty elements of a list ("0.1,,0.2" is read as 0.1,0.2): the raw text of a
  // delimited option of the command given is checked here.
  {
    CLI::App* cmd = nullptr;
    for (int i = 1; i < argc && !cmd; ++i)
      for (CLI::App* sub : app.get_subcommands({}))
        if (sub->check_name(argv[i])) cmd = sub;
    for (int i = 1; cmd && i < argc; ++i) {
      const std::string a = argv[i];
      if (a.size() < 3 || a.compare(0, 2, "--") != 0) continue;
      const auto eq = a.find('=');
      const std::string name = a.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
      const CLI::Option* o = nullptr;
      for (const CLI::Option* x : cmd->get_options())
        if (x->check_lname(name)) o = x;
      if (!o || o->get_delimiter() == '\0') continue;
      const char d = o->get_delimiter();
      const std::string v = eq != std::string::npos ? a.substr(eq + 1)
                            : i + 1 < argc          ? std::string(argv[i + 1])
                                                    : std::string();
      const std::string dd(2, d);
      if (!v.empty() && (v.front() == d || v.back() == d || v.find(dd) != std::string::npos)) {
        std::cerr << "screwflow: bad input: --" << name << ": an empty element in '"
                  << screwflow::one_line(v) << "' is not a value (see screwflow " << cmd->get_name()
                  << " --help)\n";
        return screwflow::cli::kExitBadInput;
      }
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return finish(e.get_exit_code());  // a command finished; its status travels in the exception
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return finish(app.exit(e));  // --help, --version
    if (app.get_subcommands().empty() && dynamic_cast<const CLI::RequiredError*>(&e)) {
      // CLI11 says only "A subcommand is required": name the word it did not know.
      for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--threads") {
          ++i;
          continue;
        }
        bool known = false;
        for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->check_name(a);
        if (a.empty() || a[0] == '-' || known) continue;
        std::string names;
        for (const CLI::App* sub : app.get_subcommands({}))
          names += (names.empty() ? "" : ", ") + sub->get_name();
        std::string near;
        for (const CLI::App* sub : app.get_subcommands({}))
          if (edit_distance(a, sub->get_name()) <= std::max<std::size_t>(2, a.size() / 3))
            near = " (did you mean " + sub->get_name() + "?)";
        std::cerr << "screwflow: bad input: unknown command '" << a << "'" << near
                  << "; commands: " << names << " (see screwflow --help)\n";
        return screwflow::cli::kExitBadInput;
      }
    }
    std::string what = e.what();
    for (char& ch : what)
      if (ch == '\n') ch = ' ';
    std::cerr << "screwflow: bad input: " << what << suggestion(app, argc, argv)
              << " (see screwflow "
              << (app.get_subcommands().empty() ? ""
                                                : app.get_subcommands().back()->get_name() + " ")
              << "--help)\n";
    return screwflow::cli::kExitBadInput;
  }
  return finish(0);
}
