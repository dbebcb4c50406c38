// `mhbs compare`: the same wellbore drawdown with several material-model variants,
// each run timed and measured against the reference (the closed form where one
// exists, else the most expensive variant): a speed-versus-error table.
// Variants are "<model>@<refinements>", e.g. "mohr_coulomb@2"; DEM-RVE and
// adaptive variants plug in here as further model names.
#include "apps/command_compare.h"

#include "apps/command_wellbore.h"
#include "micro/input_error.h"
#include "micro/input_text.h"

#include <deal.II/base/mpi.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace mhbs::app
{
  void declare_compare(ParameterSet &prm)
  {
    declare_wellbore(prm);
    prm.declare_string("compare/variants", "mohr_coulomb@2, mohr_coulomb@3, mohr_coulomb@4, mohr_coulomb@5",
                       "comma-separated variants model@global_refinements; models: elastic|mohr_coulomb");
  }

  namespace
  {
    struct Variant
    {
      std::string model;
      unsigned    refinements;
      std::string name() const { return model + "@" + std::to_string(refinements); }
    };

    std::vector<Variant> parse_variants(const std::string &text)
    {
      std::vector<Variant> v;
      std::stringstream    in(text);
      std::string          item;
      while (std::getline(in, item, ','))
        {
          item.erase(0, item.find_first_not_of(" \t"));
          item.erase(item.find_last_not_of(" \t") + 1);
          const auto at    = item.find('@');
          const auto model = item.substr(0, at);
          long       ref   = -1;
          if (at == std::string::npos || !parse_integer(item.substr(at + 1), ref))
            ref = -1;
          if ((model != "elastic" && model != "mohr_coulomb") || ref < 0 || ref > 8)
            throw InputError("compare/variants", "'" + item + "'",
                             "allowed: model@refinements with model elastic|mohr_coulomb and 0 <= refinements <= 8");
          v.push_back({model, unsigned(ref)});
        }
      if (v.empty())
        throw InputError("compare/variants", "''", "allowed: at least one variant");
      return v;
    }

    double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }
  } // namespace

  nlohmann::json run_compare(const ParameterSet &prm, RunContext &ctx)
  {
    nlohmann::json                  material;
    const macro::WellboreParameters base     = read_wellbore(prm, &material);
    const auto                      variants = parse_variants(prm.string("compare/variants"));

    for (const auto &v : variants) // before any run: a bad in-situ state fails at once
      if (v.model == "mohr_coulomb")
        {
          macro::WellboreParameters p = base;
          p.material.model            = v.model;
          check_in_situ_state(p, prm.string("material/parameters") == "explicit");
        }
    std::vector<macro::WellboreResult> results;
    std::vector<std::string>           warnings;
    for (std::size_t i = 0; i < variants.size(); ++i)
      {
        macro::WellboreParameters p = base;
        p.material.model            = variants[i].model;
        p.global_refinements        = variants[i].refinements;
        p.vtu_interval              = 0;
        p.verbose                   = false;
        p.output_directory          = ctx.output->file(variants[i].name());
        if (ctx.mpi_rank == 0)
          std::filesystem::create_directories(p.output_directory);
        MPI_Barrier(MPI_COMM_WORLD);
        if (ctx.mpi_rank == 0)
          std::cerr << "compare: variant " << i + 1 << "/" << variants.size() << " " << variants[i].name() << " ..."
                    << std::flush;
        results.push_back(macro::run_wellbore(p));
        for (const auto &w : validity_warnings(p, results.back()))
          warnings.push_back(variants[i].name() + ": " + w);
        if (ctx.mpi_rank == 0)
          std::cerr << " " << std::setprecision(3) << results.back().wall_time_s << " s\n";
      }

    // Reference: the closed form if every variant has it, else the costliest run.
    std::size_t costliest = 0;
    for (std::size_t i = 0; i < results.size(); ++i)
      if (results[i].wall_time_s > results[costliest].wall_time_s)
        costliest = i;
    bool analytic = true;
    for (const auto &r : results)
      analytic = analytic && r.reference.available;
    const auto &ref_run = results[costliest];

    nlohmann::json table = nlohmann::json::array();
    for (std::size_t i = 0; i < results.size(); ++i)
      {
        const auto    &r = results[i];
        nlohmann::json e = {{"variant", variants[i].name()},
                            {"model", variants[i].model},
                            {"global_refinements", variants[i].refinements},
                            {"dofs", r.n_dofs},
                            {"wall_time_s", r.wall_time_s},
                            {"speedup", ref_run.wall_time_s / r.wall_time_s},
                            {"newton_iterations", r.total_newton_iterations},
                            {"dem_points", r.dem_points},
                            {"contact_updates", r.contact_updates},
                            {"wall_displacement", r.steps.back().wall_closure},
                            {"plastic_radius", r.plastic_radius}};
        if (analytic)
          {
            e["error_wall_displacement"] = r.reference.error_wall_displacement;
            e["error_plastic_radius"]    = r.reference.error_plastic_radius;
            e["error_stress_l2"]         = r.reference.error_stress_l2;
          }
        else
          {
            e["error_wall_displacement"] = relative(r.steps.back().wall_closure, ref_run.steps.back().wall_closure);
            e["error_plastic_radius"]    = relative(r.plastic_radius, ref_run.plastic_radius);
            e["error_stress_l2"]         = nullptr; // needs a common mesh; not measured
          }
        table.push_back(e);
      }

    if (ctx.mpi_rank == 0)
      {
        std::ofstream csv(ctx.output->file("comparison.csv"));
        csv << "# wellbore variants: cost and error against "
            << (analytic ? "the closed-form solution" : "the costliest variant") << "\n"
            << "variant,dofs,wall_time[s],speedup[-],newton_iterations[-],dem_points[-],"
               "wall_displacement[m],plastic_radius[m],error_wall_displacement[-],error_plastic_radius[-],"
               "error_stress_l2[-]\n";
        for (const auto &e : table)
          csv << e["variant"].get<std::string>() << ',' << e["dofs"] << ',' << e["wall_time_s"] << ',' << e["speedup"]
              << ',' << e["newton_iterations"] << ',' << e["dem_points"] << ',' << e["wall_displacement"] << ','
              << e["plastic_radius"] << ',' << e["error_wall_displacement"] << ',' << e["error_plastic_radius"] << ','
              << e["error_stress_l2"] << '\n';
        if (!ctx.json)
          {
            std::cout << "\nWellbore drawdown " << base.sigma_H / 1e6 << "/" << base.sigma_h / 1e6
                      << " MPa far field -> " << base.mud_pressure / 1e6 << " MPa mud, sigma_w "
                      << base.pore_pressure / 1e6 << " MPa; E " << material["E"].get<double>() / 1e6 << " MPa, c "
                      << material["c"].get<double>() / 1e6 << " MPa, phi " << material["phi"].get<double>()
                      << " deg\nreference: "
                      << (analytic ? "closed form (Salencon cavity / Kirsch)" : "costliest variant") << "\n\n";
            std::cout << std::left << std::setw(18) << "variant" << std::right << std::setw(8) << "dofs"
                      << std::setw(10) << "time[s]" << std::setw(9) << "speedup" << std::setw(8) << "Newton"
                      << std::setw(6) << "DEM" << std::setw(13) << "u_wall[mm]" << std::setw(10) << "Rp[m]"
                      << std::setw(11) << "err_u" << std::setw(11) << "err_Rp" << std::setw(11) << "err_s_L2"
                      << "\n";
            for (const auto &e : table)
              {
                std::cout << std::left << std::setw(18) << e["variant"].get<std::string>() << std::right << std::setw(8)
                          << e["dofs"].get<long>() << std::fixed << std::setprecision(2) << std::setw(10)
                          << e["wall_time_s"].get<double>() << std::setw(9) << e["speedup"].get<double>()
                          << std::setw(8) << e["newton_iterations"].get<long>() << std::setw(6)
                          << e["dem_points"].get<long>() << std::setprecision(4) << std::setw(13)
                          << 1e3 * e["wall_displacement"].get<double>() << std::setw(10)
                          << e["plastic_radius"].get<double>() << std::scientific << std::setprecision(2)
                          << std::setw(11) << e["error_wall_displacement"].get<double>() << std::setw(11)
                          << e["error_plastic_radius"].get<double>();
                if (e["error_stress_l2"].is_null())
                  std::cout << std::setw(11) << "-";
                else
                  std::cout << std::setw(11) << e["error_stress_l2"].get<double>();
                std::cout << std::defaultfloat << "\n";
              }
            std::cout << "\n";
          }
      }
    print_warnings(warnings, ctx);
    return {{"variants", table},
            {"warnings", warnings},
            {"reference", analytic ? "closed_form" : variants[costliest].name()},
            {"material", material},
            {"units", {{"wall_time_s", "s"}, {"wall_displacement", "m, inward"}, {"errors", "relative"}}}};
  }
} // namespace mhbs::app
