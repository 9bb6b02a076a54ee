// The Python module `screwflow` (pybind11): load_case, solve, sweep, batch, read_dem.
//
// Results are the same JSON objects as the command line's (solve --json, convey --json, batch
// lines, sweep columns), converted to Python by the json module, so a dict from solve() has exactly
// the keys and values of `screwflow solve --json`. Bad input raises screwflow.InputError with the
// CLI's message (without its "screwflow: bad input: " prefix). Solves run with the GIL released;
// sweep() and batch() solve their points on OpenMP threads (OMP_NUM_THREADS, or threads=N).

#include <omp.h>

#include <cmath>
#include <cstddef>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <nlohmann/json.hpp>

#include "cli/batch_table.hpp"
#include "cli/common.hpp"
#include "cli/result_json.hpp"
#include "cli/sweep_columns.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/core/version.hpp"
#include "screwflow/dem/output.hpp"
#include "screwflow/design/design.hpp"
#include "screwflow/model/solve.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using namespace screwflow;

namespace {

// A case: the text read once, its source name, the overrides applied, and the parsed CaseSpec.
struct PyCase {
  cli::BatchCase base;
  CaseSpec spec;
  py::dict overrides;
};

// Python -> JSON: the values a run table may hold (str, bool, int, float, numpy scalars).
nlohmann::json to_json_value(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) return v.cast<long long>();
  if (py::isinstance<py::float_>(v)) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "item") && py::hasattr(v, "dtype")) return to_json_value(v.attr("item")());
  // Anything else is reported by the run-table rules ("must be a string, number or boolean").
  return nlohmann::json::array();
}

// A dict of overrides -> one JSON Lines row of the batch table (the same rules and messages).
std::string row_line(const py::dict& d) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : d) j[py::str(k).cast<std::string>()] = to_json_value(v);
  return j.dump();
}

cli::BatchRow parse_row(const py::dict& d, const std::string& source) {
  auto rows = cli::parse_batch_table(row_line(d), source);
  return std::move(rows.at(0));
}

py::object from_json(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

PyCase load_case_py(const std::string& path, const py::object& overrides) {
  PyCase c;
  std::vector<std::string> sets;
  if (!overrides.is_none()) {
    c.overrides = overrides.cast<py::dict>();
    const cli::BatchRow row = parse_row(c.overrides, "overrides");
    if (!row.error.empty()) throw cli::UsageError(row.error);
    sets = row.sets;
  }
  py::gil_scoped_release nogil;
  c.base = cli::read_batch_case(path, sets);
  c.spec = parse_case(c.base.text, c.base.source, c.base.sets);
  return c;
}

py::dict solve_py(const PyCase& c) {
  nlohmann::json j;
  {
    py::gil_scoped_release nogil;
    const SolveResult r = solve(c.spec);
    j = cli::result_json(c.spec, r);
    cli::require_finite(j);
  }
  return from_json(j);
}

void set_threads(int threads) {
  if (threads < 0) throw cli::UsageError("threads = " + std::to_string(threads) + ": must be >= 0");
  if (threads > 0) omp_set_num_threads(threads);
}

// sweep(case, {key: array}): the arrays (1-D, broadcast against each other) give the points; each
// point is the case with set_parameters() of the keys (as `sweep --param`), solved on the threads.
py::dict sweep_py(const PyCase& c, const py::dict& values, int threads) {
  if (values.size() == 0) throw cli::UsageError("sweep: give at least one key and its values");
  std::vector<std::string> keys;
  std::vector<py::array_t<double>> arrays;
  std::size_t n = 1;
  for (const auto& [k, v] : values) {
    const std::string key = py::str(k).cast<std::string>();
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
    if (!a) throw cli::UsageError("sweep: the values of '" + key + "' are not numbers");
    if (a.ndim() > 1)
      throw cli::UsageError("sweep: the values of '" + key + "' must be a number or a 1-D array");
    const std::size_t m = a.ndim() == 0 ? 1 : static_cast<std::size_t>(a.shape(0));
    if (m != 1 && n != 1 && m != n)
      throw cli::UsageError("sweep: '" + key + "' has " + std::to_string(m) +
                            " values, the keys before it " + std::to_string(n) +
                            " (the arrays must have one length, or one value)");
    if (m != 1) n = m;
    keys.push_back(design::canonical_key(key));
    arrays.push_back(a);
  }
  design::check_sweep_size(static_cast<double>(n), "sweep", "the arrays' length");
  set_threads(threads);
  struct Point {
    std::vector<design::Assignment> values;
    CaseSpec spec;
    nlohmann::json row;
  };
  std::vector<Point> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const auto& a = arrays[k];
      const double v = a.size() == 1 ? a.data()[0] : a.data()[i];
      if (!std::isfinite(v))
        throw InputError("sweep", keys[k], std::to_string(v), "must be a finite number");
      points[i].values.emplace_back(keys[k], v);
    }
    points[i].spec = c.spec;
    design::set_parameters(points[i].spec, points[i].values);  // bad input before any solve
  }
  {
    py::gil_scoped_release nogil;
    const long count = static_cast<long>(n);
    std::vector<std::string> errors(n);
#pragma omp parallel for schedule(dynamic)
    for (long i = 0; i < count; ++i) {
      try {
        const SolveResult r = solve(points[i].spec);
        points[i].row = cli::sweep_row(points[i].values, points[i].spec, r);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
    for (const auto& e : errors)
      if (!e.empty()) throw std::runtime_error(e);
  }
  // Columns: the swept keys ("sweep.<key>"), then cli::sweep_columns(); numbers as float64 (NaN
  // for an empty cell), solver.iterations as int64, text as arrays of str.
  py::module_ np = py::module_::import("numpy");
  py::dict out;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    py::array_t<double> a(static_cast<py::ssize_t>(n));
    for (std::size_t i = 0; i < n; ++i) a.mutable_data()[i] = points[i].values[k].second;
    out[py::str("sweep." + keys[k])] = a;
  }
  for (const auto& col : cli::sweep_columns()) {
    if (col.kind == cli::ColumnKind::text) {
      py::list l;
      for (const auto& p : points) {
        const auto& v = p.row.at(col.name);
        l.append(v.is_null() ? std::string() : v.get<std::string>());
      }
      out[py::str(col.name)] = np.attr("array")(l, "dtype"_a = "str");
    } else if (col.kind == cli::ColumnKind::integer) {
      py::array_t<long long> a(static_cast<py::ssize_t>(n));
      for (std::size_t i = 0; i < n; ++i) {
        const auto& v = points[i].row.at(col.name);
        a.mutable_data()[i] = v.is_null() ? 0 : v.get<long long>();
      }
      out[py::str(col.name)] = a;
    } else {
      py::array_t<double> a(static_cast<py::ssize_t>(n));
      for (std::size_t i = 0; i < n; ++i) {
        const auto& v = points[i].row.at(col.name);
        a.mutable_data()[i] = v.is_number() ? v.get<double>() : std::nan("");
      }
      out[py::str(col.name)] = a;
    }
  }
  return out;
}

// batch(case, rows): the lines of `screwflow batch` as dicts, in row order.
py::list batch_py(const PyCase& c, const py::iterable& rows, const std::string& command,
                  bool timings, int threads) {
  const cli::BatchCommand cmd = cli::parse_batch_command(command);
  std::vector<cli::BatchRow> parsed;
  std::size_t index = 0;
  for (const auto& r : rows) {
    const std::string source = "rows[" + std::to_string(index++) + "]";
    if (!py::isinstance<py::dict>(r)) {
      cli::BatchRow bad;
      bad.overrides = nlohmann::json::object();
      bad.error = source + ": not a dict of case keys";
      parsed.push_back(std::move(bad));
      continue;
    }
    parsed.push_back(parse_row(r.cast<py::dict>(), source));
  }
  set_threads(threads);
  nlohmann::json all = nlohmann::json::array();
  {
    py::gil_scoped_release nogil;
    const long count = static_cast<long>(parsed.size());
    std::vector<nlohmann::json> out(parsed.size());
#pragma omp parallel for schedule(dynamic)
    for (long i = 0; i < count; ++i) {
      bool solved = false;
      out[i] =
          cli::batch_row_json(c.base, static_cast<std::size_t>(i), parsed[i], cmd, timings, solved);
    }
    for (auto& j : out) all.push_back(std::move(j));
  }
  return from_json(all);
}

// read_dem(dir): summary.json as a dict, profiles.csv and walls.csv as dicts of numpy arrays.
py::dict read_dem_py(const std::string& dir) {
  std::string summary_text;
  std::vector<dem::RadialBin> profiles;
  std::vector<dem::WallRow> walls;
  {
    py::gil_scoped_release nogil;
    (void)dem::read_dem_summary(dir);  // checks the keys every summary has
    summary_text =
        read_input_file(dir + "/summary.json", kMaxDataFileBytes, "DEM summary (summary.json)");
    profiles = dem::read_dem_profiles(dir);
    walls = dem::read_dem_walls(dir);
  }
  const auto column = [](const auto& rows, auto field) {
    py::array_t<double> a(static_cast<py::ssize_t>(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) a.mutable_data()[i] = field(rows[i]);
    return a;
  };
  using RB = dem::RadialBin;
  using WR = dem::WallRow;
  py::dict p;
  p["r_m"] = column(profiles, [](const RB& b) { return b.r_m; });
  p["solid_fraction"] = column(profiles, [](const RB& b) { return b.solid_fraction; });
  p["v_z_m_s"] = column(profiles, [](const RB& b) { return b.v_z_m_s; });
  p["v_theta_m_s"] = column(profiles, [](const RB& b) { return b.v_theta_m_s; });
  p["pressure_pa"] = column(profiles, [](const RB& b) { return b.pressure_pa; });
  py::dict w;
  py::list surfaces;
  for (const auto& r : walls) surfaces.append(dem::to_string(r.surface));
  w["surface"] = py::module_::import("numpy").attr("array")(surfaces, "dtype"_a = "str");
  w["coordinate_m"] = column(walls, [](const WR& r) { return r.bin.coordinate_m; });
  w["pressure_pa"] = column(walls, [](const WR& r) { return r.bin.pressure_pa; });
  w["pressure_stderr_pa"] = column(walls, [](const WR& r) { return r.bin.pressure_stderr_pa; });
  w["shear_pa"] = column(walls, [](const WR& r) { return r.bin.shear_pa; });
  py::array_t<long long> samples(static_cast<py::ssize_t>(walls.size()));
  for (std::size_t i = 0; i < walls.size(); ++i) samples.mutable_data()[i] = walls[i].bin.samples;
  w["samples"] = samples;
  py::dict out;
  out["summary"] = py::module_::import("json").attr("loads")(summary_text);
  out["profiles"] = p;
  out["walls"] = w;
  return out;
}

}  // namespace

PYBIND11_MODULE(screwflow, m) {
  m.doc() =
      "screwflow: granular flow in screw conveyors (rigid-plug model, conveying, DEM results).\n"
      "load_case(path, overrides) -> Case; solve(case) -> dict (the keys of `screwflow solve "
      "--json`);\nsweep(case, {key: array}) -> dict of numpy arrays (the sweep columns); "
      "batch(case, rows) -> list of dicts\n(the lines of `screwflow batch`); read_dem(dir) -> "
      "dict (summary, profiles, walls).";
  m.attr("__version__") = version();
  m.attr("git_commit") = git_commit();
  m.attr("schema_version") = kSchemaVersion;

  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Bad input: a case file, an override, a run-table row or an argument that breaks a rule "
      "(the message names the source, key, value and rule, as the command line's).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const cli::UsageError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    }
  });

  py::class_<PyCase>(m, "Case", "A case read from a TOML case file, with overrides applied")
      .def_property_readonly("name", [](const PyCase& c) { return c.spec.name; })
      .def_property_readonly("source", [](const PyCase& c) { return c.base.source; })
      .def_property_readonly("overrides", [](const PyCase& c) { return c.overrides; })
      .def_property_readonly("closure",
                             [](const PyCase& c) { return to_string(c.spec.model.closure); })
      .def(
          "to_dict", [](const PyCase& c) { return from_json(cli::case_json(c.spec)); },
          "The case as the \"case\" object of solve --json")
      .def("__repr__", [](const PyCase& c) {
        return "<screwflow.Case '" + c.spec.name + "' from '" + c.base.source + "'>";
      });

  m.def(
      "load_case", &load_case_py, "path"_a, "overrides"_a = py::none(),
      "Reads a TOML case file; overrides {\"section.key\": value} act as --set section.key=value");
  m.def("solve", &solve_py, "case"_a,
        "Solves the case: a dict with exactly the keys of `screwflow solve --json`");
  m.def("sweep", &sweep_py, "case"_a, "values"_a, "threads"_a = 0,
        "Solves the case at every point of {key: array} (the arrays broadcast against each other; "
        "keys as for `sweep --param`): a dict of numpy arrays, one per sweep column");
  m.def("batch", &batch_py, "case"_a, "rows"_a, "command"_a = "solve", "timings"_a = false,
        "threads"_a = 0,
        "Runs every row (a dict of overrides) as `screwflow batch` does: a list of dicts, the "
        "output lines in row order (command 'solve' or 'convey')");
  m.def("read_dem", &read_dem_py, "dir"_a,
        "Reads a DEM result directory: {'summary': dict, 'profiles': {column: array}, 'walls': "
        "{column: array}}");
}
