// Least-squares fits of the paper's macroscopic laws (Eqs 8, 10a, 10b, 12, 14, 16)
// to a campaign table, reusing the law implementations of macroscopic_laws.h: a
// fit only chooses which constants of MacroLawConstants are free.
#pragma once

#include "fit/macroscopic_laws.h"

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
    int                      points    = 0;
    bool                     converged = false;
    bool                     paper     = true; ///< the paper's form (else an alternative, Law::paper)
  };

  /// Fits every law for which the table has data. `constants` gives the start
  /// values and S_MH0 (not fitted) and receives the fitted constants.
  std::vector<LawFit> fit_laws(const std::vector<CampaignRecord> &records, MacroLawConstants &constants);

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
