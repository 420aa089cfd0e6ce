// wtsim._core: the C++ half of the Python package (python/wtsim, README "Python"). Each function
// makes the library calls a command makes (load the config with its overrides, trim, fly, linearise)
// and hands back plain values and numpy arrays; python/wtsim/__init__.py turns them into
// DataFrames and dicts. Every call loads its config afresh, as a command does, and releases the
// GIL while the C++ code runs (nothing in it touches Python objects).
//
// Errors: a config error is wtsim.ConfigError (a ValueError) with the loader's message
// ("file:line:col: key.path: expected ..., found ..."); an unusable run directory is
// wtsim.RunDirError (a ValueError); an unknown case, IMU or a wind out of range is a ValueError;
// a solver failure (a trim that does not converge) a RuntimeError.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "controllers/control_law.hpp"
#include "models/common/units.hpp"
#include "sim/analysis/stability.hpp"
#include "sim/batch.hpp"
#include "sim/config/load.hpp"
#include "sim/linearize.hpp"
#include "sim/run_dir.hpp"
#include "sim/simulation.hpp"
#include "sim/trim.hpp"
#include "wtsim/version.hpp"

namespace py = pybind11;

namespace wtsim::python {
namespace {

/// The config with the overrides (`--set` texts), every failure a ConfigError: one that is not a
/// ConfigError already (an I/O error below the loader) names the root file first, as the CLI does.
sim::Scenario load(const std::string& path, const std::vector<std::string>& overrides) {
  try {
    return sim::load_scenario(path, overrides);
  } catch (const yamlcfg::ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw yamlcfg::ConfigError(yamlcfg::Mark{path, 0, 0}, "", e.what());
  }
}

/// "a, b, c": the names a config offers, for an error message.
template <class Range, class Name>
std::string names_of(const Range& r, Name name) {
  std::string out;
  for (const auto& x : r) out += (out.empty() ? "" : ", ") + name(x);
  return out;
}

const sim::CaseSpec& find_case(const sim::Scenario& sc, const std::string& id) {
  for (const auto& c : sc.cases)
    if (c.id == id) return c;
  throw py::value_error("unknown case \"" + id + "\" (the config has " +
                        names_of(sc.cases, [](const sim::CaseSpec& c) { return c.id; }) + ")");
}

const models::SuiteParams& find_imu(const sim::Scenario& sc, const std::string& imu) {
  const auto it = sc.imus.find(imu);
  if (it != sc.imus.end()) return it->second;
  throw py::value_error("unknown sensor variant \"" + imu + "\" (the config has " +
                        names_of(sc.imus, [](const auto& kv) { return kv.first; }) + ")");
}

/// `wtsim trim --wind` and `wtsim stability --wind` accept [0.1, 100] m/s.
void check_wind(double wind_mps) {
  if (!(wind_mps >= 0.1 && wind_mps <= 100.0))
    throw py::value_error("wind_mps: expected a finite number in [0.1, 100], found " + std::to_string(wind_mps));
}

/// The time history in the file's units, as the CSV writer receives it.
struct Rows final : sim::RowSink {
  std::vector<std::string> columns;
  std::vector<double> values;  ///< row-major
  void begin(const std::vector<std::string>& c) override { columns = c; }
  void row(const double* v, std::size_t n) override { values.insert(values.end(), v, v + n); }
};

/// One run as `wtsim run` flies it at global seed `global_seed` (default: the config's run.seed,
/// what the batch flies without --seed): the run's own seed derived from it and the case id.
/// Returns (columns, rows × columns array, info).
py::tuple simulate(const std::string& config, const std::string& case_id, const std::string& imu,
                   const std::vector<std::string>& overrides, std::optional<std::uint64_t> global_seed) {
  Rows rows;
  sim::RunResult result;
  std::uint64_t global = 0, seed = 0;
  {
    py::gil_scoped_release nogil;
    const sim::Scenario sc = load(config, overrides);
    const sim::CaseSpec& cs = find_case(sc, case_id);
    const models::SuiteParams& suite = find_imu(sc, imu);
    global = global_seed.value_or(sc.run.seed);
    seed = sim::case_seed(global, cs.id);
    rows.values.reserve(static_cast<std::size_t>(cs.duration_s * sc.run.log_rate_hz + 2) *
                        sim::time_history_columns(sc).size());
    result = sim::simulate(sc, cs, suite, seed, &rows);
  }
  const std::size_t m = rows.columns.size(), n = m ? rows.values.size() / m : 0;
  py::array_t<double> data({n, m});
  std::copy(rows.values.begin(), rows.values.end(), data.mutable_data());
  py::dict info;
  info["status"] = sim::to_string(result.status);
  info["message"] = result.message;
  info["sim_s"] = result.sim_s;
  info["global_seed"] = global;
  info["seed"] = seed;
  return py::make_tuple(rows.columns, data, info);
}

/// `wtsim trim --wind`'s keys and values, at full precision (the YAML prints 9 digits).
py::dict trim(const std::string& config, double wind_mps, const std::vector<std::string>& overrides) {
  check_wind(wind_mps);
  std::vector<std::string> cables;
  sim::TrimResult t;
  {
    py::gil_scoped_release nogil;
    const sim::Scenario sc = load(config, overrides);
    for (const auto& c : sc.plant.cables) cables.push_back(c.name);
    t = sim::trim(sc, wind_mps);
  }
  const double deg = units::kDegPerRad;
  py::dict d;
  d["wind_mps"] = t.wind_mps;
  d["alpha_deg"] = t.alpha * deg;
  d["beta_deg"] = t.beta * deg;
  d["phi_deg"] = t.euler(0) * deg;
  d["theta_deg"] = t.euler(1) * deg;
  d["psi_deg"] = t.euler(2) * deg;
  d["de_deg"] = t.surfaces(0) * deg;
  d["da_deg"] = t.surfaces(1) * deg;
  d["dr_deg"] = t.surfaces(2) * deg;
  d["x_m"] = t.x(0);
  d["y_m"] = t.x(1);
  d["z_m"] = t.x(2);
  for (std::size_t i = 0; i < cables.size(); ++i) d[py::str("T_" + cables[i] + "_N")] = t.tensions_N[i];
  d["residual_max"] = t.residual_max;
  d["iterations"] = t.iterations;
  return d;
}

/// The modes as columns, named and filled as `wtsim stability --format csv` prints them (full
/// precision here; phase_fraction only for the sampled rows, NaN for the continuous ones).
py::dict mode_columns(const std::vector<sim::ModeRow>& rows) {
  std::vector<std::string> sas, model, imu, mode, clock;
  std::vector<double> re, im, f, zeta, zr, zi, period, phase;
  std::vector<int> unstable;
  for (const auto& r : rows) {
    unstable.push_back(sim::unstable(r) ? 1 : 0);
    sas.push_back(r.sas); model.push_back(r.model); imu.push_back(r.imu); mode.push_back(r.mode); clock.push_back(r.clock);
    re.push_back(r.s.real()); im.push_back(r.s.imag()); f.push_back(r.freq_hz); zeta.push_back(r.damping);
    zr.push_back(r.z.real()); zi.push_back(r.z.imag()); period.push_back(r.period_s);
    phase.push_back(r.model == "sampled" ? r.phase_fraction : NAN);
  }
  py::dict d;
  d["sas"] = sas; d["model"] = model; d["imu"] = imu;
  d["real_1_s"] = re; d["imag_rad_s"] = im; d["freq_hz"] = f; d["damping"] = zeta; d["mode"] = mode;
  d["z_real"] = zr; d["z_imag"] = zi; d["z_period_s"] = period; d["clock"] = clock; d["phase_fraction"] = phase;
  d["unstable"] = unstable;
  return d;
}

/// The linear model about the trim at `wind_mps`. sas: the continuous loop closed by the SAS
/// (closed_loop_sas: the plant's 15 states and the law's integrators in use; the inputs are
/// commands added to the law's), else the plant. imu (with sas only, empty for none): the sampled
/// loop's modes with that sensor variant, after the continuous ones, as `wtsim stability` lists them.
py::dict linearize(const std::string& config, double wind_mps, bool sas, const std::string& imu,
                   const std::vector<std::string>& overrides) {
  check_wind(wind_mps);
  sim::LinearModel lm;
  Eigen::MatrixXd A, B, C, D;
  std::vector<std::string> states;
  std::vector<sim::ModeRow> modes;
  {
    py::gil_scoped_release nogil;
    const sim::Scenario sc = load(config, overrides);
    if (!imu.empty()) find_imu(sc, imu);
    lm = sim::linearize(sc, sim::trim(sc, wind_mps));
    states = lm.states;
    if (sas) {
      A = sim::closed_loop_sas(sc, lm);
      const auto integrates = sc.law->linear_gains().integrates;  // ∫z, ∫y: closed_loop_sas's order
      if (integrates[0]) states.push_back("int_z");
      if (integrates[1]) states.push_back("int_y");
      B = Eigen::MatrixXd::Zero(A.rows(), lm.B.cols());
      B.topRows(lm.B.rows()) = lm.B;
      C = Eigen::MatrixXd::Zero(lm.C.rows(), A.cols());
      C.leftCols(lm.C.cols()) = lm.C;
      D = lm.D;
    } else {
      A = lm.A; B = lm.B; C = lm.C; D = lm.D;
    }
    modes = sim::continuous_modes(sc, lm, sas);
    if (sas && !imu.empty())
      for (const auto& r : sim::sampled_modes(sc, lm, imu)) modes.push_back(r);
  }
  py::dict d;
  d["A"] = A; d["B"] = B; d["C"] = C; d["D"] = D;
  d["states"] = states; d["inputs"] = lm.inputs; d["outputs"] = lm.outputs;
  d["step_disagreement"] = lm.max_step_disagreement;
  sim::sort_by_mode(modes);  // as wtsim stability prints them
  d["modes"] = mode_columns(modes);
  return d;
}

/// A finished `wtsim run` directory, checked as `wtsim identify` and `report` check it (manifest
/// present and valid, every file listed with its SHA-256, no unlisted run file).
void verify_run_dir(const std::string& dir) {
  py::gil_scoped_release nogil;
  sim::run_dir::verify_finished(dir);
}

}  // namespace
}  // namespace wtsim::python

PYBIND11_MODULE(_core, m) {
  using namespace wtsim::python;
  m.doc() = "wtsim's C++ core: config loading, runs, trim and linearisation (use the wtsim package)";
  m.attr("__version__") = wtsim::kVersion;
  py::register_exception<wtsim::yamlcfg::ConfigError>(m, "ConfigError", PyExc_ValueError);
  py::register_exception<wtsim::sim::run_dir::ManifestError>(m, "RunDirError", PyExc_ValueError);
  m.def("simulate", &simulate, py::arg("config"), py::arg("case"), py::arg("imu"), py::arg("overrides"),
        py::arg("global_seed") = py::none(), "(columns, rows x columns float64 array, info dict) of one run");
  m.def("trim", &trim, py::arg("config"), py::arg("wind_mps"), py::arg("overrides"),
        "the trim as `wtsim trim` prints it, as a dict");
  m.def("linearize", &linearize, py::arg("config"), py::arg("wind_mps"), py::arg("sas"), py::arg("imu"),
        py::arg("overrides"), "A, B, C, D, names and modes of the linear model as a dict");
  m.def("verify_run_dir", &verify_run_dir, py::arg("dir"), "raises RunDirError unless DIR is a finished run directory");
}
