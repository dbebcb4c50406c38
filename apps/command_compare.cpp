// `mhbs compare`: the same wellbore drawdown with several material-model variants,
// each run timed and measured against a reference: the speed-versus-error table.
//
// A variant is  model[/fitted][:margin][@refinements]
//   model        a registry model (elastic, mohr_coulomb, dem_rve, adaptive) or
//                closed_form (the Mohr–Coulomb cavity / Kirsch solution: no mesh)
//   /fitted      the Mohr–Coulomb constants of compare/fitted_surrogate (a
//                surrogate.prm of `mhbs calibrate`) instead of section material
//   :margin      adaptive only: adaptive/switch_margin of this variant
//   @R           mesh/global_refinements of this variant
// The reference is fixed before any run: compare/reference, else the full-DEM
// variant with the most refinements, else each run's own closed form (the costliest
// run that ran where one has none). A failed reference is never replaced: the
// table of what ran is kept and the command exits with code 2.
#include "apps/command_compare.h"

#include "apps/command_wellbore.h"
#include "apps/rve_parameters.h"
#include "macro/analytic_solutions.h"
#include "micro/input_error.h"
#include "micro/input_text.h"
#include "micro/interrupt.h"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

namespace mhbs::app
{
  void declare_compare(ParameterSet &prm)
  {
    declare_wellbore(prm);
    prm.declare_string("compare/variants", "mohr_coulomb@2, mohr_coulomb@3, mohr_coulomb@4, mohr_coulomb@5",
                       "comma-separated variants model[/fitted][:margin][@refinements]; model: closed_form or " +
                           macro::material_model_names() +
                           "; /fitted: constants of compare/fitted_surrogate; :margin: adaptive/switch_margin");
    prm.declare_string("compare/fitted_surrogate", "",
                       "surrogate.prm written by mhbs calibrate (section material, parameters = explicit): the "
                       "constants of the /fitted variants");
    prm.declare_string("compare/reference", "auto",
                       "the variant the errors are measured against; auto: the full-DEM (dem_rve) variant, else "
                       "the closed form, else the most expensive run");
  }

  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    struct Variant
    {
      std::string text; ///< as written: the variant's name
      std::string model;
      bool        fitted      = false;
      double      margin      = nan;
      unsigned    refinements = 0;
      bool        closed_form() const { return model == "closed_form"; }
      /// A directory name without '/' or ':'.
      std::string directory() const
      {
        std::string d = text;
        std::replace(d.begin(), d.end(), '/', '-');
        std::replace(d.begin(), d.end(), ':', '_');
        return d;
      }
    };

    std::vector<Variant> parse_variants(const std::string &text, unsigned default_refinements)
    {
      const std::string allowed = "allowed: model[/fitted][:margin][@refinements] with model closed_form|" +
                                  macro::material_model_names() +
                                  ", margin in [0, 1] (adaptive only), 0 <= refinements <= 8";
      std::vector<Variant> v;
      std::stringstream    in(text);
      std::string          item;
      while (std::getline(in, item, ','))
        {
          item.erase(0, item.find_first_not_of(" \t"));
          item.erase(item.find_last_not_of(" \t") + 1);
          Variant     x;
          std::string rest = x.text = item;
          auto        bad           = [&] { return InputError("compare/variants", "'" + item + "'", allowed); };
          long        ref           = default_refinements;
          const auto  at            = rest.find('@');
          if (at != std::string::npos)
            {
              if (!parse_integer(rest.substr(at + 1), ref) || ref < 0 || ref > 8)
                throw bad();
              rest.erase(at);
            }
          if (const auto colon = rest.find(':'); colon != std::string::npos)
            {
              if (!parse_decimal(rest.substr(colon + 1), x.margin) || !(x.margin >= 0 && x.margin <= 1))
                throw bad();
              rest.erase(colon);
            }
          if (const auto slash = rest.find('/'); slash != std::string::npos)
            {
              if (rest.substr(slash + 1) != "fitted")
                throw bad();
              x.fitted = true;
              rest.erase(slash);
            }
          x.model       = rest;
          x.refinements = unsigned(ref);
          if ((!x.closed_form() && macro::model_id(x.model) < 0) || (std::isfinite(x.margin) && x.model != "adaptive"))
            throw bad();
          if (x.closed_form() && at != std::string::npos) // no mesh: '@R' would be silently ignored
            throw InputError("compare/variants", "'" + item + "'",
                             "the closed form has no mesh to refine; allowed: closed_form or closed_form/fitted "
                             "without @refinements");
          for (const auto &y : v)
            if (y.text == x.text)
              throw InputError("compare/variants", "'" + item + "' twice", "allowed: each variant once");
          v.push_back(x);
        }
      if (v.empty())
        throw InputError("compare/variants", "''", "allowed: at least one variant");
      return v;
    }

    /// The Mohr–Coulomb constants of a surrogate.prm (section material, explicit).
    macro::MohrCoulombMaterial read_fitted_constants(const std::string &path, macro::MohrCoulombMaterial m)
    {
      if (path.empty())
        throw InputError("compare/fitted_surrogate", "''",
                         "allowed: a surrogate.prm written by mhbs calibrate (needed by the /fitted variants)");
      ParameterSet f;
      declare_wellbore(f);
      try
        {
          f.parse_file(path);
        }
      catch (const InputError &e) // a missing or malformed file: one line naming the parameter and the file
        {
          throw InputError("compare/fitted_surrogate: " + std::string(e.what()) +
                           " (a relative name is relative to the .prm file that sets it)");
        }
      if (f.string("material/parameters") != "explicit")
        throw InputError("compare/fitted_surrogate", path,
                         "allowed: a file that sets material/parameters = explicit (as mhbs calibrate writes)");
      m.E       = f.real("material/E");
      m.c       = f.real("material/c");
      m.phi_deg = f.real("material/phi");
      m.nu      = f.real("material/poisson_ratio");
      m.psi_deg = f.real("material/dilatancy_angle");
      return m;
    }

    /// The reference, from the variants alone (before any run, so that a failure
    /// cannot change it): compare/reference, else the full-DEM variant with the most
    /// refinements (the costliest; the first of equals), else -1: each run's closed form.
    long choose_reference(const std::string &named, const std::vector<Variant> &v)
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

    using Profile = std::vector<std::array<double, 3>>; // (r, σr', σθ') along θ = 0

    /// Piecewise-linear value of column k of `p` (sorted by r) at r, clamped at the ends.
    double interpolate(const Profile &p, double r, int k)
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
    double profile_error(Profile p, const Profile &ref, double sr0, double st0)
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

    /// A variant's outcome in the terms of the table.
    struct Outcome
    {
      macro::WellboreResult run; ///< empty for the closed form
      double                wall_time = 0, closure = 0, plastic_radius = 0;
      Profile               profile;
      bool                  has_closed_form = false; ///< run.reference is valid
      std::string           failure;                 ///< the run's one-line error (no equilibrium, ...); empty: it ran
    };

    /// After the runs: with a variant as the reference, whether it ran; with
    /// each run's closed form, whether every mesh run that ran has one (else
    /// the costliest of them is the reference, as the warnings say). Returns ""
    /// or the one line why no errors can be measured.
    std::string settle_reference(const std::vector<Variant> &v, const std::vector<Outcome> &out, long &reference,
                                 bool &analytic)
    {
      if (reference >= 0)
        return out[reference].failure.empty()
                   ? ""
                   : InputError("compare/reference", "'" + v[reference].text + "'",
                                "the reference failed (" + out[reference].failure +
                                    "), so no errors were measured; allowed: a reference that runs")
                         .what();
      bool        ran = false;
      std::string first_failure;
      analytic = true;
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!v[i].closed_form() && out[i].failure.empty())
          ran = true, analytic = analytic && out[i].has_closed_form;
        else if (!v[i].closed_form() && first_failure.empty())
          first_failure = v[i].text + ": " + out[i].failure;
      if (!ran && !first_failure.empty())
        {
          analytic = false;
          return "compare/variants: every variant on the mesh failed (" + first_failure +
                 "), so nothing was measured; allowed: variants that run";
        }
      if (!analytic)
        for (std::size_t i = 0; i < v.size(); ++i)
          if (!v[i].closed_form() && out[i].failure.empty() &&
              (reference < 0 || out[i].wall_time > out[reference].wall_time))
            reference = long(i);
      return "";
    }
  } // namespace

  nlohmann::json run_compare(const ParameterSet &prm, RunContext &ctx)
  {
    nlohmann::json                  material;
    const macro::WellboreParameters base = read_wellbore(prm, &material);
    const auto                      variants =
        parse_variants(prm.string("compare/variants"), unsigned(prm.integer("mesh/global_refinements")));
    const double sH = base.sigma_H - base.pore_pressure, sh = base.sigma_h - base.pore_pressure;
    const double pw = base.mud_pressure - base.pore_pressure;

    long reference = choose_reference(prm.string("compare/reference"), variants);

    // Every variant's parameters, checked before any run: a bad variant fails at once.
    std::optional<macro::MohrCoulombMaterial> fitted;
    std::vector<macro::WellboreParameters>    params;
    for (const auto &v : variants)
      {
        macro::WellboreParameters p = base;
        if (v.fitted && !fitted)
          fitted = read_fitted_constants(prm.file_name("compare/fitted_surrogate"), base.material.constants);
        if (v.fitted)
          p.material.constants = *fitted;
        p.material.model     = v.closed_form() ? "mohr_coulomb" : v.model;
        p.global_refinements = v.refinements;
        if (std::isfinite(v.margin))
          p.material.switch_margin = v.margin;
        if (v.model == "dem_rve" || v.model == "adaptive") // section rve, whatever material/model says
          read_rve_parameters(prm, p.material);
        if (p.material.model == "mohr_coulomb" || p.material.model == "adaptive")
          check_in_situ_state(p, v.fitted || prm.string("material/parameters") == "explicit");
        if (v.closed_form() && !macro::wellbore_closed_form(p.material, p.inner_radius, sH, sh, pw))
          throw InputError("compare/variants", "'" + v.text + "'",
                           "no closed form describes this problem (perfectly plastic Mohr-Coulomb with sigma_H = "
                           "sigma_h, or elastic); allowed: variants that run the mesh");
        p.vtu_interval        = 0;
        p.checkpoint_interval = 0;
        p.verbose             = false;
        p.output_directory    = ctx.output->file(v.directory());
        params.push_back(p);
      }

    std::vector<Outcome>     out(variants.size());
    std::vector<std::string> warnings;
    for (std::size_t i = 0; i < variants.size(); ++i)
      {
        if (variants[i].closed_form())
          continue;
        if (ctx.mpi_rank == 0)
          std::filesystem::create_directories(params[i].output_directory);
        MPI_Barrier(MPI_COMM_WORLD);
        if (ctx.mpi_rank == 0)
          std::cerr << "compare: variant " << i + 1 << "/" << variants.size() << " " << variants[i].text << " ..."
                    << std::flush;
        Outcome   &o     = out[i];
        const auto start = std::chrono::steady_clock::now();
        try
          {
            o.run = macro::run_wellbore(params[i]);
          }
        catch (const InputError &e) // collective: every rank has the same error
          {
            if (const int s = interrupt_signal()) // a signal during the RVEs' preparation: not a result
              {
                if (ctx.mpi_rank == 0)
                  std::cerr << std::endl;
                throw Interrupted(s);
              }
            // A variant that finds no equilibrium is a result of the comparison
            // (the model cannot carry the load), not a reason to lose the others.
            o.failure   = e.what();
            o.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            o.closure = o.plastic_radius = nan;
            warnings.push_back(variants[i].text + ": failed: " + o.failure);
            if (ctx.mpi_rank == 0)
              std::cerr << " failed after " << std::setprecision(3) << o.wall_time << " s\n";
            continue;
          }
        catch (...) // an interruption: its own line, not glued to the progress line
          {
            if (ctx.mpi_rank == 0)
              std::cerr << std::endl;
            throw;
          }
        for (const auto &w : validity_warnings(params[i], o.run))
          warnings.push_back(variants[i].text + ": " + w);
        o.wall_time       = o.run.wall_time_s;
        o.closure         = o.run.steps.back().wall_closure;
        o.plastic_radius  = o.run.plastic_radius;
        o.profile         = o.run.profile;
        o.has_closed_form = o.run.reference.available;
        if (ctx.mpi_rank == 0)
          std::cerr << " " << std::setprecision(3) << o.wall_time << " s\n";
      }

    bool              analytic          = false; // errors from each run's own closed form (mesh convergence)
    const std::string reference_failure = settle_reference(variants, out, reference, analytic);

    // Closed-form variants, at the reference's radii (or the wall-graded radii of the first run).
    for (std::size_t i = 0; i < variants.size(); ++i)
      if (variants[i].closed_form())
        {
          const auto start  = std::chrono::steady_clock::now();
          const auto closed = *macro::wellbore_closed_form(params[i].material, base.inner_radius, sH, sh, pw);
          Outcome   &o      = out[i];
          o.closure         = -closed.at(base.inner_radius, 0.25 * M_PI).u_r;
          o.plastic_radius  = closed.plastic_radius;
          Profile radii     = reference >= 0 ? out[reference].profile : Profile{};
          for (const auto &x : out)
            if (radii.empty() && !x.profile.empty())
              radii = x.profile;
          for (const auto &q : radii)
            {
              const auto s = closed.at(q[0], 0.0);
              o.profile.push_back({{q[0], s.sigma_r, s.sigma_theta}});
            }
          o.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        }
    double slowest = 0;
    for (const auto &o : out)
      slowest = std::max(slowest, o.wall_time);
    const double   ref_time = reference >= 0 && reference_failure.empty() ? out[reference].wall_time : slowest;
    nlohmann::json table    = nlohmann::json::array();
    for (std::size_t i = 0; i < variants.size(); ++i)
      {
        const Outcome &o = out[i];
        const auto    &r = o.run;
        nlohmann::json e = {{"variant", variants[i].text},
                            {"model", variants[i].model},
                            {"constants", variants[i].fitted ? "fitted" : "material"},
                            {"global_refinements",
                             variants[i].closed_form() ? nlohmann::json() : nlohmann::json(variants[i].refinements)},
                            {"dofs", r.n_dofs},
                            {"gauss_points", r.n_gauss_points},
                            {"wall_time_s", o.wall_time},
                            {"speedup", variants[i].closed_form()
                                            ? nlohmann::json() // no mesh, no solve: not a speedup
                                            : nlohmann::json(ref_time / std::max(o.wall_time, 1e-9))},
                            {"newton_iterations", r.total_newton_iterations},
                            {"cutbacks", r.cutbacks},
                            {"dem_points", r.dem_points},
                            {"model_switches", r.switches},
                            {"model_switches_ahead", r.switches_ahead},
                            {"recomputed_steps", r.recomputed_steps},
                            {"contact_updates", r.contact_updates},
                            {"wall_displacement", o.closure},
                            {"plastic_radius", o.plastic_radius}};
        if (std::isfinite(variants[i].margin))
          e["switch_margin"] = variants[i].margin;
        e["status"] = o.failure.empty() ? "ok" : "failed: " + o.failure;
        if (!o.failure.empty() || !reference_failure.empty())
          {
            for (const char *k : {"error_wall_displacement", "error_plastic_radius", "error_stress_l2"})
              e[k] = nullptr;
            if (!o.failure.empty())
              for (const char *k : {"wall_displacement", "plastic_radius", "speedup"})
                e[k] = nullptr;
            table.push_back(e);
            continue;
          }
        if (analytic)
          {
            const bool cf                = variants[i].closed_form();
            e["error_wall_displacement"] = cf ? 0.0 : r.reference.error_wall_displacement;
            e["error_plastic_radius"]    = cf ? 0.0 : r.reference.error_plastic_radius;
            e["error_stress_l2"]         = cf ? 0.0 : r.reference.error_stress_l2;
          }
        else
          {
            const Outcome &ref           = out[reference];
            e["error_wall_displacement"] = relative(o.closure, ref.closure);
            e["error_plastic_radius"]    = relative(o.plastic_radius, ref.plastic_radius);
            const double l2              = profile_error(o.profile, ref.profile, sH, sh);
            e["error_stress_l2"]         = std::isfinite(l2) ? nlohmann::json(l2) : nlohmann::json();
          }
        table.push_back(e);
      }
    const std::string reference_name =
        analytic ? "the closed form of each run"
                 : (reference >= 0 ? "variant " + variants[reference].text : std::string("nothing")) +
                       (reference_failure.empty() ? "" : " (failed: no errors)");

    if (ctx.mpi_rank == 0)
      {
        auto number = [](const nlohmann::json &x) {
          std::ostringstream s;
          if (x.is_null())
            s << "-";
          else
            s << std::setprecision(6) << x.get<double>();
          return s.str();
        };
        const char   *columns[] = {"wall_time_s",
                                   "speedup",
                                   "newton_iterations",
                                   "dem_points",
                                   "model_switches",
                                   "model_switches_ahead",
                                   "recomputed_steps",
                                   "contact_updates",
                                   "wall_displacement",
                                   "plastic_radius",
                                   "error_wall_displacement",
                                   "error_plastic_radius",
                                   "error_stress_l2"};
        std::ofstream csv(ctx.output->file("comparison.csv"));
        csv << "# wellbore variants: cost and error against " << reference_name
            << "; errors relative; error_stress_l2: radial and hoop stress on theta = 0 over the reference's "
               "change from in situ\n"
            << "variant,model,constants,global_refinements,dofs,gauss_points,wall_time[s],speedup[-],"
               "newton_iterations[-],dem_points[-],model_switches[-],model_switches_ahead[-],recomputed_steps[-],"
               "contact_updates[-],wall_displacement[m],plastic_radius[m],"
               "error_wall_displacement[-],error_plastic_radius[-],error_stress_l2[-],status\n";
        for (const auto &e : table)
          {
            csv << e["variant"].get<std::string>() << ',' << e["model"].get<std::string>() << ','
                << e["constants"].get<std::string>() << ','
                << (e["global_refinements"].is_null() ? std::string("-")
                                                      : std::to_string(e["global_refinements"].get<unsigned>()))
                << ',' << e["dofs"] << ',' << e["gauss_points"];
            for (const char *c : columns)
              csv << ',' << number(e[c]);
            std::string status = e["status"].get<std::string>();
            std::replace(status.begin(), status.end(), ',', ';'); // one CSV field
            csv << ',' << status << '\n';
          }
        std::ofstream prof(ctx.output->file("profiles.csv"));
        prof << "# radial profiles along theta = 0 at the final load step; effective, compression positive\n"
             << "variant,r[m],sigma_r[Pa],sigma_theta[Pa]\n"
             << std::setprecision(10);
        for (std::size_t i = 0; i < variants.size(); ++i)
          for (const auto &q : out[i].profile)
            prof << variants[i].text << ',' << q[0] << ',' << q[1] << ',' << q[2] << '\n';

        // The same table as Markdown (README-ready) and on stdout.
        std::ostringstream md;
        md << "| variant | Gauss points | time [s] | speedup | Newton | DEM points | contact updates | closure [mm] | "
              "R_p [m] | err closure | err R_p | err sigma L2 |\n"
           << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        auto sci = [](const nlohmann::json &x) {
          std::ostringstream s;
          if (x.is_null())
            s << "-";
          else
            s << std::scientific << std::setprecision(2) << x.get<double>();
          return s.str();
        };
        for (const auto &e : table)
          {
            std::ostringstream row;
            if (e["status"] != "ok")
              {
                row << "| " << e["variant"].get<std::string>() << " | " << e["gauss_points"].get<long>() << " | "
                    << std::fixed << std::setprecision(2) << e["wall_time_s"].get<double>() << " | "
                    << e["status"].get<std::string>().substr(0, 160) << " ||||||||\n";
                md << row.str();
                continue;
              }
            row << std::fixed << "| " << e["variant"].get<std::string>() << " | " << e["gauss_points"].get<long>()
                << " | " << std::setprecision(2) << e["wall_time_s"].get<double>() << " | " << std::setprecision(1)
                << (e["speedup"].is_null() ? std::string("-") : number(e["speedup"])) << " | "
                << e["newton_iterations"].get<long>() << " | " << e["dem_points"].get<long>() << " | "
                << std::scientific << std::setprecision(2) << double(e["contact_updates"].get<unsigned long>()) << " | "
                << std::fixed << std::setprecision(4) << 1e3 * e["wall_displacement"].get<double>() << " | "
                << std::setprecision(3) << e["plastic_radius"].get<double>() << " | "
                << sci(e["error_wall_displacement"]) << " | " << sci(e["error_plastic_radius"]) << " | "
                << sci(e["error_stress_l2"]) << " |\n";
            md << row.str();
          }
        std::ofstream(ctx.output->file("comparison.md")) << md.str();
        if (!ctx.json)
          {
            std::cout << "\nWellbore drawdown " << base.sigma_H / 1e6 << "/" << base.sigma_h / 1e6
                      << " MPa far field -> " << base.mud_pressure / 1e6 << " MPa mud, sigma_w "
                      << base.pore_pressure / 1e6 << " MPa; reference: " << reference_name << "\n\n"
                      << md.str() << "\n";
          }
      }
    print_warnings(warnings, ctx);
    if (!reference_failure.empty())
      ctx.error_after_commit = reference_failure;
    return {
        {"variants", table},
        {"warnings", warnings},
        {"reference", analytic         ? "closed_form"
                      : reference >= 0 ? variants[reference].text
                                       : ""},
        {"reference_status", reference_failure.empty() ? "ok" : "failed: " + reference_failure},
        {"material", material},
        {"files", {"comparison.csv", "comparison.md", "profiles.csv", "<variant>/"}},
        {"units",
         {{"wall_time_s", "s"}, {"wall_displacement", "m, inward"}, {"plastic_radius", "m"}, {"errors", "relative"}}}};
  }
} // namespace mhbs::app
