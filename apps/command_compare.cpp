// `mhbs compare`: the same wellbore drawdown with several material-model variants,
// each run timed and measured against a reference: the speed-versus-error table.
// The variants, the runs, the reference and the errors are macro::Comparison's
// (macro/comparison.h); this command reads the parameters, prints the progress,
// writes the tables and the summary.
//
// A variant is  model[/fitted][:margin][@refinements]
//   /fitted      the Mohr–Coulomb constants of compare/fitted_surrogate (a
//                surrogate.prm of `mhbs calibrate`) instead of section material
//   :margin      adaptive only: adaptive/switch_margin of this variant
//   @R           mesh/global_refinements of this variant
// A failed reference is never replaced: the table of what ran is kept and the
// command exits with code 2.
#include "apps/command_compare.h"

#include "apps/command_wellbore.h"
#include "macro/comparison.h"
#include "macro/material_parameters.h"
#include "micro/input_error.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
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
      m.E        = f.real("material/E");
      m.c        = f.real("material/c");
      m.phi_deg  = f.real("material/phi");
      m.nu       = f.real("material/poisson_ratio");
      m.psi_deg  = f.real("material/dilatancy_angle");
      m.strength = f.string("material/strength") == "in_plane" ? macro::StrengthPlanes::in_plane
                                                               : macro::StrengthPlanes::three_dimensional;
      return m;
    }

    /// The parts of a variant's parameters that come from sections this command
    /// reads (compare/fitted_surrogate, the variant model's own sections and
    /// checks), and where its files go.
    macro::ComparisonHooks parameter_hooks(const ParameterSet &prm, const macro::WellboreParameters &base,
                                           const RunContext &ctx)
    {
      macro::ComparisonHooks h;
      h.fitted_constants = [&prm, &base] {
        return read_fitted_constants(prm.file_name("compare/fitted_surrogate"), base.material.constants);
      };
      h.complete_parameters = [&prm](const macro::ComparisonVariant &v, macro::WellboreParameters &p) {
        // The variant model's sections (e.g. rve), whatever material/model says.
        const bool explicit_constants = v.fitted || prm.string("material/parameters") == "explicit";
        macro::parse_model_parameters({prm, {p.sigma_H, p.sigma_h, p.pore_pressure}, explicit_constants}, p.material);
      };
      h.output_file       = [&ctx](const std::string &name) { return ctx.output->file(name); };
      h.validity_warnings = validity_warnings;
      return h;
    }

    /// One progress line per mesh run on stderr (rank 0):
    /// "compare: variant i/n name ... t s" (or "failed after t s").
    void add_progress_lines(macro::ComparisonHooks &h, const std::vector<macro::ComparisonVariant> &variants,
                            const RunContext &ctx)
    {
      if (ctx.mpi_rank != 0)
        return;
      h.run_started = [&variants](std::size_t i) {
        std::cerr << "compare: variant " << i + 1 << "/" << variants.size() << " " << variants[i].text << " ..."
                  << std::flush;
      };
      h.run_finished = [](std::size_t, const macro::ComparisonOutcome &o) {
        std::cerr << (o.failure.empty() ? " " : " failed after ") << std::setprecision(3) << o.wall_time << " s\n";
      };
      // An interruption: its own line, not glued to the progress line.
      h.run_aborted = [](std::size_t) { std::cerr << std::endl; };
    }

    nlohmann::json number_or_null(const std::optional<double> &x) { return x ? nlohmann::json(*x) : nlohmann::json(); }

    /// A row of the table as the summary and the tables below read it.
    nlohmann::json row_json(const macro::ComparisonRow &row)
    {
      const macro::ComparisonVariant &v = *row.variant;
      const macro::WellboreResult    &r = *row.run;
      nlohmann::json                  e = {{"variant", v.text},
                                           {"model", v.model},
                                           {"constants", v.fitted ? "fitted" : "material"},
                                           {"global_refinements", v.closed_form() ? nlohmann::json() : nlohmann::json(v.refinements)},
                                           {"dofs", r.n_dofs},
                                           {"gauss_points", r.n_gauss_points},
                                           {"wall_time_s", row.wall_time},
                                           {"speedup", number_or_null(row.speedup)},
                                           {"newton_iterations", r.total_newton_iterations},
                                           {"cutbacks", r.cutbacks},
                                           {"dem_points", r.dem_points},
                                           {"model_switches", r.switches},
                                           {"model_switches_ahead", r.switches_ahead},
                                           {"recomputed_steps", r.recomputed_steps},
                                           {"contact_updates", r.contact_updates},
                                           {"dem_update_fraction", dem_update_fraction(r)},
                                           {"wall_displacement", number_or_null(row.wall_displacement)},
                                           {"plastic_radius", number_or_null(row.plastic_radius)},
                                           {"error_wall_displacement", number_or_null(row.error_wall_displacement)},
                                           {"error_plastic_radius", number_or_null(row.error_plastic_radius)},
                                           {"error_stress_l2", number_or_null(row.error_stress_l2)},
                                           {"status", row.status}};
      if (std::isfinite(v.margin))
        e["switch_margin"] = v.margin;
      if (std::isfinite(r.prepared_intact_mean)) // DEM points' RVEs: after preparation and at the end
        e["intact_bond_fraction"] = intact_bond_fractions(r);
      return e;
    }

    /// A number with 6 digits, "-" for null.
    std::string number(const nlohmann::json &x)
    {
      std::ostringstream s;
      if (x.is_null())
        s << "-";
      else
        s << std::setprecision(6) << x.get<double>();
      return s.str();
    }

    /// A number in scientific notation with 2 decimals, "-" for null.
    std::string sci(const nlohmann::json &x)
    {
      std::ostringstream s;
      if (x.is_null())
        s << "-";
      else
        s << std::scientific << std::setprecision(2) << x.get<double>();
      return s.str();
    }

    void write_comparison_csv(const std::string &path, const nlohmann::json &table, const std::string &reference)
    {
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
      std::ofstream csv(path);
      csv << "# wellbore variants: cost and error against " << reference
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
    }

    void write_profiles_csv(const std::string &path, const macro::Comparison &comparison)
    {
      std::ofstream prof(path);
      prof << "# radial profiles along theta = 0 at the final load step; effective, compression positive\n"
           << "variant,r[m],sigma_r[Pa],sigma_theta[Pa]\n"
           << std::setprecision(10);
      for (std::size_t i = 0; i < comparison.variants().size(); ++i)
        for (const auto &q : comparison.outcomes()[i].profile)
          prof << comparison.variants()[i].text << ',' << q[0] << ',' << q[1] << ',' << q[2] << '\n';
    }

    /// The table as Markdown (README-ready); a failed run: its time and why.
    std::string comparison_markdown(const nlohmann::json &table)
    {
      std::ostringstream md;
      md << "| variant | Gauss points | time [s] | speedup | Newton | DEM points | contact updates | closure [mm] | "
            "R_p [m] | err closure | err R_p | err sigma L2 |\n"
         << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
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
              << e["newton_iterations"].get<long>() << " | " << e["dem_points"].get<long>() << " | " << std::scientific
              << std::setprecision(2) << double(e["contact_updates"].get<unsigned long>()) << " | " << std::fixed
              << std::setprecision(4) << 1e3 * e["wall_displacement"].get<double>() << " | " << std::setprecision(3)
              << e["plastic_radius"].get<double>() << " | " << sci(e["error_wall_displacement"]) << " | "
              << sci(e["error_plastic_radius"]) << " | " << sci(e["error_stress_l2"]) << " |\n";
          md << row.str();
        }
      return md.str();
    }

    /// comparison.csv, profiles.csv, comparison.md and, without --json, the table on stdout (rank 0).
    void write_results(const macro::Comparison &comparison, const nlohmann::json &table,
                       const macro::WellboreParameters &base, const RunContext &ctx)
    {
      if (ctx.mpi_rank != 0)
        return;
      const std::string reference = comparison.reference_description();
      write_comparison_csv(ctx.output->file("comparison.csv"), table, reference);
      write_profiles_csv(ctx.output->file("profiles.csv"), comparison);
      const std::string md = comparison_markdown(table);
      std::ofstream(ctx.output->file("comparison.md")) << md;
      if (!ctx.json)
        std::cout << "\nWellbore drawdown " << base.sigma_H / 1e6 << "/" << base.sigma_h / 1e6 << " MPa far field -> "
                  << base.mud_pressure / 1e6 << " MPa mud, sigma_w " << base.pore_pressure / 1e6
                  << " MPa; reference: " << reference << "\n\n"
                  << md << "\n";
    }
  } // namespace

  nlohmann::json run_compare(const ParameterSet &prm, RunContext &ctx)
  {
    nlohmann::json                  material;
    const macro::WellboreParameters base     = read_wellbore(prm, &material);
    const auto                      variants = macro::parse_comparison_variants(prm.string("compare/variants"),
                                                                                unsigned(prm.integer("mesh/global_refinements")));
    macro::ComparisonHooks          hooks    = parameter_hooks(prm, base, ctx);
    add_progress_lines(hooks, variants, ctx);
    macro::Comparison comparison(base, variants, prm.string("compare/reference"), std::move(hooks));
    comparison.run();

    nlohmann::json table = nlohmann::json::array();
    for (const auto &row : comparison.rows())
      table.push_back(row_json(row));
    write_results(comparison, table, base, ctx);
    print_warnings(comparison.warnings(), ctx);
    const std::string &failure = comparison.reference_failure();
    if (!failure.empty())
      ctx.error_after_commit = failure;
    return {
        {"variants", table},
        {"warnings", comparison.warnings()},
        {"reference", comparison.reference_name()},
        {"reference_status", failure.empty() ? "ok" : "failed: " + failure},
        {"material", material},
        {"files", {"comparison.csv", "comparison.md", "profiles.csv", "<variant>/"}},
        {"units",
         {{"wall_time_s", "s"}, {"wall_displacement", "m, inward"}, {"plastic_radius", "m"}, {"errors", "relative"}}}};
  }
} // namespace mhbs::app
