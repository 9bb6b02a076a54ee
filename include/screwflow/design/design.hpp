#pragma once
// Design studies over the rigid-plug model: parameter sweeps and optimisation of the screw
// geometry. Everything here calls solve() (screwflow/model/solve.hpp) and knows nothing about the closure
// inside it, so a closure that lands in the model later works here unchanged.
//
// Parameters are named by their case-file keys ("geometry.pitch_ratio", "friction.flight", ...) and
// are set directly on a CaseSpec (not by re-reading the case file with --set overrides). This is
// what lets a sweep over geometry.pitch_ratio start from a case file that gives geometry.pitch (an
// override would be a "contradicts geometry.pitch" input error): pitch and pitch_ratio both set
// pitch_m, and speed_rpm and speed_rad_s both set speed_rad_s. See parameter_keys() for the list
// and the rules.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "screwflow/case/case.hpp"
#include "screwflow/model/solve.hpp"

namespace screwflow::design {

// One (key, value) assignment, value in the key's case-file unit (SI; rpm for operation.speed_rpm).
using Assignment = std::pair<std::string, double>;

// The numeric keys that set_parameters() accepts, each with a one-line description.
std::vector<std::pair<std::string, std::string>> parameter_keys();

// "pitch_ratio" -> "geometry.pitch_ratio", "shaft_ratio" -> "geometry.shaft_ratio", ... (a key that
// already has a section is returned unchanged). Throws InputError for an unknown key.
std::string canonical_key(const std::string& key);

// Applies the assignments to c, then validate_case(c). Absolute geometry (diameters, pitch) is
// applied before ratios, so {pitch_ratio, barrel_diameter} gives the asked p/D whatever the order;
// changing geometry.barrel_diameter alone keeps the pitch in metres (and the shaft diameter) fixed.
// Throws InputError (source = c.source) for an unknown key or a value that breaks a case rule.
void set_parameters(CaseSpec& c, const std::vector<Assignment>& values);

// ---------------------------------------------------------------------------------------------
// Sweeps

struct SweepAxis {
  std::string key;  // any key of parameter_keys()
  double from = 0.0;
  double to = 0.0;
  int points = 11;  // >= 1; points == 1 gives `from`
  // from + i (to - from) / (points - 1), rounded to 15 significant digits (ends exact)
  std::vector<double> values() const;
};

// The most points one sweep holds (closures x points x points2, also a Python sweep's array
// length): every point is built and its result kept before anything is written, about 15 kB each,
// so 1e5 points take about 1.5 GB. check_sweep_size throws InputError (source, option) beyond it.
inline constexpr double kMaxSweepPoints = 1e5;
void check_sweep_size(double points, const std::string& source, const std::string& option);

struct SweepSpec {
  SweepAxis param;
  std::optional<SweepAxis> param2;  // a two-way table: param varies fastest
  std::vector<Closure> closures;    // one sweep per closure; empty = the case's closure
};

struct SweepPoint {
  Closure closure = Closure::frictionless;  // the closure asked for (model.closure of this point)
  std::vector<Assignment> values;           // param (and param2) at this point
  CaseSpec spec;                            // the case that was solved
  SolveResult result;
};

// Solves every point (closure-major, then param2, then param) in one OpenMP parallel loop (the
// closed forms and the QP closures concurrently; Ipopt closures one at a time, see solve.hpp). The
// points are solved independently and stored by index, so the result is the same for any thread
// count. All points are built and validated before any is solved: bad input throws InputError and
// solves nothing.
std::vector<SweepPoint> run_sweep(const CaseSpec& base, const SweepSpec& spec);

// ---------------------------------------------------------------------------------------------
// Optimisation

enum class Objective {
  discharge,   // maximise the bulk discharge Q (m^3/s)
  efficiency,  // maximise Q / P, P the drive power (W; W/Pa per unit barrel pressure without one)
  specific_energy,  // minimise P / (mass discharge) (J/kg; J/(kg Pa) without a barrel pressure)
  // At a target capacity (OptimizeOptions::target_capacity): each design runs at the screw speed
  // that delivers the capacity (solve_for_capacity), and the drive power omega n T P / eta over
  // the conveyor is minimised: W with operation.length and a barrel pressure; without a length
  // per metre of screw (W/m); without a pressure per unit barrel pressure (/Pa).
  power,
};
const char* to_string(Objective o);
Objective parse_objective(const std::string& s);  // throws InputError

enum class GlobalStage {
  grid,    // a bracketing sweep: the best point of a regular grid, then polish inside its cell
  direct,  // NLopt GN_DIRECT_L on the whole box, then polish around its best point
};

struct DesignVariable {
  std::string key;  // a parameter key ("pitch_ratio" is short for "geometry.pitch_ratio")
  double lower = 0.2;
  double upper = 8.0;
};

struct OptimizeOptions {
  Objective objective = Objective::discharge;
  std::vector<DesignVariable> variables{{"geometry.pitch_ratio", 0.2, 8.0}};
  std::optional<double> max_power_w;         // P <= max (needs operation.barrel_pressure)
  std::optional<double> min_discharge_m3_s;  // Q >= min (bulk)
  // Objective::power only: the capacity every design is run at, kg/s (mass flow) or, when
  // target_volumetric, m^3/s (bulk volume flow), as solve_for_capacity (screwflow/model/solve.hpp).
  std::optional<double> target_capacity;
  bool target_volumetric = false;
  GlobalStage global = GlobalStage::grid;
  // Grid stage: points per variable (>= 3), fewer when the grid would exceed 441 points.
  // 0 = automatic: 41 for the closed forms (microseconds a solve), 21 for the numerical closures
  // (least_squares, bounds, paper: a fraction of a millisecond by QP, milliseconds by Ipopt).
  int grid_points = 0;
  int direct_evaluations = 400;  // evaluation budget of the DIRECT stage
  // Local polish: NLopt LN_BOBYQA without constraints, LN_COBYLA with them, inside the bracket
  // found by the global stage. It stops when a step changes every variable by less than xtol_rel *
  // |x| (NLopt xtol_rel), or after max_evaluations model solves. 0 = automatic: 1e-11 for the
  // closed forms; 1e-7 for the numerical closures, whose solutions carry a solver tolerance (polishing
  // further only spends solves on noise).
  double xtol_rel = 0.0;
  int max_evaluations = 500;
  double constraint_tol_rel = 1e-9;  // constraint tolerance, relative to the constraint's bound
};

struct OptimizeResult {
  // converged: a feasible optimum was found (the local stage may still have stopped on its budget;
  // see stopping_reason); infeasible: no evaluated point satisfies the constraints; failed: no
  // usable solve at all (see message).
  Status status = Status::failed;
  std::string message;
  std::vector<Assignment> optimum;  // variable key -> value
  double objective = 0.0;           // in the objective's unit (see objective_unit)
  std::string objective_unit;
  int evaluations = 0;  // model solves, all stages
  int global_evaluations = 0;
  std::string algorithm;        // e.g. "grid(41) + NLopt LN_BOBYQA"
  std::string stopping_reason;  // NLopt's stopping reason of the local stage
  CaseSpec best_case;
  SolveResult best;
  double seconds = 0.0;
};

// Throws InputError for bad options (unknown key, empty or inverted bounds, --max-power without a
// barrel pressure, ...). Never throws for a solve that fails: that point is penalised and counted.
OptimizeResult optimize(const CaseSpec& base, const OptimizeOptions& options);

}  // namespace screwflow::design

namespace screwflow::design {

// ---------------------------------------------------------------------------------------------
// Plots (gnuplot)

// The gnuplot script that draws a sweep: three panels against the (first) parameter, scaled axial
// velocity V_a / (omega r_b), bulk discharge (m^3/h) and drive power (W, or W/Pa without a barrel
// pressure), one curve per closure (and per value of the second parameter); stick points are
// crosses on the axis with shaded bands over the stick ranges, failed points are gaps, and the
// largest discharge of each curve is circled. The data are inline, so the script is self-contained.
// terminal is "svg", "png" or "pdf" (plot_format_for); output_path is written by gnuplot.
std::string sweep_plot_script(const std::vector<SweepPoint>& points, const SweepSpec& spec,
                              const std::string& terminal, const std::string& output_path);

// Draws the sweep to path (.svg, .png or .pdf) by running gnuplot (the executable named by the
// SCREWFLOW_GNUPLOT environment variable, else "gnuplot" on PATH). The image is written to a
// temporary file beside path and renamed over it, so a reader never sees half an image.
// Throws InputError for another extension, std::runtime_error if gnuplot fails (with its message).
void write_sweep_plot(const std::vector<SweepPoint>& points, const SweepSpec& spec,
                      const std::string& path);

// "svg", "png" or "pdf" from the file name (plot_format_for in screwflow/report/gnuplot.hpp); throws
// InputError otherwise.
std::string plot_terminal_for(const std::string& path);

}  // namespace screwflow::design
