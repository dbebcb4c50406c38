// `mhbs wellbore`: the plane-strain wellbore with the Mohr–Coulomb surrogate (or a
// linear elastic rock), verified against the closed forms where they apply.
#include "apps/command_wellbore.h"

#include "apps/one_line.h"
#include "fit/state_parameters.h"
#include "macro/analytic_solutions.h"
#include "macro/material_parameters.h"
#include "macro/mohr_coulomb.h"
#include "micro/input_error.h"

#include <algorithm>
#include <cmath>
#include <iostream>

namespace mhbs::app
{
  void declare_wellbore(ParameterSet &prm)
  {
    fit::declare_state_parameters(prm, false);
    fit::declare_law_constants(prm);
    macro::declare_material_parameters(prm, macro::ParameterPart::formation);
    prm.declare_real("geometry/inner_radius", 0.1, "m", RealRange::positive(), "wellbore radius a");
    prm.declare_real("geometry/outer_radius_ratio", 20.0, "-", RealRange::closed(2.0, 1000.0),
                     "outer radius of the model over a");
    prm.declare_integer("mesh/angular_cells", 2, 1, 64, "coarse cells over the quarter circle");
    prm.declare_integer("mesh/global_refinements", 4, 0, 8, "uniform refinements of the coarse mesh");
    prm.declare_integer("mesh/fe_degree", 2, 1, 4, "polynomial degree of the displacement");
    prm.declare_real("in_situ/sigma_H", 15e6, "Pa", RealRange::positive(),
                     "total far-field stress along x (theta = 0)");
    prm.declare_real("in_situ/sigma_h", 15e6, "Pa", RealRange::positive(),
                     "total far-field stress along y (theta = 90 deg)");
    prm.declare_real("loading/mud_pressure", 11e6, "Pa", RealRange::non_negative(),
                     "final total mud pressure; the drawdown starts from the in-situ stress");
    prm.declare_integer("loading/load_steps", 10, 1, 10000,
                        "load steps of the drawdown (closure control: steps up to loading/closure)");
    prm.declare_choice("loading/control", "pressure", "pressure|closure",
                       "pressure: each step prescribes the mud pressure (stops at a limit point); closure: each step "
                       "prescribes the mean wall closure and solves for the mud pressure (passes the limit point)");
    prm.declare_real("loading/closure", 0.0, "m", RealRange::non_negative(),
                     "closure control: the final mean wall closure; the path ends there, or at loading/mud_pressure "
                     "if the formation stands that far");
    prm.declare_choice("loading/outer_boundary", "in_situ", "in_situ|exact",
                       "outer traction: in-situ stress, or the infinite-medium closed form (verification)");
    macro::declare_material_parameters(prm, macro::ParameterPart::model);
    prm.declare_real("solver/newton_tolerance", 1e-9, "-", RealRange::open(0.0, 1.0),
                     "Newton stops when |R| <= tol |F_drawdown|");
    prm.declare_integer("solver/max_newton_iterations", 25, 1, 1000, "per load step");
    prm.declare_integer(
        "solver/anderson_depth", 0, 0, 10,
        "Anderson mixing of the last n Newton corrections (0: off); for DEM points' linear convergence");
    prm.declare_integer("solver/max_cutbacks", 6, 0, 50,
                        "load-step halvings before giving up (closure control: in a row; its step grows back)");
    prm.declare_choice("solver/linear_solver", "direct", "direct|gmres_amg",
                       "direct (Amesos KLU, rank-count independent) or GMRES + AMG (large meshes)");
    prm.declare_integer("solver/threads", 1, 1, 256,
                        "threads of the material-update pass over the Gauss points (results do not depend on it)");
    prm.declare_integer("output/vtu_interval", 1, 0, 100000, "VTU every n-th step (0: last only)");
    prm.declare_string("output/rve_snapshot_steps", "",
                       "load steps after which the Gauss point nearest the wall on theta = 0 writes its RVE "
                       "particles and bonds (rve_wall_<step>_*.vtp; dem_rve only), e.g. 1, 5, 10");
    prm.declare_integer("output/checkpoint_interval", 5, 0, 100000,
                        "HDF5 checkpoint.<rank>.h5 every n-th step and at the end (0: none)");
    prm.declare_string("restart/directory", "",
                       "continue from the newest checkpoint in this earlier output directory (same problem, "
                       "same -np; --resume finds it by itself)");
    prm.declare_integer("loading/stop_after_steps", 0, 0, 100000,
                        "stop after this many load steps of this run, to restart later (0: run to the end)");
  }

  macro::WellboreParameters read_wellbore(const ParameterSet &prm, nlohmann::json *info)
  {
    macro::WellboreParameters p;
    p.inner_radius          = prm.real("geometry/inner_radius");
    p.outer_radius_ratio    = prm.real("geometry/outer_radius_ratio");
    p.angular_cells         = prm.integer("mesh/angular_cells");
    p.global_refinements    = prm.integer("mesh/global_refinements");
    p.fe_degree             = prm.integer("mesh/fe_degree");
    p.sigma_H               = prm.real("in_situ/sigma_H");
    p.sigma_h               = prm.real("in_situ/sigma_h");
    p.pore_pressure         = prm.real("state/sigma_w");
    p.mud_pressure          = prm.real("loading/mud_pressure");
    p.load_steps            = prm.integer("loading/load_steps");
    p.outer_boundary        = prm.string("loading/outer_boundary");
    p.load_control          = prm.string("loading/control");
    p.closure               = prm.real("loading/closure");
    p.newton_tolerance      = prm.real("solver/newton_tolerance");
    p.max_newton_iterations = prm.integer("solver/max_newton_iterations");
    p.max_cutbacks          = prm.integer("solver/max_cutbacks");
    p.anderson_depth        = prm.integer("solver/anderson_depth");
    p.linear_solver         = prm.string("solver/linear_solver");
    p.threads               = prm.integer("solver/threads");
    p.vtu_interval          = prm.integer("output/vtu_interval");
    for (const double s : prm.real_list("output/rve_snapshot_steps", RealRange::closed(1, 100000)))
      {
        if (s != std::floor(s))
          throw InputError("output/rve_snapshot_steps", to_string_exact(s), "allowed: whole load-step numbers >= 1");
        if (s > double(p.load_steps)) // a step that never comes would silently write nothing
          throw InputError("output/rve_snapshot_steps", to_string_exact(s),
                           "allowed: load steps 1 to loading/load_steps = " + std::to_string(p.load_steps));
        p.snapshot_steps.push_back(unsigned(s));
      }
    p.checkpoint_interval = prm.integer("output/checkpoint_interval");
    p.restart_directory   = prm.file_name("restart/directory");
    p.stop_after_steps    = prm.integer("loading/stop_after_steps");

    // Effective in-situ stresses must be compressive: name the keys, not the
    // sigma3' derived from them.
    for (const auto &[key, value] : {std::pair<const char *, double>{"in_situ/sigma_H", p.sigma_H},
                                     std::pair<const char *, double>{"in_situ/sigma_h", p.sigma_h}})
      if (!(value > p.pore_pressure))
        throw InputError(key, to_string_exact(value),
                         "allowed: a total stress above the pore pressure state/sigma_w = " +
                             to_string_exact(p.pore_pressure) + " Pa");

    macro::parse_material_parameters(prm, {p.sigma_H, p.sigma_h, p.pore_pressure}, p.material, info);
    return p;
  }


  std::vector<std::string> validity_warnings(const macro::WellboreParameters &p, macro::WellboreResult &r)
  {
    std::vector<std::string> w;
    const double             a = p.inner_radius, closure = r.steps.back().wall_closure;
    if (p.mud_pressure < p.pore_pressure)
      w.push_back("loading/mud_pressure = " + to_string_exact(p.mud_pressure) +
                  " Pa < state/sigma_w = " + to_string_exact(p.pore_pressure) +
                  " Pa: negative effective wall pressure; the model keeps the pore pressure uniform and "
                  "ignores the flow into the well");
    if (std::abs(closure) > 0.1 * a)
      w.push_back("wall_displacement = " + to_string_exact(closure) + " m is " +
                  to_string_exact(std::round(1000 * closure / a) / 10) + " % of the radius geometry/inner_radius = " +
                  to_string_exact(a) + " m: small-strain theory is not valid above 10 %");
    if (r.reference.available && r.reference.name == "mohr_coulomb_cavity")
      {
        // The cavity solution is for unloading (p_i <= p0) with sigma_z the intermediate
        // stress, or outside the criterion (in-plane strength).
        const double                   p0 = p.sigma_H - p.pore_pressure, p_i = p.mud_pressure - p.pore_pressure;
        const auto                    &k = p.material.constants;
        const macro::MohrCoulombCavity cav(a, p0, p_i, k.E, k.nu, k.c, k.phi_deg, k.psi_deg);
        std::string                    why;
        if (p_i > p0)
          why = "the mud pressure exceeds the in-situ stress (injection)";
        for (const double r_check : {a, cav.plastic_radius()})
          {
            const auto s        = cav.at(r_check);
            const bool in_plane = k.strength == macro::StrengthPlanes::in_plane; // σz outside the criterion
            if (why.empty() && !in_plane && s.sigma_z < std::min(s.sigma_r, s.sigma_theta))
              why = "sigma_z is the minor principal stress at r = " + to_string_exact(r_check) + " m";
          }
        if (!why.empty())
          {
            r.reference.available = false;
            w.push_back("reference: the Mohr-Coulomb cavity closed form does not apply (" + why +
                        "): no reference errors reported");
          }
      }
    return w;
  }

  void print_warnings(const std::vector<std::string> &warnings, const RunContext &ctx)
  {
    if (ctx.mpi_rank == 0)
      for (const auto &w : warnings)
        std::cerr << "mhbs: warning: " << one_line(w) << "\n";
  }

  double dem_update_fraction(const macro::WellboreResult &r)
  {
    return r.material_updates > 0 ? double(r.dem_updates) / double(r.material_updates) : 0.0;
  }

  nlohmann::json intact_bond_fractions(const macro::WellboreResult &r)
  {
    if (!std::isfinite(r.prepared_intact_mean))
      return nullptr;
    return {{"prepared_mean", r.prepared_intact_mean},
            {"prepared_min", r.prepared_intact_min},
            {"final_mean", r.final_intact_mean},
            {"final_min", r.final_intact_min}};
  }

  nlohmann::json limit_point(const macro::WellboreResult &r)
  {
    if (!r.limit_point_passed)
      return nullptr;
    return {
        {"collapse_mud_pressure", r.collapse_mud_pressure}, {"closure", r.collapse_closure}, {"step", r.collapse_step}};
  }

  nlohmann::json wellbore_summary(const macro::WellboreParameters &p, const macro::WellboreResult &r)
  {
    std::vector<unsigned>      its;
    std::vector<unsigned long> dem;
    for (std::size_t i = 1; i < r.steps.size(); ++i)
      its.push_back(r.steps[i].newton_iterations), dem.push_back(r.steps[i].dem_points);
    nlohmann::json j = {
        {"wall_displacement", r.steps.back().wall_closure},
        {"wall_displacement_theta0", r.steps.back().wall_closure_x},
        {"wall_displacement_theta90", r.steps.back().wall_closure_y},
        {"plastic_radius", r.plastic_radius},
        {"plastic_radius_theta90", r.plastic_radius_y},
        {"newton_iterations", r.total_newton_iterations},
        {"newton_iterations_per_step", its},
        {"load_steps", r.steps.size() - 1},
        {"cutbacks", r.cutbacks},
        {"complete", r.complete},
        {"final_load_factor", r.steps.back().lambda},
        {"load_control", p.load_control},
        {"path_end", r.path_end},
        {"limit_point", limit_point(r)},
        {"breakout", {{"width_deg", r.steps.back().breakout_width_deg}, {"depth", r.steps.back().breakout_depth}}},
        {"dem_points", r.dem_points},
        {"dem_points_per_step", dem},
        {"model_switches", r.switches},
        {"model_switches_ahead", r.switches_ahead},
        {"recomputed_steps", r.recomputed_steps},
        {"contact_updates", r.contact_updates},
        {"material_updates", r.material_updates},
        {"dem_updates", r.dem_updates},
        {"dem_update_fraction", dem_update_fraction(r)},
        {"failed_material_updates", r.failed_updates},
        {"inaccurate_material_updates", r.inaccurate_updates},
        {"timings_s", r.timings_s},
        {"material_time_fraction",
         r.wall_time_s > 0 && r.timings_s.count("material update")
             ? (r.timings_s.at("material update") + (r.timings_s.count("commit") ? r.timings_s.at("commit") : 0.0)) /
                   r.wall_time_s
             : 0.0},
        {"contact_updates_per_s", r.wall_time_s > 0 ? r.contact_updates / r.wall_time_s : 0.0},
        {"wall_time_s", r.wall_time_s},
        {"cells", r.n_cells},
        {"dofs", r.n_dofs},
        {"gauss_points", r.n_gauss_points},
        {"model", p.material.model},
        {"files", r.files},
        {"units",
         {{"wall_displacement", "m, inward radial displacement of the wall (closure), mean over the quarter wall"},
          {"plastic_radius", "m, along theta = 0"},
          {"breakout",
           "the arc of failed points next to the wall centred on theta = 90 deg (along sigma_h): full width (deg, "
           "180: the whole wall) and depth r - a (m), at the last step"},
          {"limit_point",
           "the least mud pressure of a closure-controlled path (Pa, total) and the closure there (m), if the "
           "pressure rose after it: the collapse pressure; null: not passed"},
          {"intact_bond_fraction",
           "intact / formed bonds of the DEM points' RVEs, after preparation and at the end"}}}};
    if (std::isfinite(r.prepared_intact_mean))
      j["intact_bond_fraction"] = intact_bond_fractions(r);
    if (r.reference.available)
      j["reference"] = {{"solution", r.reference.name},
                        {"wall_displacement", r.reference.wall_closure_exact},
                        {"plastic_radius", r.reference.plastic_radius_exact},
                        {"error_wall_displacement", r.reference.error_wall_displacement},
                        {"error_plastic_radius", r.reference.error_plastic_radius},
                        {"error_stress_l2", r.reference.error_stress_l2},
                        {"error_displacement_l2", r.reference.error_displacement_l2}};
    return j;
  }

  namespace
  {
    /// Parameters a restart may change: they do not define the problem.
    bool may_change_on_restart(const std::string &path)
    {
      return path.rfind("output/", 0) == 0 || path == "restart/directory" || path == "loading/stop_after_steps" ||
             path == "solver/max_cutbacks" || path == "solver/max_newton_iterations" ||
             path == "solver/linear_solver" || path == "solver/threads";
    }
  } // namespace

  nlohmann::json run_wellbore_command(const ParameterSet &prm, RunContext &ctx)
  {
    nlohmann::json            material;
    macro::WellboreParameters p = read_wellbore(prm, &material);
    for (const auto &[path, value] : prm.values())
      if (!may_change_on_restart(path))
        p.problem_parameters.emplace_back(path, value);
    p.restart_may_change = "output/*, loading/stop_after_steps, solver/max_cutbacks, "
                           "solver/max_newton_iterations, solver/linear_solver, solver/threads";
    if (!ctx.resume_from.empty())
      {
        if (!p.restart_directory.empty())
          throw InputError("restart/directory", p.restart_directory,
                           "--resume finds the checkpoint itself; allowed: one of --resume and restart/directory");
        p.restart_directory = ctx.resume_from;
      }
    p.output_directory  = ctx.output->work_path();
    p.verbose           = true;
    auto       r        = macro::run_wellbore(p);
    const auto warnings = validity_warnings(p, r);
    print_warnings(warnings, ctx);
    nlohmann::json j     = wellbore_summary(p, r);
    j["warnings"]        = warnings;
    j["material"]        = material;
    j["mpi_ranks"]       = ctx.mpi_size;
    j["initial_tangent"] = r.initial_tangent;
    return j;
  }
} // namespace mhbs::app
