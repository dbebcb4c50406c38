// Least-squares fits of the paper's macroscopic laws (Eqs 8, 10a, 10b, 12, 14, 16)
// to a campaign table, reusing the law implementations of macroscopic_laws.h: a
// fit only chooses which constants of MacroLawConstants are free.
#pragma once

#include "fit/macroscopic_laws.h"

#include <cmath>
#include <string>
#include <vector>

namespace mhbs::fit
{
  /// One biaxial test (or one group of tests for c, φ), SI units, φ in degrees.
  /// c and φ come from the peak t–s line over several σ3' and may be NaN on rows
  /// that do not carry them.
  struct CampaignRecord
  {
    MacroState state;
    double     E50 = 0, c = 0, phi = 0;
    /// The sample's generation seed (0: not recorded). Rows of one (seed, state
    /// without σ3') group share c and φ: a fit counts that group once.
    long seed = 0;
  };

  struct LawFit
  {
    std::string              law;      ///< "eq8", "eq10a", ...
    std::string              quantity; ///< "E50", "c" or "phi"
    std::vector<std::string> names;    ///< fitted constants
    std::vector<double>      values, standard_errors;
    double                   r2 = 0, rmse = 0; ///< on the quantity, in its units
    int                      points = 0;
    /// Against the seed scatter: the points grouped by state (S_MH within 0.005, σw,
    /// T, ρ, and σ3' for E50), replicates being the seeds. NaN where the table has
    /// no replicates (one point per state) or no more states than constants.
    int    states     = 0;
    double r2_ceiling = NAN; ///< the best R² on the points: each predicted by its state's mean
    /// R² of the states' means (mean residual per state against the means' spread):
    /// what n seeds per state buy, since a mean has √n less scatter than a point.
    double r2_means = NAN;
    /// The R² of the means that a law right in the mean reaches on average with
    /// these seeds: 1 − (states − constants)/states · Σ s²/n_state / SS_means, s² the
    /// pure-error variance of one point (a fit of p constants to m noisy means
    /// leaves m − p of their m noise variances in the residual).
    double r2_means_expected = NAN;
    /// Lack-of-fit F test: F = (SS_lof / (states − constants)) / (SS_pe / (points −
    /// states)), SS_pe the scatter of the residuals about their state's mean (pure
    /// error), SS_lof = Σ n_state ē_state². p the probability of an F this large for
    /// a law that is right in the mean and seed scatter equal in every state: p <
    /// 0.05 says the law misses the data beyond their scatter.
    double lack_of_fit_F = NAN, lack_of_fit_p = NAN;
    bool   converged = false;
    bool   paper     = true; ///< the paper's form (else an alternative, Law::paper)
  };

  /// Fits every law for which the table has data. `constants` gives the start
  /// values and S_MH0 (not fitted) and receives the fitted constants. `also_free`
  /// names constants that a law takes as given (Law::given, e.g. "t6") to fit
  /// too; InputError for any other name.
  std::vector<LawFit> fit_laws(const std::vector<CampaignRecord> &records, MacroLawConstants &constants,
                               const std::vector<std::string> &also_free = {});

  /// Reads a campaign table (CSV, '#' comments, header names with [unit]):
  /// sigma_w, T, rho, S_MH, sigma3, E50, c, phi and optionally seed. Throws InputError naming the
  /// file, line and column on a bad table.
  std::vector<CampaignRecord> read_campaign_table(const std::string &path);
  std::string                 campaign_table_header();
  std::string                 campaign_table_row(const CampaignRecord &r);

  /// Each fitted law along the table's σw range (`points` values) at each
  /// saturation group's mean S_MH (rows within 0.005 of each other, in table
  /// order) and each σ3' of the table (the first row's T and ρ), as CSV with a
  /// header: law,quantity,S_MH,sigma_w,sigma3,value — the curves that plots draw
  /// through the campaign's points (`mhbs campaign` and `mhbs fit` alike).
  std::string law_curves_csv(const MacroLawConstants &k, const std::vector<LawFit> &fits,
                             const std::vector<CampaignRecord> &records, int points = 41);

  /// The constants as a `laws` subsection of a .prm file, with the fits' quality
  /// in comments: usable as `mhbs surrogate fitted.prm` or with `mhbs wellbore`.
  std::string surrogate_prm(const MacroLawConstants &k, const std::vector<LawFit> &fits, const std::string &source);
} // namespace mhbs::fit
