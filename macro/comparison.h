// The speed-versus-error comparison of `mhbs compare`: the same wellbore drawdown
// with several material-model variants, each run timed and measured against one
// reference. This header is deal.II-free; the runs are run_wellbore()'s.
//
// A variant is  model[/fitted][:margin][@refinements]
//   model        a registry model (elastic, mohr_coulomb, dem_rve, adaptive) or
//                closed_form (the Mohr–Coulomb cavity / Kirsch solution: no mesh)
//   /fitted      the Mohr–Coulomb constants of a fitted surrogate instead of the
//                base problem's
//   :margin      adaptive only: the variant's switch margin
//   @R           the variant's mesh refinements
// The reference is fixed before any run: the named variant, else the full-DEM
// variant with the most refinements, else each run's own closed form (the costliest
// run that ran where one has none). A failed reference is never replaced: the
// table of what ran is kept and reference_failure() says why nothing was measured.
#pragma once

#include "macro/wellbore.h"

#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace mhbs::macro
{
  struct ComparisonVariant
  {
    std::string text; ///< as written: the variant's name
    std::string model;
    bool        fitted      = false;
    double      margin      = std::numeric_limits<double>::quiet_NaN(); ///< NaN: the base problem's
    unsigned    refinements = 0;
    bool        closed_form() const { return model == "closed_form"; }
    /// A directory name without '/' or ':'.
    std::string directory() const;
  };

  /// The comma-separated variants of `text` (parameter compare/variants); a variant
  /// without @R has `default_refinements`. Throws InputError naming the bad one.
  std::vector<ComparisonVariant> parse_comparison_variants(const std::string &text, unsigned default_refinements);

  /// (r, σr', σθ') along θ = 0, as WellboreResult::profile.
  using StressProfile = std::vector<std::array<double, 3>>;

  /// A variant's outcome.
  struct ComparisonOutcome
  {
    WellboreResult run; ///< empty for the closed form and a failed run
    double         wall_time = 0, closure = 0, plastic_radius = 0;
    StressProfile  profile;
    bool           has_closed_form = false; ///< run.reference is valid
    std::string    failure;                 ///< the run's one-line error (no equilibrium, ...); empty: it ran
  };

  /// One row of the table; nullopt: not measured (a JSON null, "-" in a table).
  struct ComparisonRow
  {
    const ComparisonVariant *variant   = nullptr;
    const WellboreResult    *run       = nullptr; ///< its counters (zero for the closed form and a failed run)
    double                   wall_time = 0;
    std::optional<double>    speedup, wall_displacement, plastic_radius;
    std::optional<double>    error_wall_displacement, error_plastic_radius, error_stress_l2;
    std::string              status; ///< "ok" or "failed: <why>"
  };

  /// What the caller contributes: the parameters this library does not read, and
  /// the progress lines. Every member may be empty.
  struct ComparisonHooks
  {
    /// The constants of the /fitted variants: asked for once, at the first of them.
    std::function<MohrCoulombMaterial()> fitted_constants;
    /// Completes and checks a variant's parameters (throws InputError), after the
    /// variant's model, constants, margin and refinements are set.
    std::function<void(const ComparisonVariant &, WellboreParameters &)> complete_parameters;
    /// The path of a file or directory `name` in the output directory.
    std::function<std::string(const std::string &name)> output_file;
    /// Warnings of a run that ran; may clear r.reference.available (no closed form).
    std::function<std::vector<std::string>(const WellboreParameters &, WellboreResult &)> validity_warnings;
    /// Around each mesh run: started, then finished (ran or failed) or aborted (an
    /// exception that is not an outcome, e.g. an interruption, leaves run()).
    std::function<void(std::size_t variant)>                            run_started;
    std::function<void(std::size_t variant, const ComparisonOutcome &)> run_finished;
    std::function<void(std::size_t variant)>                            run_aborted;
  };

  class Comparison
  {
  public:
    /// Chooses the reference (`reference`: a variant's name or "auto") and builds
    /// every variant's parameters, so that a bad variant fails before any run.
    Comparison(const WellboreParameters &base, std::vector<ComparisonVariant> variants, const std::string &reference,
               ComparisonHooks hooks);

    /// Runs every mesh variant (collective over MPI_COMM_WORLD), settles the
    /// reference, then evaluates the closed-form variants at its radii.
    void run();

    const std::vector<ComparisonVariant> &variants() const { return variants_; }
    const std::vector<ComparisonOutcome> &outcomes() const { return outcomes_; }
    /// The failures and validity warnings of the runs, "<variant>: <warning>".
    const std::vector<std::string> &warnings() const { return warnings_; }
    /// After run(): the table, one row per variant.
    std::vector<ComparisonRow> rows() const;
    /// The errors are measured against each run's own closed form.
    bool analytic() const { return analytic_; }
    /// For the table header: "the closed form of each run", "variant X", ...
    std::string reference_description() const;
    /// For the summary: "closed_form", the reference variant's name, or "".
    std::string reference_name() const;
    /// "" or the one line why no errors could be measured.
    const std::string &reference_failure() const { return reference_failure_; }

  private:
    WellboreParameters prepare_variant(const ComparisonVariant &v);
    void               run_variant(std::size_t i);
    void               record_failure(std::size_t i, const std::string &failure, double wall_time);
    void               record_run(std::size_t i);
    void               settle_reference();
    void               evaluate_closed_form(std::size_t i);
    ComparisonRow      row(std::size_t i, double reference_time) const;

    WellboreParameters                 base_;
    std::vector<ComparisonVariant>     variants_;
    ComparisonHooks                    hooks_;
    std::optional<MohrCoulombMaterial> fitted_;
    std::vector<WellboreParameters>    parameters_;
    std::vector<ComparisonOutcome>     outcomes_;
    std::vector<std::string>           warnings_;
    long                               reference_ = -1; ///< a variant, or -1: none chosen
    bool                               analytic_  = false;
    std::string                        reference_failure_;
  };
} // namespace mhbs::macro
