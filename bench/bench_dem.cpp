// Particle-steps per second of the DEM time loop on dense screw cases, on 1 and 2 threads.
//
// The validation conveyor (D_b = 16 d_p, D_s = 5.5 d_p, solid fraction 0.56, k_n = 1e4 m g / d_p,
// dt = t_c / 10, omega = 20 rad/s, barrel and particle friction 0.5) at p/D = 1.07 and 10.7 (about
// 3k and 30k particles), the paper's conveyor (D_b = 38 d_p, D_s = 13 d_p) at p/D = 5.2 (about
// 200k) and a large barrel (D_b = 66 d_p, D_s = 22.6 d_p) at p/D = 5.2 (about 1M). Each is filled
// (grown from the lattice start, not timed), turned for a warm-up with one recording step (so that
// the contact records are allocated as in a run), then timed over a fixed number of rotating steps
// on 1 thread and then as many on 2 threads. Prints, per configuration: particle-steps/s of wall
// time, per core (wall rate / threads), per CPU-second of the process (all threads, spinning
// included: on a loaded machine the rate of the core the thread got), neighbour-list entries and
// rebuilds, the arrays' bytes per particle (System::memory_bytes) and the peak RSS, and on a second
// line the wall time per particle-step of each phase of the step (System::phase_seconds).
// With more than one thread a step runs on the team or on one thread as timing says (TeamMode::
// adaptive, the default); "solo %" is the share of the chooser's decisions (one after each
// probe) that chose one thread. A thread
// count followed by t forces the team (TeamMode::team), for comparison on a loaded machine; by b,
// the team with a barrier after the pairs (System::set_close_overlap(false): the same results).
// The thread list "a" alternates instead, for a comparison under a load that changes from second
// to second: 2 threads run as one thread (TeamMode::solo: both parts on the calling thread, the
// work of one thread), on the team and adaptive in turn, 10 rounds of timed / 10 steps each way;
// each way's rate is its steps over its own time, and the ratios are taken against the solo way.
//   usage: bench_dem [timed_steps (0: ~6e6 / N, at least 100) [skin / d_p (0.25) [sizes (3: 3k,
//   30k, 200k; 4 adds 1M) [first size (0) [thread counts timed (12: 1 then 2; 1: one only; 12t2:
//   1, 2 forced on the team, 2 adaptive; a: alternating, see above) [p/D (0: each case's own; e.g.
//   3.5 in the 16 d_p barrel gives about 10k particles) [omega in rad/s (0: the case's own, 20;
//   100 with p/D 1 is validation/liggghts/bench.py's case, 2799 particles)]]]]]]]

#include <sys/resource.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dem/fill.hpp"
#include "dem/system.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

struct Config {
  const char* label;
  double barrel_d, shaft_d, pitch_ratio;  // in d_p = 1 mm
};

// The frictionless-screw validation case (k_n = 1e4 m g / d_p) at another size and pitch.
// omega_rad_s > 0 sets the screw speed (the case's own, 20 rad/s, otherwise).
CaseSpec bench_case(const Config& g, double omega_rad_s) {
  std::vector<std::string> set = {"geometry.barrel_diameter=" + std::to_string(1e-3 * g.barrel_d),
                                  "geometry.shaft_diameter=" + std::to_string(1e-3 * g.shaft_d),
                                  "geometry.pitch_ratio=" + std::to_string(g.pitch_ratio)};
  if (omega_rad_s > 0) set.push_back("operation.speed_rad_s=" + std::to_string(omega_rad_s));
  return load_case(SCREWFLOW_SOURCE_DIR "/validation/dem_frictionless/case.toml", set);
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf(
        "usage: bench_dem [timed_steps (0: ~6e6 / N, at least 100) [skin / d_p (0.25) [sizes (3: "
        "3k, 30k, 200k; 4 adds 1M) [first size (0) [thread counts timed (12: 1 then 2; 1: one "
        "only; 12t2: 1, 2 forced on the team, 2 adaptive; a: alternating) [p/D (0: each case's "
        "own) [omega rad/s (0: the case's 20)]]]]]]]\n"
        "Prints per case and thread count the particle-steps/s and the state hash (FNV-1a of "
        "every position, velocity and angular velocity: equal hashes, bit-identical states).\n");
    return 0;
  }
  const int timed_arg = argc > 1 ? std::atoi(argv[1]) : 0;
  const double skin_d = argc > 2 ? std::atof(argv[2]) : 0.25;
  const int sizes = argc > 3 ? std::atoi(argv[3]) : 3;
  const int first = argc > 4 ? std::atoi(argv[4]) : 0;
  const std::string thread_list = argc > 5 ? argv[5] : "12";
  const double pitch_ratio = argc > 6 ? std::atof(argv[6]) : 0;
  const double omega_arg = argc > 7 ? std::atof(argv[7]) : 0;
  Config configs[4] = {{"D16 p/D 1.07", 16, 5.5, 1.07},
                       {"D16 p/D 10.7", 16, 5.5, 10.7},
                       {"D38 p/D 5.2", 38, 13, 5.2},
                       {"D66 p/D 5.2", 66, 22.6, 5.2}};
  std::printf("%-13s %-9s %-3s %-11s %-11s %-11s %-6s %-9s %-8s %-10s %-8s %-7s %s\n", "case",
              "particles", "thr", "p-steps/s", "per core", "per CPU-s", "xT/1T", "entries/p",
              "rebuilds", "bytes/part", "RSS MB", "solo %", "state hash");
  for (int which = first; which < std::min(sizes, 4); ++which) {
    Config& g = configs[which];
    char label[32];
    if (pitch_ratio > 0) {
      std::snprintf(label, sizeof label, "D%.0f p/D %.3g", g.barrel_d, pitch_ratio);
      g.label = label;
      g.pitch_ratio = pitch_ratio;
    }
    const CaseSpec c = bench_case(g, omega_arg);
    const ContactParameters k = contact_parameters(c);
    const WallGeometry w = wall_geometry(c.geometry);
    FillPlan plan = plan_fill(c, w);
    SystemConfig cfg;
    cfg.walls = w;
    cfg.omega_rad_s = c.operation.speed_rad_s;
    ContactLaw law{k.normal_stiffness_n_m, k.tangential_stiffness_n_m, k.normal_damping_n_s_m,
                   k.tangential_damping_n_s_m, 0.0};
    cfg.pair = law;
    cfg.pair.mu = k.particle_friction;
    cfg.barrel_law = law;
    cfg.barrel_law.mu = k.barrel_friction;
    cfg.shaft_law = cfg.flight_law = law;
    cfg.dt_s = k.time_step_s;
    cfg.skin_m = skin_d * c.dem.particle_diameter_m;
    cfg.max_radius_m = 0.5 * plan.max_diameter_m;
    cfg.threads = 2;  // the fill on both cores
    System s(cfg);
    s.reserve(static_cast<int>(plan.x.size()));
    for (std::size_t i = 0; i < plan.x.size(); ++i) {
      const double d = plan.diameter_m[i];
      s.add_particle(plan.x[i], plan.y[i], plan.z[i], 0.5 * d, 2500 * kPi * d * d * d / 6);
    }
    // As run_dem(): the plan's arrays freed once the particles are in.
    for (auto* v : {&plan.x, &plan.y, &plan.z, &plan.diameter_m}) std::vector<double>().swap(*v);
    s.set_radius_scale(plan.start_scale);
    s.prepare();
    const bool big = s.size() > 100000;
    const int grow = big ? 400 : 600, warm = big ? 100 : 400;
    for (int q = 0; q < grow; ++q) {
      s.set_radius_scale(plan.start_scale + (1 - plan.start_scale) * (q + 1) / grow);
      s.step(false);
    }
    s.set_rotating(true);
    for (int q = 0; q < warm; ++q) s.step(q == warm - 1);
    const int timed = timed_arg > 0 ? timed_arg : std::max(100, static_cast<int>(6e6 / s.size()));
    if (thread_list == "a") {
      s.set_threads(2);
      const TeamMode modes[3] = {TeamMode::solo, TeamMode::team, TeamMode::adaptive};
      const char* names[3] = {"2s", "2t", "2"};
      double sec[3] = {0, 0, 0}, cpu[3] = {0, 0, 0};
      const int chunk = std::max(10, timed / 10);
      for (int round = 0; round < 10; ++round) {
        for (int m = 0; m < 3; ++m) {
          s.set_team_mode(modes[m]);
          const auto t0 = std::chrono::steady_clock::now();
          const double c0 = cpu_seconds();
          for (int q = 0; q < chunk; ++q) s.step(false);
          sec[m] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          cpu[m] += cpu_seconds() - c0;
        }
      }
      const double work = 10.0 * chunk * s.size();
      for (int m = 0; m < 3; ++m) {
        const TeamChooser& ch = s.team_chooser();
        const std::string solo = m < 2 || ch.decisions() == 0
                                     ? "-"
                                     : std::to_string(100 * ch.solo_decisions() / ch.decisions());
        std::printf(
            "%-13s %-9d %-3s %-11.4g %-11.4g %-11.4g %-6.3g %-9.3g %-8s %-10.0f %-8.1f %-7s "
            "%016llx\n",
            g.label, s.size(), names[m], work / sec[m], work / sec[m] / 2, work / cpu[m],
            sec[0] / sec[m], static_cast<double>(s.list_entries()) / s.size(), "-",
            static_cast<double>(s.memory_bytes()) / s.size(), peak_rss_kb() / 1024.0, solo.c_str(),
            static_cast<unsigned long long>(s.state_hash()));
      }
      std::fflush(stdout);
      continue;
    }
    double rate1 = 0;
    for (std::size_t at = 0; at < thread_list.size(); ++at) {
      const int threads = thread_list[at] - '0';
      if (threads < 1 || threads > 9) continue;
      const char mark = at + 1 < thread_list.size() ? thread_list[at + 1] : ' ';
      const bool forced = mark == 't' || mark == 'b';
      // No copy (it would double the memory): each run continues from the one before.
      System& t = s;
      t.set_threads(threads);
      t.set_team_mode(forced ? TeamMode::team : TeamMode::adaptive);
      t.set_close_overlap(mark != 'b');
      const long long r0 = t.rebuilds();
      t.reset_phase_seconds();
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_seconds();
      for (int q = 0; q < timed; ++q) t.step(false);
      const double sec =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double cpu = cpu_seconds() - c0;
      const double work = static_cast<double>(timed) * t.size();
      const double rate = work / sec;
      if (threads == 1) rate1 = rate;
      const TeamChooser& ch = t.team_chooser();
      const std::string solo = threads == 1 || forced || ch.decisions() == 0
                                   ? "-"
                                   : std::to_string(100 * ch.solo_decisions() / ch.decisions());
      const std::string thr = std::to_string(threads) + (forced ? std::string(1, mark) : "");
      std::printf(
          "%-13s %-9d %-3s %-11.4g %-11.4g %-11.4g %-6.3g %-9.3g %-8lld %-10.0f %-8.1f %-7s "
          "%016llx\n",
          g.label, t.size(), thr.c_str(), rate, rate / threads, work / cpu, rate / rate1,
          static_cast<double>(t.list_entries()) / t.size(), t.rebuilds() - r0,
          static_cast<double>(t.memory_bytes()) / t.size(), peak_rss_kb() / 1024.0, solo.c_str(),
          static_cast<unsigned long long>(t.state_hash()));
      // Where thread 0's time went, ns of wall time per particle-step (with a team, thread 0's
      // share including its waits at the barriers).
      const PhaseSeconds& ph = t.phase_seconds();
      std::printf(
          "  phases ns/particle-step: kick+drift %.1f  list %.1f  pairs %.1f  finish %.1f\n",
          1e9 * ph.kick_drift / work, 1e9 * ph.list / work, 1e9 * ph.pairs / work,
          1e9 * ph.finish / work);
      // Each thread's work and waits per phase (ns per particle-step of the whole system), and
      // thread 0's serial time outside the phases.
      for (int q = 0; q < threads; ++q) {
        const ThreadSeconds& ts = t.thread_seconds(q);
        std::printf(
            "  thread %d work/wait ns/particle-step: kick+drift %.2f/%.2f  list %.2f/%.2f  pairs "
            "%.2f/%.2f  finish %.2f/%.2f",
            q, 1e9 * ts.work[0] / work, 1e9 * ts.wait[0] / work, 1e9 * ts.work[1] / work,
            1e9 * ts.wait[1] / work, 1e9 * ts.work[2] / work, 1e9 * ts.wait[2] / work,
            1e9 * ts.work[3] / work, 1e9 * ts.wait[3] / work);
        if (q == 0) std::printf("  serial %.2f", 1e9 * ts.serial / work);
        std::printf("  slots %d entries %d\n", t.part_begin(q + 1) - t.part_begin(q),
                    t.part_entries(q));
      }
      std::fflush(stdout);
    }
  }
  return 0;
}
