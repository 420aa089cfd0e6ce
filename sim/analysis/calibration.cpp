#include "sim/analysis/calibration.hpp"
#include "models/common/units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <yaml-cpp/yaml.h>

#include "models/common/random.hpp"
#include "models/sensors/suite.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/text.hpp"

// GCC 12 reports -Wmaybe-uninitialized when a sensor stage's std::variant is moved into a vector:
// a false positive on the fixed-capacity Eigen members (every constructor sets their sizes;
// valgrind's memcheck over `wtsim run --imu all` reports no uninitialised read). Silenced here,
// where the moves are.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace wtsim::sim {

namespace {

std::string fmt(double v) { return io::format_number(v, 9); }

// A rate-table record is a few hundred KB (7 axes x 11 settings x 100 samples); the cap keeps a
// wrong file (a log, a device) from being read without bound.
constexpr std::uintmax_t kMaxCsvBytes = 16u << 20;

// The whole file, refused before reading when it is not a regular file or is over the cap.
std::string read_csv_bytes(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  const std::string cannot = path + ": cannot open \"" + path + "\": ";
  if (!fs::exists(status)) throw CalibrationError(cannot + "no such file");
  if (fs::is_directory(status)) throw CalibrationError(cannot + "a directory");
  if (!fs::is_regular_file(status))
    throw CalibrationError(path + ": expected a regular file, found a device, socket or pipe");
  const std::string expected = path + ": expected a rate-table file of at most " +
                               std::to_string(kMaxCsvBytes >> 20) + " MiB, found ";
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxCsvBytes) {
    char mib[32];
    std::snprintf(mib, sizeof mib, "%.1f MiB", static_cast<double>(size) / (1u << 20));
    throw CalibrationError(expected + mib);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CalibrationError(cannot + "not readable");
  std::string bytes;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    bytes.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > kMaxCsvBytes) throw CalibrationError(expected + "a larger file (it grew while being read)");
  }
  if (in.bad()) throw CalibrationError(path + ": cannot read \"" + path + "\"");
  return bytes;
}

/// At most 1,024 sensor columns besides the three inputs (eq. 15's pseudo-inverse of a few dozen
/// sensors is the most a rate table holds), and cells of at most 64 bytes: a number, or a column name.
constexpr std::size_t kMaxSensorColumns = 1024;
const io::CsvLimits kRateTableLimits{3 + kMaxSensorColumns, 64,
                                     "columns (x_deg_s, y_deg_s, z_deg_s and at most 1024 sensor columns ending in _V)"};

/// The header's columns: the three rate inputs and the sensor outputs (name_V) in file order.
struct RateTableColumns {
  int ix = -1, iy = -1, iz = -1;
  std::vector<int> vcols;
};

RateTableColumns header_columns(const std::string& path, const io::CsvRecord& header, RateTableData& d) {
  RateTableColumns cols;
  std::set<std::string> sensors;  // a set, not a search of d.names: 60,000 columns take 10 s that way
  for (std::size_t i = 0; i < header.fields.size(); ++i) {
    const std::string h(io::trim_blanks(header.fields[i]));
    const auto loc = path + ":1:" + std::to_string(header.columns[i]);
    // A name goes into the calibration file and into messages: one line of printable text.
    if (h.find_first_of("\t\r\n") != std::string::npos)
      throw CalibrationError(loc + ": expected a column name without tabs or line ends, found " + io::quote(h));
    auto take = [&](int& slot) {
      if (slot >= 0) throw CalibrationError(loc + ": column " + io::quote(h) + " appears twice");
      slot = static_cast<int>(i);
    };
    if (h == "x_deg_s") take(cols.ix);
    else if (h == "y_deg_s") take(cols.iy);
    else if (h == "z_deg_s") take(cols.iz);
    else if (h.size() > 2 && h.compare(h.size() - 2, 2, "_V") == 0) {
      if (!sensors.insert(h.substr(0, h.size() - 2)).second)
        throw CalibrationError(loc + ": column " + io::quote(h) + " appears twice");
      cols.vcols.push_back(static_cast<int>(i));
      d.names.push_back(h.substr(0, h.size() - 2));
    } else {
      throw CalibrationError(loc + ": unknown column " + io::quote(h) + " (expected x_deg_s, y_deg_s, z_deg_s and sensor columns ending in _V)");
    }
  }
  for (auto [idx, name] : {std::pair{cols.ix, "x_deg_s"}, std::pair{cols.iy, "y_deg_s"}, std::pair{cols.iz, "z_deg_s"}})
    if (idx < 0) throw CalibrationError(path + ":1:1: missing column " + std::string(name));
  if (cols.vcols.empty()) throw CalibrationError(path + ":1:1: expected at least one sensor column ending in _V, found none");
  return cols;
}

/// One data row's numbers, each a finite decimal.
std::vector<double> data_row(const std::string& path, const io::CsvRecord& header, const io::CsvRecord& rec) {
  const std::string line = std::to_string(rec.line);
  if (rec.fields.size() != header.fields.size())
    throw CalibrationError(path + ":" + line + ":1: expected " + std::to_string(header.fields.size()) +
                           " cells, found " + std::to_string(rec.fields.size()));
  std::vector<double> v(rec.fields.size());
  for (std::size_t i = 0; i < rec.fields.size(); ++i) {
    const auto x = io::parse_number(rec.fields[i], true);
    if (!x)
      throw CalibrationError(path + ":" + line + ":" + std::to_string(rec.columns[i]) + ": column " +
                             std::string(io::trim_blanks(header.fields[i])) + ": expected a finite decimal number, found " +
                             io::quote(io::trim_blanks(rec.fields[i])));
    v[i] = *x;
  }
  return v;
}

}  // namespace

RateTableData read_rate_table(const std::string& path) {
  std::vector<io::CsvRecord> recs;
  try {
    recs = io::csv_records(read_csv_bytes(path), kRateTableLimits);
  } catch (const io::CsvError& e) {
    throw CalibrationError(path + ":" + e.what());
  }
  if (recs.empty()) throw CalibrationError(path + ":1:1: expected a header row, found an empty file");
  RateTableData d;
  d.source = path;
  const RateTableColumns cols = header_columns(path, recs.front(), d);
  std::vector<std::vector<double>> rows;
  for (std::size_t k = 1; k < recs.size(); ++k)
    if (!io::trim_blanks(recs[k].text).empty()) rows.push_back(data_row(path, recs.front(), recs[k]));
  if (rows.empty())
    throw CalibrationError(path + ":" + std::to_string(recs.back().line + 1) +
                           ":1: expected data rows after the header, found none");
  d.outputs_V.resize(static_cast<long>(rows.size()), static_cast<long>(cols.vcols.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    d.input_deg_s.emplace_back(rows[r][cols.ix], rows[r][cols.iy], rows[r][cols.iz]);
    for (std::size_t k = 0; k < cols.vcols.size(); ++k)
      d.outputs_V(static_cast<long>(r), static_cast<long>(k)) = rows[r][cols.vcols[k]];
  }
  return d;
}

Calibration calibrate(const RateTableData& d) {
  Calibration c;
  c.samples = static_cast<int>(d.input_deg_s.size());
  const long q = d.outputs_V.cols();
  // One equation per distinct input vector: the mean of its samples (see the header).
  std::map<std::tuple<double, double, double>, std::pair<Eigen::VectorXd, int>> groups;
  for (std::size_t r = 0; r < d.input_deg_s.size(); ++r) {
    const auto& x = d.input_deg_s[r];
    auto& g = groups[{x(0), x(1), x(2)}];
    if (g.second == 0) g.first = Eigen::VectorXd::Zero(q);
    g.first += d.outputs_V.row(static_cast<long>(r)).transpose();
    ++g.second;
  }
  const long m = static_cast<long>(groups.size());
  c.settings = static_cast<int>(m);
  // The data's errors name the file it came from, when there is one.
  const std::string where = d.source.empty() ? "" : d.source + ": ";
  if (m < 4)
    throw CalibrationError(where + "expected at least four distinct input vectors to determine f (3) and the bias (1), "
                           "found " + std::to_string(m));
  Eigen::MatrixXd S(m, 4), L(m, q);  // eqs. 6-7: rows (x_j, y_j, z_j, 1)
  long i = 0;
  for (const auto& [k, g] : groups) {
    S.row(i) << std::get<0>(k), std::get<1>(k), std::get<2>(k), 1.0;
    L.row(i) = (g.first / g.second).transpose();
    ++i;
  }
  // Least squares by the SVD (eq. 11 solved without forming SᵀS); refuse rank-deficient or
  // ill-conditioned inputs with the condition number.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(S, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  c.condition = sv(3) > 0 ? sv(0) / sv(3) : INFINITY;
  if (!(c.condition < 1e8))
    throw CalibrationError(where + "expected input vectors spanning the rate space and the bias (S of rank 4), "
                           "found S of rank " + std::to_string(svd.rank()) + " of 4 (condition number of S " +
                           fmt(c.condition) + "); use at least four independent input vectors, e.g. rates on each axis");
  const Eigen::MatrixXd G = svd.solve(L);  // 4 × q: (fx, fy, fz, Δ) per sensor
  const Eigen::MatrixXd E = L - S * G;
  // (SᵀS)⁻¹ = V Σ⁻² Vᵀ.
  const Eigen::Matrix4d StSinv = svd.matrixV() * sv.cwiseInverse().cwiseAbs2().asDiagonal() * svd.matrixV().transpose();
  const double dof = static_cast<double>(m - 4);
  double pooled = 0;
  for (long j = 0; j < q; ++j) {
    SensorEstimate s;
    s.name = d.names[static_cast<std::size_t>(j)];
    s.f = G.col(j).head<3>();
    s.bias = G(3, j);
    s.scale_factor = s.f.norm();
    s.axis = s.scale_factor > 0 ? Eigen::Vector3d(s.f / s.scale_factor) : Eigen::Vector3d::Zero();
    // With zero degrees of freedom σ is reported as 0 rather than divided by; exact data gives σ
    // at the rounding level (about 1e-17 V), never NaN.
    s.sigma_lambda = dof > 0 ? std::sqrt(E.col(j).squaredNorm() / dof) : 0.0;
    s.covariance = s.sigma_lambda * s.sigma_lambda * StSinv;  // eq. 9
    for (int k = 0; k < 3; ++k) s.sigma_f(k) = std::sqrt(s.covariance(k, k));
    s.sigma_bias = std::sqrt(s.covariance(3, 3));
    int ax;
    s.axis.cwiseAbs().maxCoeff(&ax);
    s.nominal_axis = Eigen::Vector3d::Zero();
    s.nominal_axis(ax) = s.axis(ax) >= 0 ? 1 : -1;
    s.alignment_error_mrad = std::acos(std::clamp(s.axis.dot(s.nominal_axis), -1.0, 1.0)) * 1000;
    pooled += s.sigma_lambda * s.sigma_lambda;
    c.sensors.push_back(s);
  }
  c.sigma_lambda = std::sqrt(pooled / static_cast<double>(q));
  // Compensation: eq. 15 x = F⁻¹ (λ − Δ) for q = 3, the least-squares pseudo-inverse for q > 3.
  Eigen::MatrixXd F(q, 3);
  for (long j = 0; j < q; ++j) F.row(j) = G.col(j).head<3>().transpose();
  if (q < 3) {
    c.refusal = "compensation needs at least 3 sensors to solve for 3 rates; found " + std::to_string(q);
  } else {
    Eigen::JacobiSVD<Eigen::MatrixXd> fs(F);
    const double cond = fs.singularValues()(0) / fs.singularValues()(2);
    if (!(cond < 1e8)) {
      c.refusal = "the sensors' axes do not span three dimensions (condition number of F " + fmt(cond) + ")";
    } else {
      c.has_compensation = true;
      c.compensation = F.completeOrthogonalDecomposition().pseudoInverse();
      c.comp_bias = G.row(3).transpose();
    }
  }
  return c;
}

std::string calibration_yaml(const Calibration& c) {
  YAML::Emitter y;
  y.SetNullFormat(YAML::LowerNull);  // "compensation: null", as the reader's tests expect
  y.SetPreCommentIndent(3);          // "null   # why", the spacing the file always had
  auto vec = [&](const Eigen::VectorXd& v) {
    y << YAML::Flow << YAML::BeginSeq;
    for (long i = 0; i < v.size(); ++i) y << fmt(v(i));
    y << YAML::EndSeq;
  };
  auto put = [&](const char* key, const std::string& value) { y << YAML::Key << key << YAML::Value << value; };
  y << YAML::Comment("wtsim calibrate: least squares on " + std::to_string(c.settings) + " table settings (" +
                     std::to_string(c.samples) + " samples), fitted to the per-setting means");
  y << YAML::BeginMap << YAML::Key << "sensors" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : c.sensors) {
    // Names come from CSV headers: always quoted, so "a: b" or "[z]" stays a string.
    y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << s.name;
    y << YAML::Key << "f_V_per_deg_s" << YAML::Value; vec(s.f);
    put("bias_V", fmt(s.bias));
    put("scale_factor_V_per_deg_s", fmt(s.scale_factor));
    y << YAML::Key << "axis" << YAML::Value; vec(s.axis);
    y << YAML::Key << "nominal_axis" << YAML::Value; vec(s.nominal_axis);
    put("alignment_error_mrad", fmt(s.alignment_error_mrad));
    y << YAML::Key << "sigma_f" << YAML::Value; vec(s.sigma_f);
    put("sigma_bias", fmt(s.sigma_bias));
    put("sigma_lambda_V", fmt(s.sigma_lambda));
    y << YAML::EndMap;
  }
  y << YAML::EndSeq;
  put("sigma_lambda_V", fmt(c.sigma_lambda));
  put("settings", std::to_string(c.settings));
  put("samples", std::to_string(c.samples));
  put("condition_number", fmt(c.condition));
  y << YAML::Key << "compensation" << YAML::Value;
  if (c.has_compensation) {
    y << YAML::BeginMap << YAML::Key << "matrix_deg_s_per_V" << YAML::Value << YAML::BeginSeq;
    for (long i = 0; i < c.compensation.rows(); ++i) vec(c.compensation.row(i).transpose());
    y << YAML::EndSeq << YAML::Key << "bias_V" << YAML::Value;
    vec(c.comp_bias);
    y << YAML::EndMap;
  } else {
    y << YAML::Null << YAML::Comment(c.refusal);
  }
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

std::string simulate_rate_table(const Scenario& sc, const std::string& imu, const ProcedureParams& p,
                                std::uint64_t seed) {
  namespace ss = models::sensors;
  const auto& suite = sc.imus.at(imu);
  // The variant's gyro chain up to its analog output (the computer stage is the rig's own A/D
  // here), then the calibration rig: NF 4th-order low-pass and the PC-98's A/D.
  models::ChainParams cp = suite.gyro;
  while (!cp.stages.empty() && ss::conversion_of(cp.stages.back()) == ss::Conversion::computer_input) cp.stages.pop_back();
  bool volts = false;
  for (const auto& s : cp.stages)
    if (ss::conversion_of(s) == ss::Conversion::dac) volts = true;
  if (!volts) throw CalibrationError("variant " + imu + " has no analog (D/A) gyro output to calibrate");
  ss::AnalogParams nf;
  nf.family = ss::FilterFamily::butterworth;
  nf.order = p.filter_order;
  nf.cutoff_hz = p.filter_hz;
  nf.period_s = 0.001;
  cp.stages.push_back(nf);
  ss::ComputerInputParams adc;
  adc.adc_bits = p.adc_bits;
  adc.adc_range_V = p.adc_range_V;
  cp.stages.push_back(adc);

  std::vector<Eigen::Vector3d> settings;
  std::vector<Eigen::Vector3d> dirs = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  if (p.diagonals)
    for (Eigen::Vector3d d : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, 1), Eigen::Vector3d(-1, 1, 1), Eigen::Vector3d(1, 1, -1)})
      dirs.push_back(d.normalized());
  const int n = static_cast<int>(std::llround(p.max_rate_deg_s / p.step_deg_s));
  for (const auto& d : dirs)
    for (int k = -n; k <= n; ++k) settings.push_back(d * (k * p.step_deg_s));

  Rng rng(derive_seed(seed, "rate_table"));
  std::string out = "x_deg_s,y_deg_s,z_deg_s,gx_V,gy_V,gz_V\n";
  const TickClock& clk = sc.clock;
  const Tick step = clk.nearest(0.0005), sample = clk.nearest(1.0 / p.sample_hz);
  models::Chain chain(cp, clk, derive_seed(seed, "gyro/" + imu));
  Tick k = 0;
  bool first = true;
  for (const auto& nominal : settings) {
    // The table's true rate differs from its setting by up to ±0.025 % (uniform).
    const Eigen::Vector3d actual = nominal * (1 + p.table_accuracy * (2 * rng.uniform() - 1));
    const ss::Vec in = actual * units::kRadPerDeg;
    if (first) { chain.initialise_raw(in, {}); first = false; }
    const Tick settle_end = k + clk.nearest(p.settle_s), end = settle_end + clk.nearest(p.record_s);
    for (Tick t = k + step; t <= end; t += step) {
      chain.update_raw(t, in, {});
      if (t > settle_end && (t - settle_end) % sample == 0) {
        out += fmt(nominal(0)) + "," + fmt(nominal(1)) + "," + fmt(nominal(2));
        for (long j = 0; j < chain.out().size(); ++j) out += "," + fmt(chain.out()(j));
        out += "\n";
      }
    }
    k = end;
  }
  return out;
}

}  // namespace wtsim::sim
