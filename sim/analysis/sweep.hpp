#pragma once
// `wtsim sweep`: the trade study of the memo's remedy (sec. 3.3 (2)): a base variant's gyro
// chain rebuilt for each quantisation word length and update period, flown on one case over
// several seeds; osc_index_deg_s (the test axis's settled motion) mean and spread per combination,
// and each cell against the 14-bit/1 ms reference paired by seed, with an equivalence test.
#include <optional>
#include <string>
#include <vector>

#include "sim/progress.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

/// The base variant with its gyro output quantised to `bits` over the same range and coding,
/// updated (and, where the base has a latency, delayed) every `update_s`; the FOG's and the error
/// model's sample periods and an unfiltered analog line follow the update; the computer's A/D
/// gets at least `bits` (the memo's remedy names A/D and D/A alike; from the base A/D's 12 bits
/// on, a ±10 V A/D reading the FOG's ±5 V output at the same word length is the coarser step,
/// about twice the output's, which the description and sweep.csv's adc_step_deg_s state).
models::SuiteParams derive_variant(const models::SuiteParams& base, int bits, double update_s, const std::string& name);

/// The remedy the cells are judged against (memo sec. 3.3 (2), finding 4: about 14 bits and 1 ms),
/// and the equivalence margin: a cell is equivalent when the 95 % interval of its paired
/// difference from the reference (same seeds) lies inside ±15 % of the reference's mean (two
/// one-sided tests at 2.5 %), the margin report.md's finding 4 uses.
inline constexpr int kSweepReferenceBits = 14;
inline constexpr double kSweepReferenceUpdate_s = 0.001;
inline constexpr double kSweepEquivalenceMargin = 0.15;

struct SweepRow {
  int bits = 0;
  double update_s = 0;
  int seeds = 0;
  double osc_mean = 0, osc_std = 0;      ///< [rad/s]
  double peak_mean = 0;                  ///< [rad/s] peak true rate on the test axis
  int not_ok = 0;                        ///< runs whose status was not ok
  /// [rad/s] osc_index minus the reference cell's, paired by seed: mean and 95 % interval (the
  /// interval empty with fewer than 2 seeds or no spread), the margin, and the verdict.
  double diff_mean = 0;
  std::optional<double> diff_low, diff_high;
  double margin = 0;
  bool equivalent = false;
  double output_step = 0, adc_step = 0;  ///< [rad/s] the gyro output's step and the A/D's (models::chain_steps), worst axis
};

/// `progress`: runs done of the grid's, on stderr (progress.hpp).
std::vector<SweepRow> run_sweep(const Scenario& sc, const std::string& case_id, const std::string& base,
                                const std::vector<int>& bits, const std::vector<double>& update_s, int seeds, int jobs,
                                ProgressStyle progress = ProgressStyle::none);

std::string sweep_csv(const std::vector<SweepRow>& rows);

/// The study's answer, one line each: per update period the smallest word length equivalent to
/// the reference, per word length the longest equivalent period ("none" where no cell is).
std::string sweep_summary(const std::vector<SweepRow>& rows);

}  // namespace wtsim::sim
