// The variants of a wellbore comparison: their parameters, their runs, the
// reference and the table of cost and error (macro/comparison.h).
#include "macro/comparison.h"

#include "macro/analytic_solutions.h"
#include "micro/input_error.h"
#include "micro/input_text.h"
#include "micro/interrupt.h"
#include "micro/numerical_failure.h"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace mhbs::macro
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    /// Calls `hook` unless the caller left it empty.
    template <typename Hook, typename... Args>
    void notify(const Hook &hook, const Args &...args)
    {
      if (hook)
        hook(args...);
    }

    double seconds_since(std::chrono::steady_clock::time_point start)
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }

    /// One variant of compare/variants, `item` trimmed; `bad` is the error of a
    /// malformed one.
    ComparisonVariant parse_variant(const std::string &item, unsigned default_refinements, const InputError &bad)
    {
      ComparisonVariant x;
      std::string       rest = x.text = item;
      long              ref           = default_refinements;
      const auto        at            = rest.find('@');
      if (at != std::string::npos)
        {
          if (!parse_integer(rest.substr(at + 1), ref) || ref < 0 || ref > 8)
            throw bad;
          rest.erase(at);
        }
      if (const auto colon = rest.find(':'); colon != std::string::npos)
        {
          if (!parse_decimal(rest.substr(colon + 1), x.margin) || !(x.margin >= 0 && x.margin <= 1))
            throw bad;
          rest.erase(colon);
        }
      if (const auto slash = rest.find('/'); slash != std::string::npos)
        {
          if (rest.substr(slash + 1) != "fitted")
            throw bad;
          x.fitted = true;
          rest.erase(slash);
        }
      x.model       = rest;
      x.refinements = unsigned(ref);
      if ((!x.closed_form() && model_id(x.model) < 0) || (std::isfinite(x.margin) && x.model != "adaptive"))
        throw bad;
      if (x.closed_form() && at != std::string::npos) // no mesh: '@R' would be silently ignored
        throw InputError("compare/variants", "'" + item + "'",
                         "the closed form has no mesh to refine; allowed: closed_form or closed_form/fitted "
                         "without @refinements");
      return x;
    }

    /// The reference, from the variants alone (before any run, so that a failure
    /// cannot change it): compare/reference, else the full-DEM variant with the most
    /// refinements (the costliest; the first of equals), else -1: each run's closed form.
    long choose_reference(const std::string &named, const std::vector<ComparisonVariant> &v)
    {
      long best = -1;
      for (std::size_t i = 0; i < v.size(); ++i)
        if (named == "auto" ? v[i].model == "dem_rve" && (best < 0 || v[i].refinements > v[best].refinements)
                            : v[i].text == named)
          best = long(i);
      if (named != "auto" && best < 0)
        {
          std::string names;
          for (const auto &x : v)
            names += (names.empty() ? "" : ", ") + x.text;
          throw InputError("compare/reference", "'" + named + "'",
                           "allowed: auto or one of compare/variants (" + names + ")");
        }
      return best;
    }

    double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

    /// Piecewise-linear value of column k of `p` (sorted by r) at r, clamped at the ends.
    double interpolate(const StressProfile &p, double r, int k)
    {
      if (r <= p.front()[0])
        return p.front()[k];
      if (r >= p.back()[0])
        return p.back()[k];
      const auto   hi = std::lower_bound(p.begin(), p.end(), r, [](const auto &q, double x) { return q[0] < x; });
      const auto   lo = hi - 1;
      const double w  = ((*hi)[0] - (*lo)[0]) > 0 ? (r - (*lo)[0]) / ((*hi)[0] - (*lo)[0]) : 0.0;
      return (1 - w) * (*lo)[k] + w * (*hi)[k];
    }

    /// Discrete L2 error of the radial and hoop stress profiles at the
    /// reference's radii (graded toward the wall, like the mesh), relative to the
    /// reference's stress change from the in-situ state (σr0 = σH', σθ0 = σh' on θ = 0).
    double profile_error(StressProfile p, const StressProfile &ref, double sr0, double st0)
    {
      if (p.empty() || ref.empty())
        return nan;
      std::sort(p.begin(), p.end());
      double num = 0, den = 0;
      for (const auto &q : ref)
        {
          const double dr = interpolate(p, q[0], 1) - q[1], dt = interpolate(p, q[0], 2) - q[2];
          num += dr * dr + dt * dt;
          den += (q[1] - sr0) * (q[1] - sr0) + (q[2] - st0) * (q[2] - st0);
        }
      return den > 0 ? std::sqrt(num / den) : nan;
    }

    /// The closed form of the problem `p` with the material `m` (effective stresses).
    std::optional<WellboreClosedForm> closed_form_of(const WellboreParameters &p, const MaterialSpec &m)
    {
      return wellbore_closed_form(m, p.inner_radius, p.sigma_H - p.pore_pressure, p.sigma_h - p.pore_pressure,
                                  p.mud_pressure - p.pore_pressure);
    }
  } // namespace

  std::string ComparisonVariant::directory() const
  {
    std::string d = text;
    std::replace(d.begin(), d.end(), '/', '-');
    std::replace(d.begin(), d.end(), ':', '_');
    return d;
  }

  std::vector<ComparisonVariant> parse_comparison_variants(const std::string &text, unsigned default_refinements)
  {
    const std::string allowed = "allowed: model[/fitted][:margin][@refinements] with model closed_form|" +
                                material_model_names() + ", margin in [0, 1] (adaptive only), 0 <= refinements <= 8";
    std::vector<ComparisonVariant> v;
    std::stringstream              in(text);
    std::string                    item;
    while (std::getline(in, item, ','))
      {
        item.erase(0, item.find_first_not_of(" \t"));
        item.erase(item.find_last_not_of(" \t") + 1);
        const ComparisonVariant x =
            parse_variant(item, default_refinements, InputError("compare/variants", "'" + item + "'", allowed));
        for (const auto &y : v)
          if (y.text == x.text)
            throw InputError("compare/variants", "'" + item + "' twice", "allowed: each variant once");
        v.push_back(x);
      }
    if (v.empty())
      throw InputError("compare/variants", "''", "allowed: at least one variant");
    return v;
  }

  Comparison::Comparison(const WellboreParameters &base, std::vector<ComparisonVariant> variants,
                         const std::string &reference, ComparisonHooks hooks)
    : base_(base)
    , variants_(std::move(variants))
    , hooks_(std::move(hooks))
    , outcomes_(variants_.size())
  {
    reference_ = choose_reference(reference, variants_);
    for (const auto &v : variants_)
      parameters_.push_back(prepare_variant(v));
  }

  /// The base problem with the variant's model, constants, margin and mesh, quiet
  /// and without checkpoints (a comparison is not resumed).
  WellboreParameters Comparison::prepare_variant(const ComparisonVariant &v)
  {
    WellboreParameters p = base_;
    if (v.fitted && !fitted_)
      fitted_ = hooks_.fitted_constants ? hooks_.fitted_constants() : base_.material.constants;
    if (v.fitted)
      p.material.constants = *fitted_;
    p.material.model     = v.closed_form() ? "mohr_coulomb" : v.model;
    p.global_refinements = v.refinements;
    if (hooks_.complete_parameters)
      hooks_.complete_parameters(v, p);
    if (std::isfinite(v.margin)) // after the hook, which may read the model's own sections
      p.material.switch_margin = v.margin;
    if (v.closed_form() && !closed_form_of(p, p.material))
      throw InputError("compare/variants", "'" + v.text + "'",
                       "no closed form describes this problem (perfectly plastic Mohr-Coulomb with sigma_H = "
                       "sigma_h, or elastic); allowed: variants that run the mesh");
    p.vtu_interval        = 0;
    p.checkpoint_interval = 0;
    p.verbose             = false;
    p.output_directory    = hooks_.output_file ? hooks_.output_file(v.directory()) : v.directory();
    return p;
  }

  void Comparison::run()
  {
    for (std::size_t i = 0; i < variants_.size(); ++i)
      if (!variants_[i].closed_form())
        run_variant(i);
    settle_reference();
    // After the reference is settled: the closed forms are evaluated at its radii.
    for (std::size_t i = 0; i < variants_.size(); ++i)
      if (variants_[i].closed_form())
        evaluate_closed_form(i);
  }

  /// One mesh run in its own directory. A run that finds no equilibrium is an
  /// outcome of the comparison; an interruption ends it.
  void Comparison::run_variant(std::size_t i)
  {
    if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
      std::filesystem::create_directories(parameters_[i].output_directory);
    MPI_Barrier(MPI_COMM_WORLD);
    notify(hooks_.run_started, i);
    const auto start  = std::chrono::steady_clock::now();
    const auto failed = [&](const std::exception &e) {
      if (const int s = interrupt_signal()) // a signal during the RVEs' preparation: not a result
        {
          notify(hooks_.run_aborted, i);
          throw Interrupted(s);
        }
      record_failure(i, e.what(), seconds_since(start));
      notify(hooks_.run_finished, i, outcomes_[i]);
    };
    try
      {
        outcomes_[i].run = run_wellbore(parameters_[i]);
      }
    catch (const InputError &e) // collective: every rank has the same error
      {
        return failed(e);
      }
    catch (const NumericalFailure &e) // no equilibrium: collective too
      {
        return failed(e);
      }
    catch (...) // an interruption
      {
        notify(hooks_.run_aborted, i);
        throw;
      }
    record_run(i);
    notify(hooks_.run_finished, i, outcomes_[i]);
  }

  /// A variant that finds no equilibrium is a result of the comparison (the
  /// model cannot carry the load), not a reason to lose the others.
  void Comparison::record_failure(std::size_t i, const std::string &failure, double wall_time)
  {
    ComparisonOutcome &o = outcomes_[i];
    o.failure            = failure;
    o.wall_time          = wall_time;
    o.closure = o.plastic_radius = nan;
    warnings_.push_back(variants_[i].text + ": failed: " + o.failure);
  }

  void Comparison::record_run(std::size_t i)
  {
    ComparisonOutcome &o = outcomes_[i];
    if (hooks_.validity_warnings) // before has_closed_form: they may clear o.run.reference.available
      for (const auto &w : hooks_.validity_warnings(parameters_[i], o.run))
        warnings_.push_back(variants_[i].text + ": " + w);
    o.wall_time       = o.run.wall_time_s;
    o.closure         = o.run.steps.back().wall_closure;
    o.plastic_radius  = o.run.plastic_radius;
    o.profile         = o.run.profile;
    o.has_closed_form = o.run.reference.available;
  }

  /// After the runs: with a variant as the reference, whether it ran; with
  /// each run's closed form, whether every mesh run that ran has one (else
  /// the costliest of them is the reference, as the warnings say). Sets
  /// reference_failure_ to the one line why no errors can be measured.
  void Comparison::settle_reference()
  {
    const auto &v   = variants_;
    const auto &out = outcomes_;
    if (reference_ >= 0)
      {
        if (!out[reference_].failure.empty())
          reference_failure_ = InputError("compare/reference", "'" + v[reference_].text + "'",
                                          "the reference failed (" + out[reference_].failure +
                                              "), so no errors were measured; allowed: a reference that runs")
                                   .what();
        return;
      }
    bool        ran = false;
    std::string first_failure;
    analytic_ = true;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!v[i].closed_form() && out[i].failure.empty())
        ran = true, analytic_ = analytic_ && out[i].has_closed_form;
      else if (!v[i].closed_form() && first_failure.empty())
        first_failure = v[i].text + ": " + out[i].failure;
    if (!ran && !first_failure.empty())
      {
        analytic_          = false;
        reference_failure_ = "compare/variants: every variant on the mesh failed (" + first_failure +
                             "), so nothing was measured; allowed: variants that run";
        return;
      }
    if (!analytic_)
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!v[i].closed_form() && out[i].failure.empty() &&
            (reference_ < 0 || out[i].wall_time > out[reference_].wall_time))
          reference_ = long(i);
  }

  /// A closed-form variant at the reference's radii (or the wall-graded radii of
  /// the first run), timed like a run.
  void Comparison::evaluate_closed_form(std::size_t i)
  {
    const auto         start  = std::chrono::steady_clock::now();
    const auto         closed = *closed_form_of(base_, parameters_[i].material);
    ComparisonOutcome &o      = outcomes_[i];
    o.closure                 = -closed.at(base_.inner_radius, 0.25 * M_PI).u_r;
    o.plastic_radius          = closed.plastic_radius;
    StressProfile radii       = reference_ >= 0 ? outcomes_[reference_].profile : StressProfile{};
    for (const auto &x : outcomes_)
      if (radii.empty() && !x.profile.empty())
        radii = x.profile;
    for (const auto &q : radii)
      {
        const auto s = closed.at(q[0], 0.0);
        o.profile.push_back({{q[0], s.sigma_r, s.sigma_theta}});
      }
    o.wall_time = seconds_since(start);
  }

  std::vector<ComparisonRow> Comparison::rows() const
  {
    // The speedups are against the reference's time, else the slowest run's.
    double slowest = 0;
    for (const auto &o : outcomes_)
      slowest = std::max(slowest, o.wall_time);
    const double reference_time =
        reference_ >= 0 && reference_failure_.empty() ? outcomes_[reference_].wall_time : slowest;
    std::vector<ComparisonRow> table;
    for (std::size_t i = 0; i < variants_.size(); ++i)
      table.push_back(row(i, reference_time));
    return table;
  }

  ComparisonRow Comparison::row(std::size_t i, double reference_time) const
  {
    const ComparisonOutcome &o  = outcomes_[i];
    const bool               cf = variants_[i].closed_form();
    ComparisonRow            e;
    e.variant   = &variants_[i];
    e.run       = &o.run;
    e.wall_time = o.wall_time;
    if (!cf) // no mesh, no solve: not a speedup
      e.speedup = reference_time / std::max(o.wall_time, 1e-9);
    e.wall_displacement = o.closure;
    e.plastic_radius    = o.plastic_radius;
    e.status            = o.failure.empty() ? "ok" : "failed: " + o.failure;
    if (!o.failure.empty()) // nothing measured
      e.speedup = e.wall_displacement = e.plastic_radius = std::nullopt;
    if (!o.failure.empty() || !reference_failure_.empty()) // no errors
      return e;
    if (analytic_)
      {
        const ReferenceError &r   = o.run.reference;
        e.error_wall_displacement = cf ? 0.0 : r.error_wall_displacement;
        e.error_plastic_radius    = cf ? 0.0 : r.error_plastic_radius;
        e.error_stress_l2         = cf ? 0.0 : r.error_stress_l2;
        return e;
      }
    const ComparisonOutcome &ref = outcomes_[reference_];
    e.error_wall_displacement    = relative(o.closure, ref.closure);
    e.error_plastic_radius       = relative(o.plastic_radius, ref.plastic_radius);
    const double sr0 = base_.sigma_H - base_.pore_pressure, st0 = base_.sigma_h - base_.pore_pressure;
    if (const double l2 = profile_error(o.profile, ref.profile, sr0, st0); std::isfinite(l2))
      e.error_stress_l2 = l2;
    return e;
  }

  std::string Comparison::reference_description() const
  {
    if (analytic_)
      return "the closed form of each run";
    return (reference_ >= 0 ? "variant " + variants_[reference_].text : std::string("nothing")) +
           (reference_failure_.empty() ? "" : " (failed: no errors)");
  }

  std::string Comparison::reference_name() const
  {
    return analytic_ ? "closed_form" : reference_ >= 0 ? variants_[reference_].text : "";
  }
} // namespace mhbs::macro
