// integrate_pressure(): one CVODE integration of the along-channel balance at a given mass flow.
//
// State y = (ln P, T~) with
//   d ln P / dz = beta(phi_b, geometry(z)) / h(z)          (balance.cpp; dpsi = dz / h)
//   d T~  / dz  = mu_b cos(phi_b) P / P_in                 (torque: T = 2 pi r_b^2 P_in T~)
// and phi_b from the mass flow at each section:
//   V_a = m / (rho_p nu(P) pi (r_b^2 - r_s^2)),  tan(phi_b) = V_a / ((omega - V_a / h) r_b).
// ln P is integrated (not P) because the pressure grows exponentially; beta is O(1) per radian.
//
// The problem is one scalar, non-stiff ODE: Adams-Moulton with the fixed-point nonlinear solver, so
// no linear solver is needed. The pitch and shaft profiles are piecewise linear, so the right-hand
// side has kinks at the profile nodes: each node is a CVODE stop time and the integrator is
// re-initialised there (the multistep history never straddles a kink).
//
// The model's range (nu(P) in (0, 1], V_a <= omega h) is watched by three CVODE root functions,
//   g0 = 1 - nu(P),  g1 = nu(P),  g2 = omega h - V_a   (all > 0 inside),
// and the integration stops at the first crossing. The right-hand side itself is continued smoothly
// beyond the range (section_state), because CVODE evaluates it at trial points past the boundary;
// failing there instead (a recoverable or unrecoverable RHS error) made the fixed-point corrector
// creep up to the boundary with ever smaller steps until CV_TOO_MUCH_WORK.

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include "internal.hpp"

namespace screwflow {

namespace {

// --- RAII handles (SUNDIALS 6: every object belongs to a SUNContext, which must outlive it) ---
struct ContextFree {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct NonlinSolFree {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
struct CvodeFree {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;
using NonlinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinSolFree>;
using CvodePtr = std::unique_ptr<void, CvodeFree>;

// A SUNDIALS call that failed; caught in integrate_pressure and turned into ok = false.
struct SundialsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Everything the right-hand side needs; the one place user_data is cast back.
struct RhsData {
  const CaseSpec* c = nullptr;
  double mass_flow_kg_s = 0.0;
  double inlet_pressure_pa = 0.0;
  // The last section outside the model's range (reported only if CVODE then gives up).
  bool violation = false;
  double violation_z_m = 0.0;
  double violation_pressure_pa = 0.0;
  bool backward = false;  // integrating from the outlet
  RangeExit violation_side = RangeExit::inside;
  std::string violation_reason;
  std::string cvode_message;  // from the error handler: SUNDIALS never prints
};

void record_violation(RhsData& d, double z, double pressure, RangeExit side, std::string reason) {
  d.violation = true;
  d.violation_z_m = z;
  d.violation_pressure_pa = pressure;
  d.violation_side = side;
  d.violation_reason = std::move(reason);
}

// A number in at most about a dozen characters (%.6g), where std::to_string prints every digit of
// a large double.
std::string short_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

int rhs(sunrealtype z, N_Vector y, N_Vector ydot, void* user_data) {
  RhsData& d = *static_cast<RhsData*>(user_data);
  const double lnp = NV_Ith_S(y, 0);
  const double pressure = std::exp(lnp);
  if (!std::isfinite(pressure) || !(pressure > 0)) {
    record_violation(
        d, z, pressure,
        (lnp > 0) != d.backward ? RangeExit::too_little_flow : RangeExit::too_much_flow,
        "the pressure left the range of doubles (ln P = " + short_number(lnp) + ")");
    return -1;
  }
  SectionState s;
  if (section_state(*d.c, d.mass_flow_kg_s, z, pressure, s) == SectionCheck::self_locking) {
    record_violation(d, z, pressure, RangeExit::too_little_flow,
                     describe(SectionCheck::self_locking, s));
    return -1;
  }
  NV_Ith_S(ydot, 0) = s.beta_per_rad / s.geometry.lead_m();
  NV_Ith_S(ydot, 1) = d.c->friction.barrel * std::cos(s.phi_b_rad) * pressure / d.inlet_pressure_pa;
  return 0;
}

constexpr int kRoots = 3;

int range_roots(sunrealtype z, N_Vector y, sunrealtype* gout, void* user_data) {
  RhsData& d = *static_cast<RhsData*>(user_data);
  SectionState s;
  section_state(*d.c, d.mass_flow_kg_s, z, std::exp(NV_Ith_S(y, 0)), s);
  const bool nu_matters = d.mass_flow_kg_s != 0 && d.c->conveyor.compressibility != 0;
  gout[0] = nu_matters ? 1.0 - s.raw_solid_fraction : 1.0;
  gout[1] = nu_matters ? s.raw_solid_fraction : 1.0;
  gout[2] = s.plunger_velocity_m_s - s.axial_velocity_m_s;
  return 0;
}

void error_handler(int /*error_code*/, const char* module, const char* function, char* msg,
                   void* user_data) {
  RhsData& d = *static_cast<RhsData*>(user_data);
  d.cvode_message = std::string(module) + "::" + function + ": " + msg;
}

// CVodeGetReturnFlagName returns a malloc'ed string.
std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name ? name : std::to_string(flag);
  std::free(name);
  return s;
}

void check_flag(int flag, const char* call) {
  if (flag < 0) throw SundialsError(std::string(call) + " failed: " + flag_name(flag));
}
template <class T>
T check_ptr(T p, const char* call) {
  if (!p) throw SundialsError(std::string(call) + " returned null (out of memory?)");
  return p;
}

void record_profile(const CaseSpec& c, double mass_flow, double z, double lnp, ConveyProfile& p) {
  SectionState s;
  const double pressure = std::exp(lnp);
  section_state(c, mass_flow, z, pressure, s);
  p.z_m.push_back(z);
  p.pressure_pa.push_back(pressure);
  p.phi_b_rad.push_back(s.phi_b_rad);
  p.solid_fraction.push_back(s.solid_fraction);
  p.axial_velocity_m_s.push_back(s.axial_velocity_m_s);
  p.pitch_m.push_back(s.geometry.pitch_m);
  p.shaft_diameter_m.push_back(2 * s.geometry.shaft_radius_m);
}

}  // namespace

PressureIntegration integrate_pressure(const CaseSpec& c_in, double mass_flow_kg_s,
                                       const ConveyOptions& o, bool with_profile) {
  const CaseSpec c = with_effective_closure(c_in);
  PressureIntegration out;
  RhsData data;
  data.c = &c;
  data.mass_flow_kg_s = mass_flow_kg_s;
  data.inlet_pressure_pa = c.conveyor.inlet_pressure_pa;
  const double length = c.conveyor.length_m;
  // Direction: from the outlet when the forward problem is unstable (C > 0 at nonzero flow, see
  // ShootingDirection), else from the inlet. Either way ln_pressure_ratio = ln P(L) - ln P(0).
  const bool backward = o.direction == ShootingDirection::from_outlet ||
                        (o.direction == ShootingDirection::automatic &&
                         c.conveyor.compressibility > 0 && mass_flow_kg_s != 0);
  data.backward = backward;
  const double z_start = backward ? length : 0.0;
  const double p_start = backward ? c.conveyor.outlet_pressure_pa : c.conveyor.inlet_pressure_pa;
  const double ln_start = std::log(p_start);

  // Stops: the profile nodes strictly inside (0, L) and the far end, in the direction of travel.
  std::vector<double> stops = segment_ends(c);  // ascending, ends with L
  if (backward) {
    stops.pop_back();
    std::reverse(stops.begin(), stops.end());
    stops.push_back(0.0);
  }
  std::vector<double> outputs;
  if (with_profile) {
    const int n = std::max(2, o.profile_points);
    for (int k = 1; k < n; ++k) {
      const int j = backward ? n - 1 - k : k;
      outputs.push_back(j == n - 1 ? length : length * j / (n - 1));
    }
    record_profile(c, mass_flow_kg_s, z_start, ln_start, out.profile);
  }
  const auto before = [backward](double x, double y) { return backward ? x > y : x < y; };

  try {
    SUNContext raw_ctx = nullptr;
    check_flag(SUNContext_Create(nullptr, &raw_ctx), "SUNContext_Create");
    ContextPtr ctx(raw_ctx);
    VectorPtr y(check_ptr(N_VNew_Serial(2, ctx.get()), "N_VNew_Serial"));
    VectorPtr atol(check_ptr(N_VNew_Serial(2, ctx.get()), "N_VNew_Serial"));
    NV_Ith_S(y.get(), 0) = ln_start;
    NV_Ith_S(y.get(), 1) = 0.0;
    NV_Ith_S(atol.get(), 0) = o.absolute_tolerance;
    NV_Ith_S(atol.get(), 1) = o.absolute_tolerance * length;  // T~ is a length (m)
    CvodePtr mem(check_ptr(CVodeCreate(CV_ADAMS, ctx.get()), "CVodeCreate"));
    check_flag(CVodeSetErrHandlerFn(mem.get(), error_handler, &data), "CVodeSetErrHandlerFn");
    check_flag(CVodeInit(mem.get(), rhs, z_start, y.get()), "CVodeInit");
    check_flag(CVodeSetUserData(mem.get(), &data), "CVodeSetUserData");
    check_flag(CVodeSVtolerances(mem.get(), o.relative_tolerance, atol.get()), "CVodeSVtolerances");
    check_flag(CVodeSetMaxNumSteps(mem.get(), o.max_ode_steps), "CVodeSetMaxNumSteps");
    NonlinSolPtr nls(
        check_ptr(SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get()), "SUNNonlinSol_FixedPoint"));
    check_flag(CVodeSetNonlinearSolver(mem.get(), nls.get()), "CVodeSetNonlinearSolver");
    check_flag(CVodeRootInit(mem.get(), kRoots, range_roots), "CVodeRootInit");
    int directions[kRoots] = {-1, -1, -1};  // only crossings from inside (> 0) to outside
    check_flag(CVodeSetRootDirection(mem.get(), directions), "CVodeSetRootDirection");
    check_flag(CVodeSetNoInactiveRootWarn(mem.get()), "CVodeSetNoInactiveRootWarn");

    // The starting section itself may already be outside the range (nu is valid at both end
    // pressures, checked by convey: only the plunger limit).
    {
      SectionState s0;
      const SectionCheck k0 = section_state(c, mass_flow_kg_s, z_start, p_start, s0);
      if (k0 == SectionCheck::solid_fraction_out_of_range || k0 == SectionCheck::above_plunger) {
        out.range_exit = RangeExit::too_much_flow;
        out.failure_z_m = z_start;
        out.failure_pressure_pa = p_start;
        throw SundialsError(describe(k0, s0));
      }
    }

    VectorPtr yout(check_ptr(N_VClone(y.get()), "N_VClone"));
    std::size_t next_output = 0;
    long steps_before = 0;  // CVODE steps of the finished segments
    double a = z_start;
    for (std::size_t i = 0; i < stops.size(); ++i) {
      const double b = stops[i];
      check_flag(CVodeSetStopTime(mem.get(), b), "CVodeSetStopTime");
      sunrealtype t = a;
      auto advance = [&](double tout) {
        const int flag = CVode(mem.get(), tout, yout.get(), &t, CV_NORMAL);
        long steps = 0;
        if (CVodeGetNumSteps(mem.get(), &steps) == CV_SUCCESS) out.steps = steps_before + steps;
        if (flag == CV_ROOT_RETURN) {
          int found[kRoots] = {0, 0, 0};
          check_flag(CVodeGetRootInfo(mem.get(), found), "CVodeGetRootInfo");
          const double pressure = std::exp(NV_Ith_S(yout.get(), 0));
          SectionState s;
          section_state(c, mass_flow_kg_s, t, pressure, s);
          out.failure_z_m = t;
          out.failure_pressure_pa = pressure;
          if (found[2] != 0) {
            out.range_exit = RangeExit::too_much_flow;
            throw SundialsError(describe(SectionCheck::above_plunger, s));
          }
          // nu(P) is monotone in P and valid at both end pressures (checked by convey), so nu
          // leaving (0, 1] means a pressure above both ends or below both. From the inlet a high
          // pressure means too little flow; from the outlet too much (P(z) rises with m there).
          const bool high = pressure > p_start;
          out.range_exit = high != backward ? RangeExit::too_little_flow : RangeExit::too_much_flow;
          throw SundialsError(describe(SectionCheck::solid_fraction_out_of_range, s));
        }
        if (flag < 0) {
          if (data.violation) {
            out.range_exit = data.violation_side;
            out.failure_z_m = data.violation_z_m;
            out.failure_pressure_pa = data.violation_pressure_pa;
            throw SundialsError(data.violation_reason);
          }
          throw SundialsError(std::string("CVode failed at z = ") + std::to_string(t) +
                              " m: " + flag_name(flag) +
                              (data.cvode_message.empty() ? "" : " (" + data.cvode_message + ")"));
        }
      };
      while (next_output < outputs.size() && !before(b, outputs[next_output])) {
        advance(outputs[next_output]);
        record_profile(c, mass_flow_kg_s, outputs[next_output], NV_Ith_S(yout.get(), 0),
                       out.profile);
        ++next_output;
      }
      if (before(t, b)) advance(b);
      long steps = 0;
      check_flag(CVodeGetNumSteps(mem.get(), &steps), "CVodeGetNumSteps");
      steps_before += steps;  // the counters restart at CVodeReInit
      out.steps = steps_before;
      if (i + 1 < stops.size()) check_flag(CVodeReInit(mem.get(), b, yout.get()), "CVodeReInit");
      a = b;
    }
    const double y_end = NV_Ith_S(yout.get(), 0);
    out.ln_pressure_ratio = backward ? ln_start - y_end : y_end - ln_start;
    out.torque_n_m = 2 * kPi * c.geometry.barrel_radius_m * c.geometry.barrel_radius_m *
                     c.conveyor.inlet_pressure_pa * std::abs(NV_Ith_S(yout.get(), 1));
    if (backward) {
      auto& p = out.profile;
      for (auto* v : {&p.z_m, &p.pressure_pa, &p.phi_b_rad, &p.solid_fraction,
                      &p.axial_velocity_m_s, &p.pitch_m, &p.shaft_diameter_m})
        std::reverse(v->begin(), v->end());
    }
    out.ok = true;
  } catch (const SundialsError& e) {
    out.ok = false;
    out.message = e.what();
    out.profile = ConveyProfile{};
  }
  return out;
}

}  // namespace screwflow
