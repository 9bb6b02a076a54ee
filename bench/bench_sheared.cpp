// Solve time of the sheared-flow model (one core): the default mesh on the 15 zero-gravity
// campaign cases, then (with --mesh) the mesh-convergence study's meshes. Prints CPU and wall
// seconds per case, continuation steps, Newton iterations, V_a / (omega r_b) and phi_b (barrel
// layer, degrees), and the CPU total.
// Run: build/bench/bench_sheared [--mesh] [p/d screw-friction]   (one case when both are given)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "screwflow/sheared/sheared.hpp"

using namespace screwflow;

namespace {

sheared::Options campaign(double pitch_ratio, double mu_screw) {
  sheared::Options o;
  o.geometry = Geometry{0.008, 0.00275, 2 * 0.008 * pitch_ratio, 0.001, 0.0001};
  o.speed_rad_s = 20.0;
  o.barrel.friction = 0.5;
  o.shaft.friction = mu_screw;
  o.flight.friction = mu_screw;
  o.mu_s = 0.3562;  // the campaign particles' rheometry (cases/rheology.toml), quasi-static
  o.mu_2 = 0.3562;
  return o;
}

// Solves o, prints one line, returns the CPU seconds.
double run(const char* label, const sheared::Options& o) {
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = sheared::solve(o);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "%-28s %3dx%-3d  cpu %7.3f s  wall %7.3f s  steps %3d  newton %4d  V_a %.9f  phi_b %.9f  "
      "%s\n",
      label, o.cells_r, o.cells_zeta, cpu, wall, r.continuation_steps, r.iterations,
      r.scaled_axial_velocity, r.phi_b_layer_rad * 180.0 / 3.14159265358979323846,
      sheared::to_string(r.status));
  return cpu;
}

void run_case(double x, double mu, double& total) {
  char label[64];
  std::snprintf(label, sizeof label, "p/d %.3g, screw friction %.3g", x, mu);
  total += run(label, campaign(x, mu));
}

}  // namespace

int main(int argc, char** argv) {
  bool mesh = false;
  double one[2];
  int given = 0;
  const char* usage =
      "usage: bench_sheared [--mesh] [P_OVER_D SCREW_FRICTION]\n"
      "  the 15 zero-gravity campaign cases (and with --mesh the mesh study), or the one case "
      "given\n";
  for (int k = 1; k < argc; ++k) {
    char* end = nullptr;
    if (std::strcmp(argv[k], "--mesh") == 0) {
      mesh = true;
    } else if (given < 2 &&
               (one[given] = std::strtod(argv[k], &end), end != argv[k] && *end == 0)) {
      ++given;
    } else {
      std::fprintf(stderr, "bench_sheared: bad argument '%s'\n%s", argv[k], usage);
      return 2;
    }
  }
  if (given == 1) {
    std::fprintf(stderr, "bench_sheared: give both P_OVER_D and SCREW_FRICTION\n%s", usage);
    return 2;
  }
  double total = 0.0;
  std::printf("default mesh (6 x 12 cells, grading 2), mu_s = 0.3562, mu_b = 0.5:\n");
  if (given == 2) {
    run_case(one[0], one[1], total);
    return 0;
  }
  for (double x : {1.0, 2.0, 3.0, 4.0, 5.0})
    for (double mu : {0.0, 0.3, 0.5}) run_case(x, mu, total);
  std::printf("total cpu %.3f s\n", total);
  if (!mesh) return 0;
  // The finest mesh (16 x 32) takes minutes.
  std::printf("mesh convergence study (p/d 2, screw friction 0.3, grading 2):\n");
  for (int level = 0; level < 4; ++level) {
    auto o = campaign(2.0, 0.3);
    o.cells_r = 2 << level;
    o.cells_zeta = 4 << level;
    run("p/d 2, screw friction 0.3", o);
  }
  return 0;
}
