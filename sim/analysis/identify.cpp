#include "sim/analysis/identify.hpp"
#include "sim/analysis/identification_model.hpp"
#include "sim/analysis/filter_error.hpp"
#include "models/common/units.hpp"
#include "models/common/butterworth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "models/aero.hpp"
#include "models/cable.hpp"
#include "models/plant.hpp"
#include "models/sensors/stages.hpp"
#include "models/sensors/suite.hpp"
#include "sim/batch.hpp"
#include "sim/config/load.hpp"
#include "sim/io/csv.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/files.hpp"
#include "sim/rk4.hpp"
#include "sim/run_dir.hpp"
#include "sim/thread_pool.hpp"

namespace wtsim::sim {

const char* to_string(IdentifyMethod m) {
  switch (m) {
    case IdentifyMethod::equation_error: return "equation_error";
    case IdentifyMethod::output_error: return "output_error";
    case IdentifyMethod::both: return "both";
    case IdentifyMethod::filter_error: return "filter_error";
    case IdentifyMethod::all: return "all";
  }
  return "?";
}

namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Reading a run directory.

/// One time history, columns by name (the record's own units).
struct Record {
  std::string case_id, imu, path;
  const CaseSpec* cs = nullptr;
  std::map<std::string, std::vector<double>> col;
  std::size_t n = 0;
  const std::vector<double>& at(const std::string& name) const {
    const auto it = col.find(name);
    if (it == col.end()) throw std::invalid_argument(path + ": no column " + name);
    return it->second;
  }
  bool has(const std::string& name) const { return col.count(name) > 0; }
  /// A column of the recorder table in SI units (the file holds it in the table's unit).
  std::vector<double> si(const ColumnDef& d) const {
    std::vector<double> v = at(d.name);
    for (double& x : v) x = to_si(d.unit, x);
    return v;
  }
};

Record read_record(const std::string& path) {
  std::string text;
  try {
    text = run_dir::read_bytes(path);
  } catch (const std::runtime_error&) {
    throw std::invalid_argument(path + ": cannot be read");
  }
  if (text.empty()) throw std::invalid_argument(path + ": empty file");
  Record r;
  r.path = path;
  std::vector<std::string> names;
  std::vector<std::vector<double>*> cols;
  try {
    io::read_csv(text, [&](const io::CsvRecord& rec) {
      if (rec.line == 1) {  // the header
        names = rec.fields;
        for (const auto& nm : names) cols.push_back(&r.col[nm]);
        return;
      }
      if (rec.text.empty()) return;
      const std::string at = path + ":" + std::to_string(rec.line) + ": ";
      for (std::size_t j = 0; j < rec.fields.size() && j < names.size(); ++j) {
        const auto v = io::parse_number(rec.fields[j], false);  // nan/inf as the writer writes them
        if (!v) throw std::invalid_argument(at + "column " + names[j] + ": not a number");
        cols[j]->push_back(*v);
      }
      if (rec.fields.size() != names.size())
        throw std::invalid_argument(at + "expected " + std::to_string(names.size()) + " cells");
    });
  } catch (const io::CsvError& e) {
    throw std::invalid_argument(path + ":" + e.what());
  }
  r.n = cols.empty() ? 0 : cols[0]->size();
  return r;
}

// ---------------------------------------------------------------------------------------------
// Signal conditioning.

/// Zero-phase low-pass: 4th-order Butterworth as two biquads (bilinear transform with prewarping,
/// section damping cos(π/8) and cos(3π/8)), run forward and then backward. Each pass starts from
/// the steady state at its first sample, so a record that begins and ends at rest has no start-up
/// transient.
std::vector<double> lowpass(const std::vector<double>& x, double fs_hz, double fc_hz) {
  if (x.size() < 3 || !(fc_hz > 0) || fc_hz >= 0.5 * fs_hz) return x;
  const std::vector<Biquad> s = butterworth_biquads(4, fc_hz, fs_hz, Pass::low);
  auto pass = [&](std::vector<double>& y) {
    const double y0 = y.front();  // unit DC gain: the deviation from y0 starts at rest
    for (const Biquad& b : s) {
      double z1 = 0, z2 = 0;  // direct form II transposed
      for (double& v : y) {
        const double in = v - y0;
        const double out = b.b0 * in + z1;
        z1 = b.b1 * in - b.a1 * out + z2;
        z2 = b.b2 * in - b.a2 * out;
        v = out + y0;
      }
    }
  };
  std::vector<double> y = x;
  pass(y);
  std::reverse(y.begin(), y.end());
  pass(y);
  std::reverse(y.begin(), y.end());
  return y;
}

/// Central difference (one-sided at the ends) at step h.
std::vector<double> derivative(const std::vector<double>& y, double h) {
  const std::size_t n = y.size();
  std::vector<double> d(n, 0.0);
  if (n < 3) return d;
  for (std::size_t k = 1; k + 1 < n; ++k) d[k] = (y[k + 1] - y[k - 1]) / (2 * h);
  d[0] = (y[1] - y[0]) / h;
  d[n - 1] = (y[n - 1] - y[n - 2]) / h;
  return d;
}

/// Cable loads from the measured pose and the load cells. Pulley: one tension along both
/// segments, the measured one. Fixed: the load cell reads the mean of the two segments' tensions;
/// their difference comes from the cable model, T1 − T2 = k (l1 − l2 − L01 + L02) + c (l̇1 − l̇2)
/// (models/cable.hpp). Without a tension column the cable model gives everything.
models::CableLoad cable_from_measurements(const models::CableParams& c, const Vector3d& p_T, const Vector3d& v_T,
                                          const Eigen::Matrix3d& R_TB, const Vector3d& w_B, double T_meas) {
  if (!std::isfinite(T_meas)) return models::cable_load(c, p_T, v_T, R_TB, w_B);
  const models::CableGeometry g = models::cable_geometry(c, p_T, v_T, R_TB, w_B);
  models::CableLoad out;
  out.tension_N = T_meas;
  if (c.kind == models::CableKind::pulley) {
    out.F_T = T_meas * (g.e1 + g.e2);
  } else {
    const double diff = c.stiffness_N_m * (g.l1 - g.l2 - c.rest_length1_m + c.rest_length2_m) +
                        c.damping_N_s_m * (g.l1dot - g.l2dot);
    out.F_T = (T_meas + 0.5 * diff) * g.e1 + (T_meas - 0.5 * diff) * g.e2;
  }
  out.M_B = models::cable_moment_B(c, R_TB, out.F_T);
  return out;
}

/// The smallest output saturation [SI] of a sensor chain's stages (0: none).
double chain_saturation(const models::ChainParams& ch) {
  double sat = 0;
  for (const auto& st : ch.stages)
    if (const double s = models::sensors::saturation_of(st); s > 0) sat = sat > 0 ? std::min(sat, s) : s;
  return sat;
}

enum class Group { longitudinal, lateral };

/// A record conditioned for identification: smoothed measured signals in SI units, the air data
/// and the aerodynamic coefficients they imply, and the sample windows used.
struct Conditioned {
  const Record* rec = nullptr;
  Group group = Group::longitudinal;
  std::string input;  ///< surface and input shape, e.g. "rudder 3211"
  double dt = 0;
  std::size_t n = 0;
  // Raw measurements (SI) for the output-error residuals, and the surfaces and wind that drive it.
  std::vector<double> t, p_m, q_m, r_m, ay_m, az_m, phi_m, theta_m, psi_m, y_m, z_m;
  std::vector<double> de, da, dr, wind;
  // Smoothed states (SI) for the output-error model's other axis and initial conditions.
  std::vector<double> xs, ys, zs, vx, vy, vz, phis, thetas, psis, ps, qs, rs;
  // Equation-error quantities.
  std::vector<double> alpha, beta, alphadot, airspeed, phat, qhat, rhat, adhat, des, das, drs;
  std::vector<double> CL, CD, CY, Cl, Cm, Cn;
  std::vector<unsigned char> usable;  ///< not near a slack cable or a saturated sensor
  std::size_t ee0 = 0, ee1 = 0, oe0 = 0, oe1 = 0;  ///< windows [k0, k1)
  std::size_t fe1 = 0;  ///< filter error's window [oe0, fe1): the filter keeps the model on the data for longer
};

}  // namespace

std::vector<double> align_to_sample_times(const std::vector<double>& t, const std::vector<double>& x,
                                          const models::ChainTiming& timing) {
  if (timing.hold_s == 0 && timing.after_s == 0 && timing.before_s == 0) return x;
  // The distinct sampling instants and their values (a held value repeats on several rows).
  std::vector<double> ts, vs;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double s = timing.sample_time(t[k]);
    if (ts.empty() || s > ts.back() + 1e-12) { ts.push_back(s); vs.push_back(x[k]); }
  }
  std::vector<double> out(t.size());
  std::size_t j = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    // Linear between the bracketing samples; the first and last held beyond the ends.
    while (j + 1 < ts.size() && ts[j + 1] <= t[k]) ++j;
    if (t[k] <= ts.front()) out[k] = vs.front();
    else if (j + 1 >= ts.size()) out[k] = vs.back();
    else out[k] = vs[j] + (vs[j + 1] - vs[j]) * (t[k] - ts[j]) / (ts[j + 1] - ts[j]);
  }
  return out;
}

namespace {

/// What conditioning needs beyond the Conditioned record: the signals it does not keep.
struct Intermediates {
  std::vector<double> ax_m, x_m;        // raw axial specific force [m/s²] and x position [m]
  std::vector<double> axs, ays, azs;    // smoothed specific force at the accelerometers
  std::vector<double> Vs;               // smoothed tunnel speed
  std::vector<std::vector<double>> Ts;  // smoothed load-cell tensions (NaN without a column)
  std::vector<double> pd, qd, rd;       // body angular accelerations
  std::vector<Vector3d> f_cm;           // specific force at the CM
};

/// The measured signals in SI units (the recorder table's units undone), each put back at the
/// instant its chain sampled it (models::chain_timing: holds, latencies, line filters), then
/// interpolated onto the record's rows. Uncorrected, the tracker's 20 ms hold put about 8 ms of
/// heave velocity into the front cable's force and biased CL_de by a third with real instruments
/// (docs/analysis.md "Identification").
void read_measurements(const models::SuiteParams& v, const Record& rec, Conditioned& c, Intermediates& w) {
  auto si = [&](Col id) { return rec.si(column(id)); };
  c.p_m = si(Col::p_meas); c.q_m = si(Col::q_meas); c.r_m = si(Col::r_meas);
  w.ax_m = si(Col::ax_meas);
  c.ay_m = si(Col::ay_meas); c.az_m = si(Col::az_meas);
  c.phi_m = si(Col::phi_meas); c.theta_m = si(Col::theta_meas); c.psi_m = si(Col::psi_meas);
  w.x_m = si(Col::x_meas);
  c.y_m = si(Col::y_meas); c.z_m = si(Col::z_meas);
  c.de = si(Col::de); c.da = si(Col::da); c.dr = si(Col::dr);
  c.wind = si(Col::wind);
  const models::ChainTiming gyro = models::chain_timing(v.gyro), acc = models::chain_timing(v.accel);
  const models::ChainTiming vg = models::chain_timing(v.vertical_gyro), pos = models::chain_timing(v.position);
  const models::ChainTiming head = models::chain_timing(v.heading);
  for (auto* x : {&c.p_m, &c.q_m, &c.r_m}) *x = align_to_sample_times(c.t, *x, gyro);
  for (auto* x : {&w.ax_m, &c.ay_m, &c.az_m}) *x = align_to_sample_times(c.t, *x, acc);
  for (auto* x : {&c.phi_m, &c.theta_m}) *x = align_to_sample_times(c.t, *x, vg);
  c.psi_m = align_to_sample_times(c.t, c.psi_m, head);
  for (auto* x : {&w.x_m, &c.y_m, &c.z_m}) *x = align_to_sample_times(c.t, *x, pos);
}

/// Zero-phase smoothing at lowpass_hz, velocities and angular accelerations by central
/// differences, and the specific force moved from the accelerometers at r_acc to the CM:
/// f_acc = f_cm + ω̇ × r + ω × (ω × r).
void smooth(const Scenario& sc, const Record& rec, const Vector3d& r_acc, double fc, Conditioned& c,
            Intermediates& w) {
  const std::size_t n = c.n;
  const double fs = 1.0 / c.dt;
  auto lp = [&](const std::vector<double>& v) { return lowpass(v, fs, fc); };
  c.ps = lp(c.p_m); c.qs = lp(c.q_m); c.rs = lp(c.r_m);
  w.axs = lp(w.ax_m); w.ays = lp(c.ay_m); w.azs = lp(c.az_m);
  c.phis = lp(c.phi_m); c.thetas = lp(c.theta_m); c.psis = lp(c.psi_m);
  c.xs = lp(w.x_m); c.ys = lp(c.y_m); c.zs = lp(c.z_m);
  c.des = lp(c.de); c.das = lp(c.da); c.drs = lp(c.dr);
  w.Vs = lp(c.wind);
  const RecordLayout layout(sc.plant);
  for (std::size_t i = 0; i < sc.plant.cables.size(); ++i) {
    const std::string& name = layout.columns()[layout.index(Col::tension, i)].name;
    w.Ts.push_back(rec.has(name) ? lp(rec.at(name)) : std::vector<double>(n, kNaN));
  }
  c.vx = derivative(c.xs, c.dt); c.vy = derivative(c.ys, c.dt); c.vz = derivative(c.zs, c.dt);
  w.pd = derivative(c.ps, c.dt); w.qd = derivative(c.qs, c.dt); w.rd = derivative(c.rs, c.dt);
  w.f_cm.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vector3d wb(c.ps[k], c.qs[k], c.rs[k]), wdot(w.pd[k], w.qd[k], w.rd[k]);
    w.f_cm[k] = models::specific_force_at(Vector3d(w.axs[k], w.ays[k], w.azs[k]), wb, wdot, -r_acc);
  }
}

/// R_TB of row k from the smoothed attitude.
Eigen::Matrix3d rotation_at(const Conditioned& c, std::size_t k) {
  const Eigen::Vector4d qv = models::quaternion_from_euler(c.phis[k], c.thetas[k], c.psis[k]);
  return models::rotation_TB(qv.data());
}

/// x̂ = x_int + LP(x_meas − x_int) at blend_hz, x_int the integral of `rate` by the trapezoidal
/// rule with its end correction (Euler-Maclaurin), h²/12 (ẋ'_k−1 − ẋ'_k), fourth order: the plain
/// rule would smooth x by about h² ẍ/4 against the tracker.
void blend(std::vector<double>& meas, const std::vector<double>& rate, double dt, double blend_hz) {
  const std::size_t n = meas.size();
  std::vector<double> integ(n), diff(n);
  const std::vector<double> rate_dot = derivative(rate, dt);
  integ[0] = meas[0];
  for (std::size_t k = 1; k < n; ++k)
    integ[k] = integ[k - 1] + 0.5 * dt * (rate[k - 1] + rate[k]) + dt * dt / 12 * (rate_dot[k - 1] - rate_dot[k]);
  for (std::size_t k = 0; k < n; ++k) diff[k] = meas[k] - integ[k];
  diff = lowpass(diff, 1.0 / dt, blend_hz);
  for (std::size_t k = 0; k < n; ++k) meas[k] = integ[k] + diff[k];
}

/// Flight-path reconstruction by complementary blending (data compatibility): the rig's
/// instruments (VG, heading, tracker) below blend_hz, the IMU's integrated rates and specific
/// force above it. Attitude from the 3-2-1 kinematics
///   φ̇ = p + tan θ (q sin φ + r cos φ), θ̇ = q cos φ − r sin φ, ψ̇ = (q sin φ + r cos φ) / cos θ;
/// velocity from v̇_T = R_TB f_cm + g_T. The position stays the tracker's (smoothed): blending it
/// too moved the fixed front cable's 4000 N/m along-cable spring more than it helped.
void blend_flight_path(const models::PlantParams& P, double blend_hz, Conditioned& c, const Intermediates& w) {
  const std::size_t n = c.n;
  std::vector<double> phid(n), thd(n), psid(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double sp = std::sin(c.phis[k]), cp = std::cos(c.phis[k]);
    const double qs = c.qs[k] * sp + c.rs[k] * cp;
    phid[k] = c.ps[k] + std::tan(c.thetas[k]) * qs;
    thd[k] = c.qs[k] * cp - c.rs[k] * sp;
    psid[k] = qs / std::cos(c.thetas[k]);
  }
  blend(c.phis, phid, c.dt, blend_hz); blend(c.thetas, thd, c.dt, blend_hz); blend(c.psis, psid, c.dt, blend_hz);
  std::vector<double> axT(n), ayT(n), azT(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vector3d a = rotation_at(c, k) * w.f_cm[k] + P.gravity_T;
    axT[k] = a(0); ayT[k] = a(1); azT[k] = a(2);
  }
  blend(c.vx, axT, c.dt, blend_hz); blend(c.vy, ayT, c.dt, blend_hz); blend(c.vz, azT, c.dt, blend_hz);
}

/// Air data and the aerodynamic coefficients the reconstructed motion implies, row by row:
/// Newton m f_cm = F_aero + F_cable (gravity is not a specific force), Euler about the CM.
void aero_coefficients(const Scenario& sc, const Intermediates& w, Conditioned& c) {
  const models::PlantParams& P = sc.plant;
  const models::AirframeParams& af = P.airframe;
  const Vector3d r_ref = af.from_cm(af.moment_ref_datum_B);
  const Eigen::Matrix3d& I = af.inertia_B;
  const double m = af.mass_kg, rho = P.aero.air_density_kg_m3;
  const std::size_t n = c.n;
  for (auto* v : {&c.alpha, &c.beta, &c.airspeed, &c.phat, &c.qhat, &c.rhat, &c.CL, &c.CD, &c.CY, &c.Cl, &c.Cm, &c.Cn})
    v->assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Matrix3d R = rotation_at(c, k);
    const Vector3d p_T(c.xs[k], c.ys[k], c.zs[k]), v_T(c.vx[k], c.vy[k], c.vz[k]);
    const Vector3d wb(c.ps[k], c.qs[k], c.rs[k]), wdot(w.pd[k], w.qd[k], w.rd[k]);
    // Air-relative velocity: the air moves along −x_T at the tunnel speed (plant.cpp).
    const Vector3d v_air_B = R.transpose() * (v_T + Vector3d(w.Vs[k], 0, 0));
    const models::AirData air = models::air_data(v_air_B);
    c.alpha[k] = air.alpha; c.beta[k] = air.beta; c.airspeed[k] = air.airspeed;
    const double V = std::max(air.airspeed, 1e-3);
    c.phat[k] = wb(0) * af.span_m / (2 * V);
    c.qhat[k] = wb(1) * af.chord_m / (2 * V);
    c.rhat[k] = wb(2) * af.span_m / (2 * V);
    Vector3d F_cable_T = Vector3d::Zero(), M_cable_B = Vector3d::Zero();
    for (std::size_t i = 0; i < P.cables.size(); ++i) {
      const models::CableLoad L = cable_from_measurements(P.cables[i], p_T, v_T, R, wb, w.Ts[i][k]);
      F_cable_T += L.F_T;
      M_cable_B += L.M_B;
    }
    const Vector3d F_aero = m * w.f_cm[k] - R.transpose() * F_cable_T;
    const Vector3d M_aero = I * wdot + wb.cross(I * wb) - M_cable_B;
    const Vector3d M_ref = M_aero - r_ref.cross(F_aero);  // about the moment reference point
    const double qS = 0.5 * rho * V * V * af.area_m2;
    const double ca = std::cos(air.alpha), sa = std::sin(air.alpha);
    // Body → stability axes (aero.cpp): X = −D cos α + L sin α, Z = −D sin α − L cos α.
    c.CL[k] = (F_aero(0) * sa - F_aero(2) * ca) / qS;
    c.CD[k] = (-F_aero(0) * ca - F_aero(2) * sa) / qS;
    c.CY[k] = F_aero(1) / qS;
    c.Cl[k] = M_ref(0) / (qS * af.span_m);
    c.Cm[k] = M_ref(1) / (qS * af.chord_m);
    c.Cn[k] = M_ref(2) / (qS * af.span_m);
  }
  c.alphadot = derivative(c.alpha, c.dt);
  c.adhat.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) c.adhat[k] = c.alphadot[k] * af.chord_m / (2 * std::max(c.airspeed[k], 1e-3));
}

/// Samples near a slack cable (the load model does not hold there) or a saturated gyro or
/// accelerometer (its output no longer follows the motion) are not used; the guard covers the
/// low-pass filter's spread of the defect.
void mark_usable(const models::SuiteParams& suite, const Record& rec, const Intermediates& w, Conditioned& c) {
  const std::size_t n = c.n;
  c.usable.assign(n, 1);
  const long guard = std::lround(0.15 / c.dt);
  auto exclude_near = [&](std::size_t k) {
    for (long j = std::max(0L, long(k) - guard); j <= std::min(long(n) - 1, long(k) + guard); ++j) c.usable[j] = 0;
  };
  if (rec.has(column(Col::slack).name)) {
    const std::vector<double>& sl = rec.at(column(Col::slack).name);
    for (std::size_t k = 0; k < n; ++k)
      if (sl[k] != 0) exclude_near(k);
  }
  const double sat_gyro = chain_saturation(suite.gyro), sat_acc = chain_saturation(suite.accel);
  auto at_limit = [](double v, double sat) { return sat > 0 && std::fabs(v) >= 0.999 * sat; };
  for (std::size_t k = 0; k < n; ++k)
    if (at_limit(c.p_m[k], sat_gyro) || at_limit(c.q_m[k], sat_gyro) || at_limit(c.r_m[k], sat_gyro) ||
        at_limit(w.ax_m[k], sat_acc) || at_limit(c.ay_m[k], sat_acc) || at_limit(c.az_m[k], sat_acc))
      exclude_near(k);
}

/// Windows: from before the SAS goes OFF to after it is back ON.
void set_windows(const Record& rec, const IdentifyOptions& o, Conditioned& c) {
  const std::size_t n = c.n;
  const std::vector<double>& sas = rec.at(column(Col::sas_on).name);
  std::size_t k_off = n, k_on = n;
  for (std::size_t k = 1; k < n; ++k)
    if (sas[k] == 0 && sas[k - 1] != 0) { k_off = k; break; }
  for (std::size_t k = k_off; k < n; ++k)
    if (sas[k] != 0) { k_on = k; break; }
  if (k_off == n) { k_off = 0; k_on = n; }  // never switched: the whole record
  const long edge = 2;  // derivative stencils stay inside the record
  auto clip = [&](long k) { return static_cast<std::size_t>(std::clamp(k, edge, long(n) - edge)); };
  c.ee0 = clip(long(k_off) - std::lround(o.before_off_s / c.dt));
  c.ee1 = clip(long(k_on) + std::lround(o.after_on_s / c.dt));
  c.oe0 = c.ee0;
  c.oe1 = clip(long(k_on) + std::lround(o.oe_after_on_s / c.dt));
  c.fe1 = clip(long(k_on) + std::lround(o.fe_after_on_s / c.dt));
}

Conditioned condition(const Scenario& sc, const Record& rec, const IdentifyOptions& o) {
  Conditioned c;
  c.rec = &rec;
  c.group = rec.cs->surface == models::kElevator ? Group::longitudinal : Group::lateral;
  c.input = std::string(to_string(rec.cs->surface)) + " " + rec.cs->input;  // e.g. "rudder 3211"
  c.n = rec.n;
  const std::size_t n = rec.n;
  if (n < 50) throw std::invalid_argument(rec.path + ": too short for identification (" + std::to_string(n) + " rows)");
  c.t = rec.at(column(Col::t).name);
  c.dt = (c.t.back() - c.t.front()) / double(n - 1);
  const models::SuiteParams& suite = sc.imus.at(rec.imu);
  Intermediates w;
  read_measurements(suite, rec, c, w);
  smooth(sc, rec, suite.accel.location_B, o.lowpass_hz, c, w);
  if (o.blend_hz > 0) blend_flight_path(sc.plant, o.blend_hz, c, w);
  aero_coefficients(sc, w, c);
  mark_usable(suite, rec, w, c);
  set_windows(rec, o, c);
  return c;
}

// ---------------------------------------------------------------------------------------------
// Parameters by name.

double models::AeroDerivatives::*member_of(const std::string& name) { return derivative_member(name); }
double true_value(const Scenario& sc, const std::string& name) {
  const auto m = member_of(name);
  return m ? sc.plant.aero.d.*m : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Estimation results common to both methods.

struct Fit {
  std::string axis;
  std::vector<std::string> names;
  std::vector<bool> reported;  ///< false: a bias or drag term kept out of identify.csv
  VectorXd theta;
  MatrixXd cov, cov_white, corr;  ///< colouring-corrected, white-residual, parameter correlation
  std::vector<bool> rank_ok;      ///< false: in the null space of the information matrix
  long n = 0;
  double record_s = 0, residual_rms = 0;
  double noise_scale = std::numeric_limits<double>::quiet_NaN();  ///< filter error: the estimated factor on the configured gust intensity
  double rate_noise = std::numeric_limits<double>::quiet_NaN();   ///< filter error: [(rad/s)/√s] on the rate equations
  std::set<std::string> cases;
};

/// The colouring correction's middle matrix, Σ_i Σ_j a_iᵀ R_vv(i − j) a_j over the samples of
/// each record (the coloured-residual sandwich), with R_vv(k) = (1/N) Σ v_i v_{i+k}ᵀ estimated within the
/// records, lags |k| ≤ L weighted 1 − |k|/(L + 1).
/// a: per sample an (ny × p) matrix stored row-block-wise in A (N·ny × p); v: N·ny residuals.
MatrixXd coloured_middle(const MatrixXd& A, const VectorXd& v, int ny, const std::vector<std::pair<long, long>>& segs, int L) {
  const long p = A.cols();
  long N = 0;
  for (const auto& s : segs) N += s.second - s.first;
  MatrixXd mid = MatrixXd::Zero(p, p);
  for (int k = 0; k <= L; ++k) {
    // R_vv(k), ny × ny.
    MatrixXd Rk = MatrixXd::Zero(ny, ny);
    for (const auto& s : segs)
      for (long i = s.first; i + k < s.second; ++i)
        Rk += v.segment(i * ny, ny) * v.segment((i + k) * ny, ny).transpose();
    Rk /= double(N);
    MatrixXd G = MatrixXd::Zero(p, p);
    for (const auto& s : segs)
      for (long i = s.first; i + k < s.second; ++i)
        G.noalias() += A.middleRows(i * ny, ny).transpose() * Rk * A.middleRows((i + k) * ny, ny);
    const double w = 1.0 - double(k) / double(L + 1);
    if (k == 0) mid += G;
    else mid += w * (G + G.transpose());
  }
  return mid;
}

MatrixXd pinv_information(const MatrixXd& M, std::vector<bool>& rank_ok) { return information_inverse(M, rank_ok); }

MatrixXd correlation(const MatrixXd& C) {
  const long p = C.rows();
  MatrixXd r = MatrixXd::Identity(p, p);
  for (long i = 0; i < p; ++i)
    for (long j = 0; j < p; ++j)
      if (i != j) {
        const double s = std::sqrt(C(i, i) * C(j, j));
        r(i, j) = s > 0 ? C(i, j) / s : 1.0;
      }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Equation error.

struct Regression {
  std::string axis;
  std::vector<std::string> names;
  std::vector<bool> reported;
  /// the regressor row and the dependent value of sample k
  std::function<void(const Conditioned&, std::size_t, double*, double&)> row;
};

std::vector<Regression> regressions(Group g) {
  std::vector<Regression> out;
  if (g == Group::longitudinal) {
    out.push_back({"CL", {"CL0", "CL_alpha", "CL_q", "CL_alphadot", "CL_de"}, {true, true, true, true, true},
                   [](const Conditioned& c, std::size_t k, double* x, double& z) {
                     x[0] = 1; x[1] = c.alpha[k]; x[2] = c.qhat[k]; x[3] = c.adhat[k]; x[4] = c.des[k]; z = c.CL[k];
                   }});
    out.push_back({"Cm", {"Cm0", "Cm_alpha", "Cm_q", "Cm_alphadot", "Cm_de"}, {true, true, true, true, true},
                   [](const Conditioned& c, std::size_t k, double* x, double& z) {
                     x[0] = 1; x[1] = c.alpha[k]; x[2] = c.qhat[k]; x[3] = c.adhat[k]; x[4] = c.des[k]; z = c.Cm[k];
                   }});
    // The drag polar, for the output-error model only (not part of the set).
    out.push_back({"CD", {"CD0", "CD_alpha", "CD_alpha2"}, {false, false, false},
                   [](const Conditioned& c, std::size_t k, double* x, double& z) {
                     x[0] = 1; x[1] = c.alpha[k]; x[2] = c.alpha[k] * c.alpha[k]; z = c.CD[k];
                   }});
  } else {
    out.push_back({"CY", {"CY_beta", "CY_r", "CY_dr", "CY0"}, {true, true, true, false},
                   [](const Conditioned& c, std::size_t k, double* x, double& z) {
                     x[0] = c.beta[k]; x[1] = c.rhat[k]; x[2] = c.drs[k]; x[3] = 1; z = c.CY[k];
                   }});
    out.push_back({"Cl", {"Cl_beta", "Cl_p", "Cl_r", "Cl_da", "Cl_dr", "Cl0"}, {true, true, true, true, true, false},
                   [](const Conditioned& c, std::size_t k, double* x, double& z) {
                     x[0] = c.beta[k]; x[1] = c.phat[k]; x[2] = c.rhat[k]; x[3] = c.das[k]; x[4] = c.drs[k]; x[5] = 1; z = c.Cl[k];
                   }});
    out.push_back({"Cn", {"Cn_beta", "Cn_p", "Cn_r", "Cn_da", "Cn_dr", "Cn0"}, {true, true, true, true, true, false},
                   [](const Conditioned& c, std::size_t k, double* x, double& z) {
                     x[0] = c.beta[k]; x[1] = c.phat[k]; x[2] = c.rhat[k]; x[3] = c.das[k]; x[4] = c.drs[k]; x[5] = 1; z = c.Cn[k];
                   }});
  }
  return out;
}

Fit equation_error(const Regression& reg, const std::vector<const Conditioned*>& data, const IdentifyOptions& o) {
  Fit f;
  f.axis = reg.axis;
  f.names = reg.names;
  f.reported = reg.reported;
  const long p = static_cast<long>(reg.names.size());
  const double dt = data.front()->dt;
  const long lag = std::max(0L, std::lround(o.iv_lag_s / dt));
  long N = 0;
  for (const Conditioned* c : data)
    for (std::size_t k = c->ee0; k < c->ee1; ++k) N += c->usable[k];
  MatrixXd X(N, p), Z(N, p);
  VectorXd z(N);
  std::vector<std::pair<long, long>> segs;
  long i = 0;
  for (const Conditioned* c : data) {
    long start = i;
    for (std::size_t k = c->ee0; k < c->ee1; ++k) {
      if (!c->usable[k]) {  // a gap ends the segment (no lag products across it)
        if (i > start) segs.emplace_back(start, i);
        start = i;
        continue;
      }
      double x[8], zl;
      reg.row(*c, k, x, z(i));
      for (long j = 0; j < p; ++j) X(i, j) = x[j];
      reg.row(*c, static_cast<std::size_t>(std::max(2L, long(k) - lag)), x, zl);
      for (long j = 0; j < p; ++j) Z(i, j) = x[j];
      ++i;
    }
    if (i > start) segs.emplace_back(start, i);
    f.cases.insert(c->rec->case_id);
  }
  f.n = N;
  f.record_s = N * dt;
  if (N <= p) {
    f.theta = VectorXd::Constant(p, kNaN);
    f.cov = f.cov_white = MatrixXd::Constant(p, p, kNaN);
    f.corr = MatrixXd::Identity(p, p);
    f.rank_ok.assign(p, false);
    return f;
  }
  // Instrumental variables θ = (ZᵀX)⁻¹ Zᵀz (Z = X when lag = 0: ordinary least squares), the
  // inverse through the SVD of the column-scaled ZᵀX.
  VectorXd d(p);
  for (long j = 0; j < p; ++j) d(j) = X.col(j).norm() > 0 ? 1.0 / X.col(j).norm() : 0.0;
  const MatrixXd A = d.asDiagonal() * (Z.transpose() * X) * d.asDiagonal();
  Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VectorXd sv = svd.singularValues();
  const double tol = 1e-8 * std::max(sv(0), 1e-300);
  MatrixXd Ainv = MatrixXd::Zero(p, p);
  f.rank_ok.assign(p, true);
  for (long j = 0; j < p; ++j) {
    if (sv(j) > tol) Ainv += svd.matrixV().col(j) * svd.matrixU().col(j).transpose() / sv(j);
    else
      for (long k = 0; k < p; ++k)
        if (std::fabs(svd.matrixV()(k, j)) > 1e-3) f.rank_ok[k] = false;
  }
  for (long j = 0; j < p; ++j)
    if (d(j) == 0) f.rank_ok[j] = false;
  const MatrixXd Minv = d.asDiagonal() * Ainv * d.asDiagonal();  // (ZᵀX)⁻¹
  f.theta = Minv * (Z.transpose() * z);
  const VectorXd v = z - X * f.theta;
  const double s2 = v.squaredNorm() / double(N - p);
  f.residual_rms = std::sqrt(v.squaredNorm() / double(N));
  const MatrixXd shape = Minv * (Z.transpose() * Z) * Minv.transpose();
  f.cov_white = s2 * shape;
  const int L = std::max(0, static_cast<int>(std::lround(o.max_lag_s / dt)));
  f.cov = Minv * coloured_middle(Z, v, 1, segs, L) * Minv.transpose();
  f.corr = correlation(shape);
  return f;
}

// ---------------------------------------------------------------------------------------------
// Output error.

/// Linear interpolation of a sampled signal at fractional index u.
inline double interp(const std::vector<double>& v, double u) {
  const std::size_t k = static_cast<std::size_t>(u);
  if (k + 1 >= v.size()) return v.back();
  const double f = u - double(k);
  return v[k] + f * (v[k + 1] - v[k]);
}

struct OeAxis {
  Group group;
  std::vector<std::string> params;    ///< estimated
  int ns = 0, ny = 0;                 ///< integrated states, outputs
};

OeAxis oe_axis(Group g) {
  if (g == Group::longitudinal)
    return {g, {"CL0", "CL_alpha", "CL_q", "CL_alphadot", "CL_de", "Cm0", "Cm_alpha", "Cm_q", "Cm_alphadot", "Cm_de"}, 4, 4};
  return {g, {"CY_beta", "CY_r", "CY_dr", "Cl_beta", "Cl_p", "Cl_r", "Cl_da", "Cl_dr", "Cn_beta", "Cn_p", "Cn_r", "Cn_da", "Cn_dr"}, 6, 6};
}

/// The output-error model of one axis: the plant's equations of motion (models/plant) with
/// candidate derivatives, the surfaces and tunnel speed from the record, no gusts; only this axis's
/// states are integrated, the other axis's come from the smoothed measurements.
///   longitudinal s = (z, ż, θ, q), outputs (q, θ, z, a_z at the accelerometers)
///   lateral      s = (y, ẏ, φ, ψ, p, r), outputs (p, r, φ, ψ, y, a_y)
/// Euler kinematics (3-2-1): φ̇ = p + tan θ (q sin φ + r cos φ), θ̇ = q cos φ − r sin φ,
/// ψ̇ = (q sin φ + r cos φ) / cos θ.
class OeModel {
 public:
  /// The most states an axis's model has with its gust states (lateral: 6 + 1): the per-step
  /// buffers live on the stack, not on the heap at every right-hand side.
  static constexpr int kMaxStates = 8;
  using StateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates, 1>;
  OeModel(const Scenario& sc, const OeAxis& ax, const Vector3d& r_acc, double dt) : P_(sc.plant), ax_(ax), r_acc_(r_acc) {
    for (int i = 0; i < 3; ++i) lag_[i] = std::exp(-dt / sc.plant.actuators[i].time_constant_s);
    if (augmented_states() > kMaxStates) throw std::logic_error("OeModel: more states than kMaxStates");
  }
  models::PlantParams& params() { return P_; }

  /// Simulated outputs over c's output-error window, ny per sample, appended to y.
  void simulate(const Conditioned& c, std::vector<double>& y) const {
    Eigen::VectorXd s = initial(c);
    const std::size_t n = static_cast<std::size_t>(s.size());
    const double h = c.dt;
    std::vector<double> out(ax_.ny), work(5 * n);
    for (std::size_t k = c.oe0; k < c.oe1; ++k) {
      const double u = double(k);
      if (k + 1 == c.oe1) {  // the last sample: its outputs only
        double ds[kMaxStates];
        rhs(c, u, s.data(), ds, out.data());
        y.insert(y.end(), out.begin(), out.end());
        break;
      }
      // One RK4 step over a sample interval, the stage time in samples (u + c); the outputs are
      // those of the first stage, at the sample itself.
      rk4_step(n, h, s.data(), work.data(), [&](double f, const double* x, double* kx) {
        rhs(c, u + f, x, kx, f == 0 ? out.data() : nullptr);
      });
      y.insert(y.end(), out.begin(), out.end());
    }
  }
  /// Filter error (Maine & Iliff RP-1138 ch. 6): the state augmented by the axis's gust
  /// components (the turbulence in T: u_g, w_g longitudinal, v_g lateral), each first-order
  /// Gauss-Markov ġ = −g/τ between samples; at each sample the predicted outputs ŷ_k = h(x̂_k|k−1)
  /// are appended to y, the state corrected by the steady-state gain, x̂_k|k = x̂_k|k−1 + K (z_k − ŷ_k),
  /// and integrated by RK4 to the next sample. K = 0 is output error (simulate) with gust states at
  /// rest.
  int gust_states() const { return ax_.group == Group::longitudinal ? 2 : 1; }
  /// The angular-rate states (q; p and r) in s.
  std::vector<int> rate_states() const { return ax_.group == Group::longitudinal ? std::vector<int>{3} : std::vector<int>{4, 5}; }
  int augmented_states() const { return ax_.ns + gust_states(); }
  void filter(const Conditioned& c, const MatrixXd& K, double tau, const std::vector<double>& z, std::size_t z0,
              std::vector<double>& y) const {
    VectorXd s = VectorXd::Zero(augmented_states());
    s.head(ax_.ns) = initial(c);
    std::vector<double> out(ax_.ny);
    VectorXd nu(ax_.ny);
    StateVector correction(augmented_states());
    for (std::size_t k = c.oe0; k < c.fe1; ++k) {
      outputs(c, double(k), s, out.data());
      y.insert(y.end(), out.begin(), out.end());
      if (k + 1 == c.fe1) break;
      for (int j = 0; j < ax_.ny; ++j) nu(j) = z[z0 + (k - c.oe0) * ax_.ny + j] - out[j];
      correction = K * nu;  // the same product as s += K * nu, into storage of fixed capacity
      s += correction;
      step(c, double(k), tau, s);
    }
  }
  /// The augmented transition over one sample from sample k and the output map, linearised at the
  /// window's start by central differences (for the steady-state gain).
  void linearised(const Conditioned& c, double tau, MatrixXd& Phi, MatrixXd& C) const {
    const int n = augmented_states();
    VectorXd s0 = VectorXd::Zero(n);
    s0.head(ax_.ns) = initial(c);
    Phi.resize(n, n);
    C.resize(ax_.ny, n);
    std::vector<double> op(ax_.ny), om(ax_.ny);
    const double u = double(c.oe0);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-5;
      VectorXd sp = s0, sm = s0;
      sp(j) += h;
      sm(j) -= h;
      outputs(c, u, sp, op.data());
      outputs(c, u, sm, om.data());
      for (int i = 0; i < ax_.ny; ++i) C(i, j) = (op[i] - om[i]) / (2 * h);
      step(c, u, tau, sp);
      step(c, u, tau, sm);
      Phi.col(j) = (sp - sm) / (2 * h);
    }
  }
  /// The measured outputs over the same window (filter error's: to fe1).
  void measured(const Conditioned& c, std::vector<double>& y, bool filter_window = false) const {
    for (std::size_t k = c.oe0; k < (filter_window ? c.fe1 : c.oe1); ++k) {
      if (ax_.group == Group::longitudinal) y.insert(y.end(), {c.q_m[k], c.theta_m[k], c.z_m[k], c.az_m[k]});
      else y.insert(y.end(), {c.p_m[k], c.r_m[k], c.phi_m[k], c.psi_m[k], c.y_m[k], c.ay_m[k]});
    }
  }

 private:
  VectorXd initial(const Conditioned& c) const {
    const std::size_t k = c.oe0;
    VectorXd s(ax_.ns);
    if (ax_.group == Group::longitudinal) s << c.zs[k], c.vz[k], c.thetas[k], c.qs[k];
    else s << c.ys[k], c.vy[k], c.phis[k], c.psis[k], c.ps[k], c.rs[k];
    return s;
  }
  /// The axis's state derivative at s (its first ns entries) into ds, the outputs into out when given.
  void rhs(const Conditioned& c, double u, const double* s, double* ds, double* out,
           const Vector3d& gust_T = Vector3d::Zero()) const {
    double x[models::sx::kSize], xd[models::sx::kSize];
    double pos[3] = {interp(c.xs, u), interp(c.ys, u), interp(c.zs, u)};
    double vel[3] = {interp(c.vx, u), interp(c.vy, u), interp(c.vz, u)};
    double eu[3] = {interp(c.phis, u), interp(c.thetas, u), interp(c.psis, u)};
    double w[3] = {interp(c.ps, u), interp(c.qs, u), interp(c.rs, u)};
    if (ax_.group == Group::longitudinal) {
      pos[2] = s[0]; vel[2] = s[1]; eu[1] = s[2]; w[1] = s[3];
    } else {
      pos[1] = s[0]; vel[1] = s[1]; eu[0] = s[2]; eu[2] = s[3]; w[0] = s[4]; w[2] = s[5];
    }
    const Eigen::Vector4d q = models::quaternion_from_euler(eu[0], eu[1], eu[2]);
    for (int i = 0; i < 3; ++i) {
      x[models::sx::p + i] = pos[i];
      x[models::sx::v + i] = vel[i];
      x[models::sx::w + i] = w[i];
    }
    for (int i = 0; i < 4; ++i) x[models::sx::q + i] = q(i);
    x[models::sx::d + 0] = interp_lag(c.de, u, lag_[0]);
    x[models::sx::d + 1] = interp_lag(c.da, u, lag_[1]);
    x[models::sx::d + 2] = interp_lag(c.dr, u, lag_[2]);
    models::PlantInputs in;
    in.wind_mps = interp(c.wind, u);
    in.gust_T = gust_T;
    in.surface_cmd = Vector3d(x[models::sx::d], x[models::sx::d + 1], x[models::sx::d + 2]);
    models::PlantOutputs po;
    models::plant_derivatives(P_, 0.0, x, in, xd, out ? &po : nullptr);
    const double sp = std::sin(eu[0]), cp = std::cos(eu[0]), tt = std::tan(eu[1]), ct = std::cos(eu[1]);
    if (ax_.group == Group::longitudinal) {
      ds[0] = vel[2]; ds[1] = xd[models::sx::v + 2]; ds[2] = w[1] * cp - w[2] * sp; ds[3] = xd[models::sx::w + 1];
    } else {
      ds[0] = vel[1]; ds[1] = xd[models::sx::v + 1]; ds[2] = w[0] + tt * (w[1] * sp + w[2] * cp);
      ds[3] = (w[1] * sp + w[2] * cp) / ct; ds[4] = xd[models::sx::w + 0]; ds[5] = xd[models::sx::w + 2];
    }
    if (out) {
      const Vector3d wv(w[0], w[1], w[2]);
      const Vector3d f_acc = models::specific_force_at(po.specific_force_B, wv, po.w_dot_B, r_acc_);
      if (ax_.group == Group::longitudinal) { out[0] = w[1]; out[1] = eu[1]; out[2] = pos[2]; out[3] = f_acc(2); }
      else { out[0] = w[0]; out[1] = w[2]; out[2] = eu[0]; out[3] = eu[2]; out[4] = pos[1]; out[5] = f_acc(1); }
    }
  }

  /// The gust states of an n-state vector s (none when n = ns).
  Vector3d gust_of(const double* s, long n) const {
    if (n == ax_.ns) return Vector3d::Zero();
    if (ax_.group == Group::longitudinal) return Vector3d(s[ax_.ns], 0, s[ax_.ns + 1]);
    return Vector3d(0, s[ax_.ns], 0);
  }
  void outputs(const Conditioned& c, double u, const VectorXd& s, double* out) const {
    double ds[kMaxStates];
    rhs(c, u, s.data(), ds, out, gust_of(s.data(), s.size()));
  }
  /// One RK4 step of the augmented state over a sample interval from sample u.
  void step(const Conditioned& c, double u, double tau, VectorXd& s) const {
    const std::size_t n = static_cast<std::size_t>(s.size());
    std::array<double, 5 * kMaxStates> work;
    const std::size_t ns = static_cast<std::size_t>(ax_.ns);
    rk4_step(n, c.dt, s.data(), work.data(), [&](double f, const double* x, double* kx) {
      rhs(c, u + f, x, kx, nullptr, gust_of(x, static_cast<long>(n)));
      for (std::size_t i = ns; i < n; ++i) kx[i] = -x[i] / tau;
    });
  }
  /// Surface position between samples: the servo's first-order lag to a command held over the
  /// sample (the computer's commands change on the record's clock), δ(t_k + s) = δ_k +
  /// (δ_k+1 − δ_k)(1 − e^(−s/τ))/(1 − e^(−h/τ)); linear interpolation would miss the kink at each
  /// command step by up to h²δ̈/8.
  static double interp_lag(const std::vector<double>& v, double u, double e_h) {
    const std::size_t k = static_cast<std::size_t>(u);
    if (k + 1 >= v.size()) return v.back();
    const double f = u - double(k);
    const double w = e_h < 1 ? (1 - std::pow(e_h, f)) / (1 - e_h) : f;
    return v[k] + w * (v[k + 1] - v[k]);
  }
  models::PlantParams P_;
  OeAxis ax_;
  Vector3d r_acc_;
  double lag_[3];  ///< e^(−h/τ) of each servo
};

/// What output error and filter error both start from: the fit of the axis's derivatives (all
/// reported), and the axis's model with the start values, at the records' accelerometer and step.
Fit axis_fit(const OeAxis& ax) {
  Fit f;
  f.axis = ax.group == Group::longitudinal ? "longitudinal" : "lateral";
  f.names = ax.params;
  f.reported.assign(ax.params.size(), true);
  return f;
}
OeModel oe_model(const Scenario& sc, const OeAxis& ax, const std::vector<const Conditioned*>& data,
                 const models::AeroDerivatives& start) {
  OeModel model(sc, ax, sc.imus.at(data.front()->rec->imu).accel.location_B, data.front()->dt);
  model.params().aero.d = start;
  return model;
}

/// The records' measured outputs stacked record after record (to the filter's window end when
/// `filter_window`), segs each record's range of samples in them; f takes the records' cases,
/// the sample count and the record length.
struct Stacked {
  std::vector<double> meas;
  std::vector<std::pair<long, long>> segs;
};
Stacked stack_measured(const OeModel& model, const OeAxis& ax, const std::vector<const Conditioned*>& data,
                       bool filter_window, Fit& f) {
  Stacked s;
  for (const Conditioned* c : data) {
    const long s0 = static_cast<long>(s.meas.size()) / ax.ny;
    model.measured(*c, s.meas, filter_window);
    s.segs.emplace_back(s0, static_cast<long>(s.meas.size()) / ax.ny);
    f.cases.insert(c->rec->case_id);
  }
  f.n = static_cast<long>(s.meas.size()) / ax.ny;
  f.record_s = f.n * data.front()->dt;
  return s;
}
/// The start values of the axis's estimated derivatives.
VectorXd start_theta(const OeAxis& ax, const models::AeroDerivatives& start) {
  VectorXd theta(static_cast<long>(ax.params.size()));
  for (long j = 0; j < theta.size(); ++j) theta(j) = start.*member_of(ax.params[static_cast<std::size_t>(j)]);
  return theta;
}

Fit output_error(const Scenario& sc, const OeAxis& ax, const std::vector<const Conditioned*>& data,
                 const models::AeroDerivatives& start, const IdentifyOptions& o) {
  Fit f = axis_fit(ax);
  const long p = static_cast<long>(ax.params.size());
  const int ny = ax.ny;
  OeModel model = oe_model(sc, ax, data, start);
  const Stacked stacked = stack_measured(model, ax, data, false, f);
  const std::vector<double>& meas = stacked.meas;
  const std::vector<std::pair<long, long>>& segs = stacked.segs;
  const long N = f.n;
  const Eigen::Map<const VectorXd> z(meas.data(), N * ny);

  VectorXd theta = start_theta(ax, start);
  auto sim = [&](const VectorXd& th) {
    for (long j = 0; j < p; ++j) model.params().aero.d.*member_of(ax.params[j]) = th(j);
    std::vector<double> y;
    y.reserve(meas.size());
    for (const Conditioned* c : data) model.simulate(*c, y);
    VectorXd out = Eigen::Map<VectorXd>(y.data(), static_cast<long>(y.size()));
    return out;
  };
  auto weights_of = [&](const VectorXd& v) {  // R⁻¹ diagonal: inverse residual variance per output
    VectorXd w(ny);
    for (int j = 0; j < ny; ++j) {
      double s = 0;
      for (long i = 0; i < N; ++i) s += v(i * ny + j) * v(i * ny + j);
      w(j) = 1.0 / std::max(s / double(N), 1e-30);
    }
    return w;
  };
  // The negative log-likelihood with the output covariance R unknown (diagonal), R concentrated
  // out: J = (N/2) Σ_j ln(s_j), s_j the mean squared residual of output j (the likelihood with
  // R̂ = diag(s)). Its Gauss-Newton step is the weighted one with weights 1/s_j.
  auto cost = [&](const VectorXd& v) {
    double J = 0;
    for (int j = 0; j < ny; ++j) {
      double s = 0;
      for (long i = 0; i < N; ++i) s += v(i * ny + j) * v(i * ny + j);
      J += 0.5 * double(N) * std::log(std::max(s / double(N), 1e-300));
    }
    return J;
  };
  auto finite = [](const VectorXd& v) { return v.allFinite(); };

  VectorXd y = sim(theta);
  VectorXd v = z - y;
  if (!finite(v)) v = VectorXd::Constant(v.size(), 1e3);
  VectorXd w = weights_of(v);
  double J = cost(v);
  double lambda = 1e-3;
  MatrixXd S(N * ny, p), WS(N * ny, p);
  // Sensitivities S = ∂y/∂θ by forward differences at θ, their weighted copy WS = W S (W the
  // inverse output variances per sample), and the information matrix SᵀWS.
  auto information = [&]() -> MatrixXd { return forward_difference_information(sim, theta, y, w, ny, S, WS); };
  for (int it = 0; it < o.oe_max_iterations; ++it) {
    const MatrixXd M = information();
    const VectorXd g = WS.transpose() * v;
    const double J0 = J;
    VectorXd yn, vn;  // the last candidate's outputs and residuals, kept when it is accepted
    if (!levenberg_marquardt_step(M, g, theta, J, lambda, [&](const VectorXd& th) {
          yn = sim(th);
          vn = z - yn;
          return finite(vn) ? cost(vn) : std::numeric_limits<double>::infinity();
        }))
      break;
    const double gain = (J0 - J) / double(N * ny);  // per residual: ln of the variance ratio / 2
    y = yn;
    v = vn;
    w = weights_of(v);  // R re-estimated from the new residuals
    if (gain < 1e-6) break;
  }
  // The Fisher information at the estimate.
  const MatrixXd M = information();
  const MatrixXd Minv = pinv_information(M, f.rank_ok);
  f.theta = theta;
  f.cov_white = Minv;
  const int L = std::max(0, static_cast<int>(std::lround(o.max_lag_s / data.front()->dt)));
  f.cov = Minv * coloured_middle(WS, v, ny, segs, L) * Minv;
  f.corr = correlation(Minv);
  double ss = 0;
  for (long i = 0; i < N; ++i)
    for (int j = 0; j < ny; ++j) ss += w(j) * v(i * ny + j) * v(i * ny + j);
  f.residual_rms = std::sqrt(ss / double(N * ny));  // normalised: 1 when R matches the residuals
  return f;
}

// ---------------------------------------------------------------------------------------------
// Filter error.

/// Factors of the configured gust intensity the filter-error method tries (a grid of √10 steps
/// down from the configured intensity).
constexpr double kGustScales[] = {1.0, 0.316, 0.1, 0.0316, 0.01};

/// Densities [(rad/s)/√s] of the process noise on the angular-rate equations the filter-error
/// method tries alongside (0, then half-decade steps). Why the rates need noise of their own: the
/// gust states carry a gust from sample to sample, but what the gust does within a step (its change
/// over the step acting on the moments, and through α̇ of the air a kick of the pitch rate) reaches
/// the rates with no gust state to show it; with none, the filter cannot correct a rate that drifts
/// from the data, can only call the drift measurement noise (a large R on p, r and q, even for an
/// ideal IMU) and trusts the rate gyros too little to keep the rolling and yawing moments apart
/// from the gust. Maine & Iliff RP-1138 and Jategaonkar 2006
/// ch. 5 put process noise on the state equations for the same reason.
constexpr double kRateNoiseDensities[] = {0.0, 5e-4, 1.5e-3, 5e-3, 1.5e-2, 5e-2};

/// The filter-error method (sim/analysis/filter_error.hpp) on the output-error model of the axis
/// with its gust components as states (OeModel::filter), driven by process noise of the configured
/// turbulence (σ = intensity V per component, τ = L/V: each gust state's discrete noise
/// σ²(1 − e^{−2h/τ})) and by white noise on its angular-rate equations (kRateNoiseDensities), the
/// pair of intensities estimated on kGustScales × kRateNoiseDensities, the steady-state gain from
/// the model linearised at the first record's window start. Standard errors from the Fisher
/// information of the innovations with the coloured-residual correction.
/// All the axis's records are pooled in one estimate (sim/analysis/filter_error.hpp, pool_records;
/// Maine & Iliff RP-1138; Jategaonkar 2006 ch. 5 on several maneuvers together): the doublets,
/// 3211s and M-sequences on each surface of the axis excite the derivatives in different patterns,
/// and the likelihood and information summed over them separate what one record cannot. A side
/// gust moves the rolling and yawing moments together (Cl_beta β_g, Cn_beta β_g); with no noise on
/// the rate equations the filter followed p and r too loosely to tell such a pair from the gust,
/// and Cl_x, Cn_x of every regressor came out correlated beyond the identifiability limit
/// (docs/analysis.md).
Fit filter_error(const Scenario& sc, const OeAxis& ax, const std::vector<const Conditioned*>& data,
                 const models::AeroDerivatives& start, const IdentifyOptions& o) {
  Fit f = axis_fit(ax);
  const long p = static_cast<long>(ax.params.size());
  const int ny = ax.ny;
  OeModel model = oe_model(sc, ax, data, start);
  const Stacked stacked = stack_measured(model, ax, data, true, f);
  const std::vector<double>& meas = stacked.meas;
  const std::vector<std::pair<long, long>>& segs = stacked.segs;
  double V = 0;
  for (const Conditioned* c : data) V += c->wind[c->oe0];
  V /= double(data.size());
  const long N = f.n;
  const double h = data.front()->dt;
  const Eigen::Map<const VectorXd> z(meas.data(), N * ny);
  const TurbulenceParams& turb = sc.tunnel.turbulence;
  const double tau = turb.length_scale_m / std::max(V, 1e-3);
  const int na = model.augmented_states(), ng = model.gust_states();
  MatrixXd Q = MatrixXd::Zero(na, na);
  const double sg = turb.intensity * V;
  for (int i = 0; i < ng; ++i) Q(ax.ns + i, ax.ns + i) = sg * sg * (1 - std::exp(-2 * h / tau));
  for (int i = 0; i < ax.ns; ++i) Q(i, i) = 1e-16;  // keeps the Riccati iteration well conditioned
  // Noise on the angular-rate equations at a density of 1 (rad/s)/√s: a variance h a sample; the
  // candidates' densities are its factors (kRateNoiseDensities).
  MatrixXd Q_rates = MatrixXd::Zero(na, na);
  for (const int i : model.rate_states()) Q_rates(i, i) = h;
  auto set_theta = [&](const VectorXd& th) {
    for (long j = 0; j < p; ++j) model.params().aero.d.*member_of(ax.params[j]) = th(j);
  };
  // Every record of the axis (each case, each seed) in one estimate (pool_records): its own filter
  // run from its own measured initial state, θ and the noise covariances shared.
  std::vector<FilterErrorModel> records;
  for (std::size_t i = 0; i < data.size(); ++i) {
    FilterErrorModel rm;
    rm.n_outputs = ny;
    rm.Q = Q;
    rm.Q_equation = Q_rates;
    rm.predict = [&, i](const VectorXd& th, const MatrixXd& K) {
      set_theta(th);
      std::vector<double> y;
      y.reserve(static_cast<std::size_t>(segs[i].second - segs[i].first) * static_cast<std::size_t>(ny));
      model.filter(*data[i], K, tau, meas, static_cast<std::size_t>(segs[i].first * ny), y);
      VectorXd out = Eigen::Map<VectorXd>(y.data(), static_cast<long>(y.size()));
      return out;
    };
    rm.linearise = [&, i](const VectorXd& th, MatrixXd& Phi, MatrixXd& C) {
      set_theta(th);
      model.linearised(*data[i], tau, Phi, C);
    };
    records.push_back(std::move(rm));
  }
  const FilterErrorModel fm = pool_records(std::move(records));
  VectorXd theta = start_theta(ax, start);
  // In smooth flow there is no gust to act within a step either: no process noise at all, and the
  // method is output error (the likelihood would otherwise take the largest rate noise on offer to
  // follow the model's small deterministic errors, as a filter with more gain always follows data
  // better). One gust factor then, not five identical filters.
  const bool turbulent = turb.intensity > 0;
  const std::vector<double> gust_scales = turbulent ? std::vector<double>(std::begin(kGustScales), std::end(kGustScales))
                                                    : std::vector<double>{1.0};
  const std::vector<double> rate_noise = turbulent ? std::vector<double>(std::begin(kRateNoiseDensities), std::end(kRateNoiseDensities))
                                                   : std::vector<double>{0.0};
  const FilterErrorFit r = fit_filter_error(fm, z, theta, gust_scales, o.fe_max_iterations, rate_noise);
  const MatrixXd Minv = pinv_information(r.information, f.rank_ok);
  f.theta = r.theta;
  f.noise_scale = r.noise_scale;
  f.rate_noise = r.equation_scale;
  f.cov_white = Minv;
  const int L = std::max(0, static_cast<int>(std::lround(o.max_lag_s / h)));
  f.cov = Minv * coloured_middle(r.weighted_S, r.innovations, ny, segs, L) * Minv;
  f.corr = correlation(Minv);
  double ss = 0;
  for (long i = 0; i < N; ++i)
    for (int j = 0; j < ny; ++j) ss += r.innovations(i * ny + j) * r.innovations(i * ny + j) / r.b(j);
  f.residual_rms = std::sqrt(ss / double(N * ny));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Assembling rows.

void append_rows(const Scenario& sc, const Fit& f, const std::string& imu, const std::string& method,
                 const std::string& subset, const IdentifyOptions& o, std::vector<IdentifiedDerivative>& rows) {
  std::string cases;
  for (const auto& c : f.cases) cases += (cases.empty() ? "" : " ") + c;
  for (std::size_t j = 0; j < f.names.size(); ++j) {
    if (!f.reported[j]) continue;
    IdentifiedDerivative r;
    r.imu = imu; r.method = method; r.subset = subset; r.axis = f.axis;
    r.derivative = f.names[j];
    r.estimate = f.theta(j);
    r.std_error = std::sqrt(std::max(f.cov(j, j), 0.0));
    r.std_error_ls = std::sqrt(std::max(f.cov_white(j, j), 0.0));
    r.true_value = true_value(sc, f.names[j]);
    r.error_pct = r.true_value != 0 ? 100.0 * (r.estimate - r.true_value) / std::fabs(r.true_value) : kNaN;
    // Largest correlation with another parameter; a parameter in the null space of the
    // information matrix (a regressor that is a combination of others) is correlated 1 with the
    // other parameters of that null space and is left out of the others' correlations.
    r.max_correlation = 0;
    for (std::size_t i = 0; i < f.names.size(); ++i) {
      if (i == j) continue;
      const double rho = !f.rank_ok[j] ? (f.rank_ok[i] ? 0.0 : 1.0) : (f.rank_ok[i] ? std::fabs(f.corr(j, i)) : 0.0);
      if (rho > r.max_correlation) {
        r.max_correlation = rho;
        r.correlated_with = f.names[i];
      }
    }
    if (!f.rank_ok[j]) {
      r.max_correlation = 1.0;
      if (r.correlated_with.empty()) r.correlated_with = "its regressor never varies";
    }
    const double rel = std::fabs(r.estimate) > 0 ? r.std_error / std::fabs(r.estimate) : std::numeric_limits<double>::infinity();
    r.relative_std_error = rel;
    r.identifiable = f.rank_ok[j] && std::isfinite(r.estimate) && std::isfinite(r.std_error) &&
                     r.max_correlation <= o.max_correlation && rel <= o.max_relative_se;
    char why[160];
    if (!f.rank_ok[j]) std::snprintf(why, sizeof why, "no information: %s", r.correlated_with.c_str());
    else if (r.max_correlation > o.max_correlation)
      std::snprintf(why, sizeof why, "correlated %.3f with %s", r.max_correlation, r.correlated_with.c_str());
    else if (!(rel <= o.max_relative_se)) std::snprintf(why, sizeof why, "standard error %.3g %% of the estimate", 100 * rel);
    else std::snprintf(why, sizeof why, "ok");
    r.reason = why;
    if (!f.rank_ok[j]) {  // no information: no number
      r.estimate = kNaN;
      r.std_error = r.std_error_ls = std::numeric_limits<double>::infinity();
      r.error_pct = kNaN;
    }
    r.n_samples = f.n;
    r.record_s = f.record_s;
    r.cases = cases;
    r.residual_rms = f.residual_rms;
    r.gust_scale = f.noise_scale;
    r.rate_noise_rad_s_rts = f.rate_noise;
    rows.push_back(r);
  }
}

models::AeroDerivatives derivatives_of(const std::vector<Fit>& fits) {
  models::AeroDerivatives d;  // zero where nothing was fitted
  for (const Fit& f : fits)
    for (std::size_t j = 0; j < f.names.size(); ++j)
      if (const auto m = member_of(f.names[j]); m && std::isfinite(f.theta(j))) d.*m = f.theta(j);
  return d;
}

struct ImuData {
  std::string imu;
  std::vector<Record> records;
  std::vector<Conditioned> cond;
};

/// The identification of one variant: equation error on each group, then output error from it.
void identify_imu(const Scenario& sc, const ImuData& D, const IdentifyOptions& o, IdentifyResult& res) {
  std::vector<const Conditioned*> lon, lat;
  for (const auto& c : D.cond) (c.group == Group::longitudinal ? lon : lat).push_back(&c);
  std::vector<Fit> ee;
  for (const auto* set : {&lon, &lat}) {
    if (set->empty()) continue;
    for (const Regression& reg : regressions(set == &lon ? Group::longitudinal : Group::lateral))
      ee.push_back(equation_error(reg, *set, o));
  }
  const IdentifyMethod m = o.method;
  const bool want_ee = m == IdentifyMethod::equation_error || m == IdentifyMethod::both || m == IdentifyMethod::all;
  const bool want_oe = m == IdentifyMethod::output_error || m == IdentifyMethod::both || m == IdentifyMethod::all;
  const bool want_fe = m == IdentifyMethod::filter_error || m == IdentifyMethod::all;
  if (want_ee)
    for (const Fit& f : ee) append_rows(sc, f, D.imu, "equation_error", "all", o, res.rows);
  // Rows per aerodynamic axis, named as in the equation-error fits.
  auto append_axis_rows = [&](const Fit& f, const char* method) {
    std::vector<IdentifiedDerivative> tmp;
    append_rows(sc, f, D.imu, method, "all", o, tmp);
    for (auto& r : tmp) r.axis = r.derivative.substr(0, 2);
    res.rows.insert(res.rows.end(), tmp.begin(), tmp.end());
  };
  const models::AeroDerivatives ee_start = derivatives_of(ee);
  std::vector<Fit> oe;
  if (want_oe || want_fe) {
    for (const auto* set : {&lon, &lat}) {
      if (set->empty()) continue;
      oe.push_back(output_error(sc, oe_axis(set == &lon ? Group::longitudinal : Group::lateral), *set, ee_start, o));
      if (want_oe) append_axis_rows(oe.back(), "output_error");
    }
  }
  if (want_fe) {
    // From the output-error estimates (the filter's cost surface is flatter far from them).
    models::AeroDerivatives start = ee_start;
    for (const Fit& f : oe)
      for (std::size_t j = 0; j < f.names.size(); ++j)
        if (const auto mm = member_of(f.names[j]); mm && std::isfinite(f.theta(j))) start.*mm = f.theta(j);
    for (const auto* set : {&lon, &lat}) {
      if (set->empty()) continue;
      append_axis_rows(filter_error(sc, oe_axis(set == &lon ? Group::longitudinal : Group::lateral), *set, start, o),
                       "filter_error");
    }
  }
  if (!o.input_ranking) return;
  // Per input type: the same equation-error fits on the records of one input shape per surface.
  std::map<std::string, std::vector<const Conditioned*>> by_input[2];
  for (const auto& c : D.cond) by_input[c.group == Group::longitudinal ? 0 : 1][c.input].push_back(&c);
  std::vector<IdentifiedDerivative> sub;
  for (int g = 0; g < 2; ++g)
    for (const auto& [input, set] : by_input[g])
      for (const Regression& reg : regressions(g == 0 ? Group::longitudinal : Group::lateral)) {
        const Fit f = equation_error(reg, set, o);
        append_rows(sc, f, D.imu, "equation_error", input, o, sub);
      }
  std::map<std::string, InputRanking> rank;
  std::vector<std::string> order;
  for (const auto& r : sub) {
    auto [it, fresh] = rank.try_emplace(r.derivative);
    if (fresh) { it->second.imu = D.imu; it->second.derivative = r.derivative; order.push_back(r.derivative); }
    it->second.entries.push_back({r.subset, r.identifiable, r.std_error, r.std_error * std::sqrt(r.record_s), r.error_pct,
                                  r.record_s, r.max_correlation});
  }
  // Best: the smallest σ·√T (the information per second of record) among the inputs whose fit
  // separates the derivative from the others (|ρ| within the limit); the relative-σ limit is not
  // applied, the ranking being relative.
  for (const auto& name : order) {
    InputRanking& R = rank[name];
    double best = std::numeric_limits<double>::infinity();
    for (const auto& e : R.entries)
      if (e.max_correlation <= o.max_correlation && std::isfinite(e.se_per_sqrt_s) && e.se_per_sqrt_s < best) {
        best = e.se_per_sqrt_s;
        R.best_input = e.input;
      }
    if (R.best_input.empty()) R.best_input = "none";
    res.ranking.push_back(R);
  }
}

std::string resolve_config(const std::string& run_dir, const std::string& cfg) {
  if (cfg.empty()) return cfg;
  const fs::path p(cfg);
  if (p.is_absolute() || fs::exists(p)) return cfg;
  for (const fs::path& base : {fs::path(run_dir).parent_path(), fs::path(run_dir) / ".."})
    if (fs::exists(base / p)) return (base / p).string();
  return cfg;
}

}  // namespace

IdentifyResult identify(const IdentifyOptions& o) {
  // A finished directory whose files are what its manifest says, before any work.
  const run_dir::Manifest man = run_dir::verify_finished(o.run_dir);
  const nlohmann::json& j = man.json;
  // Held while identifying, so a second writer of the same output is refused before its work.
  const io::DirectoryLock lock(o.out_dir.empty() ? (fs::path(o.run_dir) / "identify").string() : o.out_dir,
                               "wtsim identify", "--out");
  // The configuration the run flew: DIR/config.resolved.yaml (its bytes checked against the
  // manifest above). A directory from before it was written: the config its manifest names.
  std::string cfg = o.config;
  const bool resolved = cfg.empty() && man.files.count(run_dir::kResolvedConfig) != 0;
  std::string note;
  if (resolved) {
    cfg = run_dir::resolved_config_path(o.run_dir);
  } else if (cfg.empty()) {
    if (!j.contains("config") || !j["config"].is_string())
      throw std::invalid_argument(man.path + ": names no config and " + o.run_dir + " holds no " +
                                  run_dir::kResolvedConfig + " (give --config)");
    cfg = resolve_config(o.run_dir, j["config"].get<std::string>());
    note = o.run_dir + " holds no " + std::string(run_dir::kResolvedConfig) +
           " (written since provenance was recorded): true values and rig data are those of the config its manifest "
           "names, " + cfg + ", with this command's --set";
  }
  Scenario sc;
  try {
    sc = load_scenario(cfg, o.overrides);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("config ") + cfg + ": " + e.what());
  }
  IdentifyResult r = identify(sc, o);
  if (!note.empty()) r.warnings.insert(r.warnings.begin(), note);
  // The resolved file is another file than the run read, so its digest is another; its bytes are
  // the manifest's.
  if (!resolved && j.contains("config_sha256") && j["config_sha256"].is_string() &&
      j["config_sha256"].get<std::string>() != sc.config_sha256)
    r.warnings.insert(r.warnings.begin(),
                      "the config digest differs from the manifest's (the run used other files or --set overrides); "
                      "true values and rig data are those of " + cfg);
  return r;
}

IdentifyResult identify(const Scenario& sc, const IdentifyOptions& o) {
  const fs::path dir(o.run_dir);
  const fs::path runs_dir = dir / run_dir::kRuns;  // fs::path joins: "DIR/" gives no double slash
  if (o.run_dir.empty() || !fs::is_directory(runs_dir))
    throw std::invalid_argument(o.run_dir + ": no runs/ directory (give the output directory of wtsim run)");
  // Which runs: manifest statuses when there is a manifest, else every file in runs/.
  std::map<std::string, std::string> status;  // run_key(case, imu) → status
  const std::string man = (dir / run_dir::kManifest).string();
  if (fs::is_regular_file(man)) {
    const run_dir::Manifest m = run_dir::read_manifest(man);  // checked: ManifestError, a user error
    for (const run_dir::ManifestRun& r : m.runs) {
      status[run_dir::run_key(r.case_id, r.imu)] = r.status;
      status[run_dir::run_key(r.case_id, r.imu) + "__s" + std::to_string(r.global_seed)] = r.status;  // a seeded batch's
    }
  }
  IdentifyResult res;
  std::map<std::string, ImuData> by_imu;
  std::set<std::string> seen_imus;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(runs_dir))
    if (e.is_regular_file() && e.path().extension() == ".csv") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::set<std::string> matched_patterns;
  for (const auto& path : files) {
    const std::string stem = path.stem().string();
    const auto key = run_dir::split_run_key(stem);
    if (!key) continue;
    const std::string case_id = key->first;
    std::string imu = key->second;
    // A batch flown with several global seeds: "<case>__<imu>__s<seed>", each seed a record of its own.
    if (const auto at = imu.rfind("__s"); at != std::string::npos && at + 3 < imu.size() &&
        std::all_of(imu.begin() + static_cast<long>(at) + 3, imu.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      imu = imu.substr(0, at);
    seen_imus.insert(imu);
    if (!o.imus.empty() && std::find(o.imus.begin(), o.imus.end(), imu) == o.imus.end()) continue;
    bool sel = o.case_patterns.empty();
    for (const auto& p : o.case_patterns)
      if (glob_match(p, case_id)) { sel = true; matched_patterns.insert(p); }
    if (!sel) continue;
    const CaseSpec* cs = nullptr;
    for (const auto& c : sc.cases)
      if (c.id == case_id) cs = &c;
    if (!cs) { res.warnings.push_back(path.filename().string() + ": case not in the config, skipped"); continue; }
    if (!cs->surface || !cs->signal) continue;  // static cases carry no test input
    if (!sc.imus.count(imu)) { res.warnings.push_back(path.filename().string() + ": variant not in the config, skipped"); continue; }
    if (status.count(stem) && status[stem] != "ok") {
      res.warnings.push_back(path.filename().string() + ": status " + status[stem] + ", skipped");
      continue;
    }
    ImuData& D = by_imu[imu];
    D.imu = imu;
    D.records.push_back(read_record(path.string()));
    D.records.back().case_id = case_id;
    D.records.back().imu = imu;
    D.records.back().cs = cs;
  }
  for (const auto& n : o.imus)
    if (!seen_imus.count(n)) throw std::invalid_argument("--imu: no run of variant \"" + n + "\" in " + runs_dir.string());
  for (const auto& p : o.case_patterns)
    if (!matched_patterns.count(p)) throw std::invalid_argument("--cases: \"" + p + "\" matches no run in " + runs_dir.string());
  if (by_imu.empty())
    throw std::invalid_argument(o.run_dir + ": no response-case run (elevator, aileron or rudder input) to identify from");
  // One variant per worker; the results are joined in variant order, so the files do not depend
  // on the number of workers.
  std::vector<ImuData*> work;
  for (auto& [imu, D] : by_imu) work.push_back(&D);
  std::vector<IdentifyResult> part(work.size());
  const int jobs = o.jobs > 0 ? o.jobs : hardware_jobs();
  Progress progress(o.progress, "wtsim identify", work.size(), "variants");
  parallel_for(work.size(), jobs, [&](std::size_t i) {
    throw_if_interrupted("nothing written");
    for (const Record& r : work[i]->records) work[i]->cond.push_back(condition(sc, r, o));
    identify_imu(sc, *work[i], o, part[i]);
    progress.advance();
  });
  progress.finish();
  for (std::size_t i = 0; i < work.size(); ++i) {
    res.rows.insert(res.rows.end(), part[i].rows.begin(), part[i].rows.end());
    res.ranking.insert(res.ranking.end(), part[i].ranking.begin(), part[i].ranking.end());
  }
  {
    const std::string out = o.out_dir.empty() ? (dir / "identify").string() : o.out_dir;
    throw_if_interrupted("nothing written into " + out);
    io::ensure_directory(out);
    io::write_file_atomic(out + "/identify.csv", identify_csv(res, o.all_estimates));
    res.files.push_back(out + "/identify.csv");
    if (!res.ranking.empty()) {
      io::write_file_atomic(out + "/input_ranking.csv", input_ranking_csv(res));
      res.files.push_back(out + "/input_ranking.csv");
    }
  }
  return res;
}

std::string identify_csv(const IdentifyResult& r, bool all_estimates) {
  std::string s;
  io::CsvWriter w(s, 6);
  w.header({"imu", "method", "derivative", "estimate", "std_error", "true_value", "error_pct", "identifiable",
            "meets_1pct", "reason", "axis", "relative_std_error", "std_error_ls", "max_correlation", "correlated_with",
            "n_samples", "record_s", "residual_rms", "cases", "gust_scale", "rate_noise_rad_s_rts"});
  auto num_or_empty = [&](bool show, double v) {
    if (show && std::isfinite(v)) w.cell(v);
    else w.cell("");
  };
  for (const auto& d : r.rows) {
    if (d.subset != "all") continue;
    w.cell(d.imu).cell(d.method).cell(d.derivative);
    num_or_empty(d.identifiable || all_estimates, d.estimate);  // NaN and ∞ without information
    num_or_empty(d.identifiable || all_estimates, d.std_error);
    w.cell(d.true_value);
    const bool has_error = d.identifiable && std::isfinite(d.error_pct);
    num_or_empty(has_error, d.error_pct);
    w.cell(d.identifiable ? 1 : 0);
    if (has_error) w.cell(std::fabs(d.error_pct) <= 1.0 ? 1 : 0);
    else w.cell("");
    w.cell(d.reason).cell(d.axis);
    num_or_empty(true, d.relative_std_error);
    num_or_empty(true, d.std_error_ls);
    w.cell(d.max_correlation).cell(d.correlated_with).cell(d.n_samples).cell(d.record_s).cell(d.residual_rms)
        .cell(d.cases);
    num_or_empty(true, d.gust_scale);
    num_or_empty(true, d.rate_noise_rad_s_rts);
    w.end_row();
  }
  return s;
}

std::string input_ranking_csv(const IdentifyResult& r) {
  std::string s;
  io::CsvWriter w(s, 6);
  w.header({"imu", "derivative", "input", "identifiable", "std_error", "std_error_per_sqrt_s", "error_pct",
            "record_s", "max_correlation", "best"});
  for (const auto& R : r.ranking)
    for (const auto& e : R.entries) {
      w.cell(R.imu).cell(R.derivative).cell(e.input).cell(e.identifiable ? 1 : 0).cell(e.std_error)
          .cell(e.se_per_sqrt_s);
      if (std::isfinite(e.error_pct)) w.cell(e.error_pct); else w.cell("");
      w.cell(e.record_s).cell(e.max_correlation).cell(e.input == R.best_input ? 1 : 0).end_row();
    }
  return s;
}

}  // namespace wtsim::sim
