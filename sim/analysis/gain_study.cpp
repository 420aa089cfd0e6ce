#include "sim/analysis/gain_study.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "controllers/sas.hpp"
#include "sim/io/csv.hpp"
#include "sim/linearize.hpp"
#include "sim/trim.hpp"

namespace wtsim::sim {

std::vector<double> default_gain_scales() {
  std::vector<double> s;
  for (int k = 2; k <= 20; ++k) s.push_back(0.25 * k);  // exact in binary: no 0.1-style drift
  return s;
}

Scenario with_sas_gains_scaled(const Scenario& sc, double scale, const GainAxes& axes) {
  if (!(std::isfinite(scale) && scale > 0))
    throw std::invalid_argument("gain scale: expected a finite number > 0, found " + io::format_number(scale));
  const auto* sas = dynamic_cast<const controllers::Sas*>(sc.law.get());
  if (!sas) throw std::invalid_argument("the gain study scales the `sas` law's gains; the config's law is another type");
  controllers::SasParams p = sas->params();
  controllers::AxisGains* axis[3] = {&p.pitch, &p.roll, &p.yaw};
  for (int j = 0; j < 3; ++j)
    if (axes[j]) { axis[j]->k_rate_s *= scale; axis[j]->k_attitude *= scale; }
  Scenario out = sc;
  out.law = std::make_shared<const controllers::Sas>(p);
  return out;
}

namespace {

/// The least-damped governed sampled mode of one clock's rows (as sampled_modes picks `worst`).
const ModeRow* least_governed(const std::vector<ModeRow>& modes, const std::string& clock) {
  const ModeRow* best = nullptr;
  for (const auto& m : modes)
    if (m.clock == clock && governed(m.mode) && m.mode != "controller/sensor state" &&
        (!best || m.damping < best->damping))
      best = &m;
  return best;
}

void study_variant(const Scenario& sc, const LinearModel& lm, const std::string& imu, bool reference, double scale,
                   std::vector<GainRow>& out) {
  const std::vector<MarginRow> margin_rows = margins(sc, lm, imu, true);
  const std::vector<ModeRow> modes = sampled_modes(sc, lm, imu);
  for (const auto& m : margin_rows) {
    GainRow r;
    r.gain_scale = scale;
    r.imu = imu;
    r.reference = reference;
    r.clock = m.clock;
    r.loop = m.loop;
    r.gain_margin_db = m.gain_margin_db;
    r.phase_margin_deg = m.phase_margin_deg;
    r.delay_margin_ms = m.delay_margin_ms;
    r.crossover_hz = m.crossover_hz;
    // margins() and sampled_modes() label their clocks alike (both from the chains' phases).
    if (const ModeRow* g = least_governed(modes, m.clock)) {
      r.min_governed_damping = g->damping;
      r.min_governed_mode = g->mode;
      r.min_governed_freq_hz = g->freq_hz;
    }
    out.push_back(r);
  }
}

/// The rule clock of one variant's rows: `worst` when it has one, else `given`.
std::string rule_clock(const std::vector<GainRow>& rows, const std::string& imu) {
  for (const auto& r : rows)
    if (r.imu == imu && r.clock == "worst") return "worst";
  return "given";
}

const GainRow* find_row(const std::vector<GainRow>& rows, double scale, const std::string& imu, const std::string& clock,
                        const std::string& loop = "") {
  for (const auto& r : rows)
    if (r.gain_scale == scale && r.imu == imu && r.clock == clock && (loop.empty() || r.loop == loop)) return &r;
  return nullptr;
}

std::string cell(const std::optional<double>& v) { return v ? io::format_number(*v) : ""; }

}  // namespace

std::vector<GainOnset> find_onsets(const std::vector<GainRow>& rows, const std::string& reference,
                                   const std::vector<std::string>& imus) {
  std::vector<double> scales;
  for (const auto& r : rows)
    if (r.imu == reference) scales.push_back(r.gain_scale);
  std::sort(scales.begin(), scales.end());
  scales.erase(std::unique(scales.begin(), scales.end()), scales.end());
  const std::string ref_clock = rule_clock(rows, reference);
  std::vector<GainOnset> out;
  for (const auto& imu : imus) {
    GainOnset o;
    o.imu = imu;
    o.reference = reference;
    o.clock = rule_clock(rows, imu);
    o.reference_clock = ref_clock;
    o.max_scale = scales.empty() ? 0 : scales.back();
    for (double s : scales) {
      const GainRow* ref = find_row(rows, s, reference, ref_clock);
      const GainRow* var = find_row(rows, s, imu, o.clock);
      if (!ref || !var) continue;
      const double zr = ref->min_governed_damping, zv = var->min_governed_damping;
      // The floor from the design gains upward: below s = 1 a mode may sit under it for want of gain.
      if (s >= 1 && !o.reference_floor_scale && zr < kDampingFloor) o.reference_floor_scale = s;
      if (s >= 1 && !o.floor_scale && zv < kDampingFloor) o.floor_scale = s;
      // ζ_ref − ζ_var > kOnsetDrop ζ_ref, only where the reference is stable (ζ_ref > 0).
      if (o.scale || !(zr > 0) || !(zr - zv > kOnsetDrop * zr)) continue;
      o.scale = s;
      o.reference_damping = zr;
      o.damping = zv;
      o.reference_mode = ref->min_governed_mode;
      o.mode = var->min_governed_mode;
      o.drop_fraction = (zr - zv) / zr;
      // The loop the reference has least phase margin on: where the gain has eaten the most.
      const GainRow* least = nullptr;
      for (const auto& r : rows)
        if (r.gain_scale == s && r.imu == reference && r.clock == ref_clock && (!least || r.phase_margin_deg < least->phase_margin_deg))
          least = &r;
      o.loop = least->loop;
      o.reference_phase_margin_deg = least->phase_margin_deg;
      const GainRow* vl = find_row(rows, s, imu, o.clock, o.loop);
      o.phase_margin_deg = vl ? vl->phase_margin_deg : NAN;
    }
    out.push_back(o);
  }
  return out;
}

GainStudy run_gain_study(const Scenario& sc, const GainStudyOptions& o) {
  if (!sc.imus.count(o.reference)) throw std::invalid_argument("--reference: unknown sensor variant \"" + o.reference + "\"");
  for (const auto& n : o.imus)
    if (!sc.imus.count(n)) throw std::invalid_argument("--imu: unknown sensor variant \"" + n + "\"");
  std::vector<double> scales = o.scales;
  if (scales.empty()) throw std::invalid_argument("--scales: expected at least one gain scale");
  for (double s : scales)
    if (!(std::isfinite(s) && s > 0)) throw std::invalid_argument("--scales: expected gain scales > 0, found " + io::format_number(s));
  std::sort(scales.begin(), scales.end());
  scales.erase(std::unique(scales.begin(), scales.end()), scales.end());
  std::vector<std::string> variants;
  for (const auto& n : o.imus)
    if (n != o.reference && std::find(variants.begin(), variants.end(), n) == variants.end()) variants.push_back(n);

  // One trim and one linear plant for every scale (the header says why they hold no gain).
  const LinearModel lm = linearize(sc, trim(sc, o.wind_mps));
  GainStudy st;
  st.wind_mps = o.wind_mps;
  Progress progress(o.progress, "wtsim gains", scales.size() * (variants.size() + 1), "studies");
  for (double s : scales) {
    const Scenario scaled = with_sas_gains_scaled(sc, s, o.axes);
    study_variant(scaled, lm, o.reference, true, s, st.rows);
    progress.advance();
    for (const auto& n : variants) {
      study_variant(scaled, lm, n, false, s, st.rows);
      progress.advance();
    }
  }
  progress.finish();
  st.onsets = find_onsets(st.rows, o.reference, variants);
  return st;
}

std::string onset_rule_text() {
  return "onset: the smallest gain scale at which the variant's least governed damping ratio (rule clock: worst for "
         "random chains; else given) is more than " +
         io::format_number(kOnsetDrop * 100) + " % below the reference's at the same scale (the reference stable there)";
}

std::string onset_verdict(const GainOnset& o) {
  return o.scale ? "onset at s=" + io::format_number(*o.scale) : "not reached up to s=" + io::format_number(o.max_scale);
}

std::string gains_csv(const GainStudy& st) {
  std::string out =
      "wind_mps,gain_scale,imu,role,clock,loop,gain_margin_db,phase_margin_deg,delay_margin_ms,crossover_hz,"
      "min_governed_damping,min_governed_mode,min_governed_freq_hz\n";
  auto num = [](double v) { return io::format_number(v); };
  for (const auto& r : st.rows) {
    for (const std::string& c :
         {num(st.wind_mps), num(r.gain_scale), r.imu, std::string(r.reference ? "reference" : "variant"), r.clock, r.loop,
          num(r.gain_margin_db), num(r.phase_margin_deg), num(r.delay_margin_ms), num(r.crossover_hz),
          num(r.min_governed_damping), r.min_governed_mode, num(r.min_governed_freq_hz)}) {
      io::append_csv_cell(out, c);
      out += ',';
    }
    out.back() = '\n';
  }
  return out;
}

std::string gains_summary_csv(const GainStudy& st) {
  std::string out =
      "wind_mps,imu,reference,clock,reference_clock,onset_scale,verdict,loop,reference_phase_margin_deg,phase_margin_deg,"
      "reference_min_governed_damping,min_governed_damping,damping_drop_fraction,reference_min_governed_mode,"
      "min_governed_mode,below_floor_scale,reference_below_floor_scale,max_scale,rule\n";
  auto num = [](double v) { return io::format_number(v); };
  for (const auto& o : st.onsets) {
    const bool at = o.scale.has_value();
    for (const std::string& c :
         {num(st.wind_mps), o.imu, o.reference, o.clock, o.reference_clock, cell(o.scale), onset_verdict(o),
          at ? o.loop : "", at ? num(o.reference_phase_margin_deg) : "", at ? num(o.phase_margin_deg) : "",
          at ? num(o.reference_damping) : "", at ? num(o.damping) : "", at ? num(o.drop_fraction) : "",
          at ? o.reference_mode : "", at ? o.mode : "", cell(o.floor_scale), cell(o.reference_floor_scale), num(o.max_scale),
          onset_rule_text()}) {
      io::append_csv_cell(out, c);
      out += ',';
    }
    out.back() = '\n';
  }
  return out;
}

}  // namespace wtsim::sim
