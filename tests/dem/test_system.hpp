#pragma once
// A particle system for the DEM's own tests, built the same way by every test that compares runs.

#include <cmath>
#include <cstddef>

#include "dem/system.hpp"
#include "screwflow/core/geometry.hpp"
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

}  // namespace screwflow::testing
