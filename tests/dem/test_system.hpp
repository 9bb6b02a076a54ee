#pragma once
// A particle system for the DEM's own tests, built the same way by every test that compares runs.

#include <cmath>
#include <cstddef>
#include <string>

#include "dem/dem_cases.hpp"
#include "dem/fill.hpp"
#include "dem/run_steps.hpp"
#include "dem/system.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/core/geometry.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/dem/fill.hpp"

namespace screwflow::testing {

// Every stride-th particle of the fill plan (a subset of a non-overlapping fill does not
// overlap), density 2500 kg/m^3, with a deterministic spread of initial velocities of amplitude
// speed_m_s and no spin, at the plan's start radius scale, gravity 9.81 m/s^2 along -y; prepared.
inline dem::System make_test_system(const dem::SystemConfig& cfg, const dem::FillPlan& plan,
                                    double speed_m_s, std::size_t stride = 1) {
  dem::System sys(cfg);
  for (std::size_t i = 0; i < plan.x.size(); i += stride) {
    const double d = plan.diameter_m[i];
    const int id =
        sys.add_particle(plan.x[i], plan.y[i], plan.z[i], 0.5 * d, 2500 * kPi * d * d * d / 6);
    const double v[3] = {speed_m_s * std::sin(1.0 + id), speed_m_s * std::cos(2.0 + id),
                         speed_m_s * std::sin(3.0 * id)},
                 w[3] = {0, 0, 0};
    sys.set_velocity(id, v, w);
  }
  sys.set_radius_scale(plan.start_scale);
  sys.set_gravity(0, -9.81, 0);
  sys.prepare();
  return sys;
}

// A small conveyor (dem_cases.hpp) as a run of it sets it up: its fill plan and the run's own
// system configuration (run_detail::system_config at the case's speed and time step), with the
// particle diameter and which of the plan's particles a test adds.
struct TestSetup {
  dem::SystemConfig cfg;
  dem::FillPlan plan;
  double dp = 0;           // particle diameter (m)
  std::size_t stride = 1;  // every stride-th particle of the fill plan is added
};

// The setup of sc, parsed under the name source, on `threads` threads (all of the plan's particles).
inline TestSetup make_test_setup(const SmallConveyor& sc, const std::string& source, int threads) {
  const CaseSpec c = parse_case(small_conveyor_text(sc), source);
  const dem::ContactParameters k = dem::contact_parameters(c);
  const dem::WallGeometry walls = dem::wall_geometry(c.geometry);
  TestSetup s;
  s.plan = dem::plan_fill(c, walls);
  s.cfg = dem::run_detail::system_config(c, k, walls, s.plan, c.operation.speed_rad_s,
                                         k.time_step_s, threads);
  s.dp = c.dem.particle_diameter_m;
  return s;
}

// The system of s (make_test_system above with its configuration, plan and stride).
inline dem::System make_test_system(const TestSetup& s, double speed_m_s) {
  return make_test_system(s.cfg, s.plan, speed_m_s, s.stride);
}

}  // namespace screwflow::testing
