// Files for the user: VTU/PVD (ParaView) of every written step, and the CSV
// tables of the wall closure and the final radial profiles.
#include "macro/wellbore/problem.h"

#include <deal.II/numerics/data_out.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>

namespace mhbs::macro::wellbore
{
  namespace
  {
    /// What the maps show of one cell: its finest model in use, its earliest
    /// switch (−1: none), and the means over its points with a microstructure
    /// (NaN: none).
    struct CellModels
    {
      int    model = -1, first_switch = -1, micro_points = 0;
      double intact = 0, coordination = 0, prepared = 0;
    };

    template <class Points>
    CellModels cell_models(const Points &gps)
    {
      CellModels c;
      for (const auto &gp : gps)
        {
          c.model = std::max(c.model, model_id(gp->model->active_model()));
          if (const int s = gp->model->switch_step(); s > 0)
            c.first_switch = c.first_switch < 0 ? s : std::min(c.first_switch, s);
          const MaterialDiagnostics d = gp->model->diagnostics();
          if (std::isfinite(d.intact_bond_fraction))
            c.intact += d.intact_bond_fraction, c.coordination += d.coordination_number,
                c.prepared += d.prepared_intact_bond_fraction, ++c.micro_points;
        }
      if (c.micro_points > 0)
        c.intact /= c.micro_points, c.coordination /= c.micro_points, c.prepared /= c.micro_points;
      else
        c.intact = c.coordination = c.prepared = std::numeric_limits<double>::quiet_NaN();
      return c;
    }
  } // namespace

  void WellboreProblem::write_vtu(unsigned step, double lambda, WellboreResult &res)
  {
    if (prm.output_directory.empty())
      return;
    TrilinosWrappers::MPI::Vector u_ghost(locally_owned, locally_relevant, comm);
    u_ghost = u_owned;
    // Cell averages of the Gauss-point fields (compression-positive stress).
    const unsigned     n = triangulation.n_active_cells();
    Vector<float>      sxx(n), syy(n), sxy(n), szz(n), eps_p(n), plastic(n), failed(n), model(n), subdomain(n);
    Vector<float>      switched(n);
    Vector<float>      intact(n), coordination(n), contact_updates(n); // DEM points only
    bool               micro = false;
    TimerOutput::Scope scope(timer, "output");
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const auto   gps = gauss_points.get_data(cell);
          const auto   i   = cell->active_cell_index();
          const double w   = 1.0 / gps.size();
          for (const auto &gp : gps)
            {
              const Mandel6 s = gp->model->committed_stress();
              sxx[i] -= w * s[0], syy[i] -= w * s[1], szz[i] -= w * s[2];
              sxy[i] -= w * s[5] / std::sqrt(2.0);
              eps_p[i] += w * gp->model->equivalent_plastic_strain();
              plastic[i] += w * (gp->model->yielding() ? 1.0 : 0.0);
              failed[i] += w * (has_failed(*gp->model) ? 1.0 : 0.0);
              contact_updates[i] += float(gp->model->cost().contact_updates);
            }
          const CellModels c = cell_models(gps);
          micro              = micro || c.micro_points > 0;
          intact[i] = float(c.intact), coordination[i] = float(c.coordination);
          model[i]     = float(c.model);
          switched[i]  = float(c.first_switch);
          subdomain[i] = triangulation.locally_owned_subdomain();
        }
    DataOut<dim> data_out;
    data_out.attach_dof_handler(dof_handler);
    const std::vector<std::string>                                              names(dim, "displacement");
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> interp(
        dim, DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(u_ghost, names, DataOut<dim>::type_dof_data, interp);
    data_out.add_data_vector(sxx, "stress_xx");
    data_out.add_data_vector(syy, "stress_yy");
    data_out.add_data_vector(sxy, "stress_xy");
    data_out.add_data_vector(szz, "stress_zz");
    data_out.add_data_vector(eps_p, "equivalent_plastic_strain");
    data_out.add_data_vector(plastic, "plastic_fraction");
    data_out.add_data_vector(failed, "failed_fraction"); // yielded at some step (breakouts)
    data_out.add_data_vector(model, "material_model");
    data_out.add_data_vector(switched, "switch_step"); // −1: never switched
    data_out.add_data_vector(subdomain, "subdomain");
    if (Utilities::MPI::logical_or(micro, comm))
      {
        data_out.add_data_vector(intact, "intact_bond_fraction");
        data_out.add_data_vector(coordination, "coordination_number");
        data_out.add_data_vector(contact_updates, "contact_updates");
      }
    data_out.build_patches(mapping, prm.fe_degree, DataOut<dim>::curved_inner_cells);
    const std::string pvtu = data_out.write_vtu_with_pvtu_record(prm.output_directory + "/", "wellbore", step, comm, 4);
    pvd_records.emplace_back(lambda, pvtu);
    vtu_steps.insert(vtu_steps.end(), {double(step), lambda});
    write_pvd();
    if (rank == 0)
      res.files.push_back(pvtu);
  }

  void WellboreProblem::write_snapshot(unsigned step, WellboreResult &res)
  {
    if (prm.output_directory.empty() ||
        std::find(prm.snapshot_steps.begin(), prm.snapshot_steps.end(), step) == prm.snapshot_steps.end())
      return;
    TimerOutput::Scope scope(timer, "output");
    FEValues<dim>      fe_values(mapping, fe, quadrature, update_quadrature_points);
    const Point<dim>   target(prm.inner_radius, 0.0);
    double             best  = std::numeric_limits<double>::max();
    const GaussPoint  *point = nullptr;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          const auto gps = gauss_points.get_data(cell);
          for (unsigned q = 0; q < quadrature.size(); ++q)
            if (const double d = fe_values.quadrature_point(q).distance(target); d < best)
              best = d, point = gps[q].get();
        }
    // The nearest point over all ranks; on a tie the lowest rank's.
    const double             nearest = Utilities::MPI::min(best, comm);
    const unsigned           owner   = Utilities::MPI::min(best == nearest ? rank : ~0u, comm);
    std::vector<std::string> written;
    collectively(comm, [&] {
      if (rank == owner && point)
        for (const auto &path :
             point->model->write_snapshot(prm.output_directory + "/rve_wall_" + Utilities::int_to_string(step, 4)))
          written.push_back(std::filesystem::path(path).filename().string());
    });
    written = Utilities::MPI::broadcast(comm, written, owner);
    if (rank == 0)
      res.files.insert(res.files.end(), written.begin(), written.end());
  }

  void WellboreProblem::write_pvd() const
  {
    if (rank != 0 || prm.output_directory.empty())
      return;
    std::ofstream pvd(prm.output_directory + "/wellbore.pvd.part");
    DataOutBase::write_pvd_record(pvd, pvd_records);
    pvd.close();
    std::filesystem::rename(prm.output_directory + "/wellbore.pvd.part", prm.output_directory + "/wellbore.pvd");
  }

  void WellboreProblem::write_csv(const WellboreResult &res) const
  {
    const auto p0 = gather_profile(theta0_id), p90 = gather_profile(theta90_id);
    // Rank 0 writes; a write error becomes every rank's error (no rank left waiting).
    // Per cell at the last step, for maps: centre, finest model in use, first
    // switch, intact-bond fraction of its DEM points now and after their preparation
    // (NaN: none), yielding fraction.
    std::vector<double> cells;
    if (!prm.output_directory.empty())
      for (const auto &cell : triangulation.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            const auto gps     = gauss_points.get_data(cell);
            double     plastic = 0;
            for (const auto &gp : gps)
              plastic += gp->model->yielding() ? 1.0 / gps.size() : 0.0;
            const CellModels m = cell_models(gps);
            const Point<dim> c = cell->center();
            cells.insert(cells.end(),
                         {c[0], c[1], double(m.model), double(m.first_switch), m.intact, m.prepared, plastic});
          }
    const auto all_cells = Utilities::MPI::gather(comm, cells, 0);
    collectively(comm, [&] {
      if (rank != 0 || prm.output_directory.empty())
        return;
      auto check = [](std::ofstream &f, const std::string &name) {
        f.close();
        if (!f)
          throw InputError("cannot write " + name + " (disk full or not writable?)");
      };
      std::ofstream w(prm.output_directory + "/wall.csv");
      w << "# wall displacement vs mud pressure; closure = inward radial displacement (positive toward the axis)\n"
        << "load_factor[-],mud_pressure[Pa],effective_wall_pressure[Pa],closure_mean[m],closure_theta0[m],"
           "closure_theta90[m],newton_iterations[-],yielding_gauss_points[-],dem_gauss_points[-],"
           "breakout_width[deg],breakout_depth[m]\n";
      w << std::setprecision(10);
      for (const auto &s : res.steps)
        w << s.lambda << ',' << s.mud_pressure << ',' << s.mud_pressure - prm.pore_pressure << ',' << s.wall_closure
          << ',' << s.wall_closure_x << ',' << s.wall_closure_y << ',' << s.newton_iterations << ','
          << s.yielding_points << ',' << s.dem_points << ',' << s.breakout_width_deg << ',' << s.breakout_depth << '\n';
      check(w, prm.output_directory + "/wall.csv");
      std::ofstream f(prm.output_directory + "/profile.csv");
      f << "# radial profiles at the final load step, Gauss points next to the symmetry lines;"
           " effective stresses, compression positive\n"
        << "line[deg],r[m],theta[rad],sigma_r[Pa],sigma_theta[Pa],tau_r_theta[Pa],sigma_z[Pa],"
           "equivalent_plastic_strain[-],yield_margin[-],yielding[-]\n";
      f << std::setprecision(10);
      for (const auto *prof : {&p0, &p90})
        for (const auto &p : *prof)
          f << (prof == &p0 ? 0 : 90) << ',' << p.r << ',' << p.theta << ',' << p.sigma_r << ',' << p.sigma_theta << ','
            << p.tau << ',' << p.sigma_z << ',' << p.eps_p << ',' << p.yield_margin << ',' << p.yielding << '\n';
      check(f, prm.output_directory + "/profile.csv");
      std::ofstream c(prm.output_directory + "/cells.csv");
      c << "# every cell at the final load step; model ids: see material_model in the VTU files; "
           "switch_step -1: never switched\n"
        << "x[m],y[m],material_model[-],switch_step[-],intact_bond_fraction[-],prepared_intact_bond_fraction[-],"
           "yielding_fraction[-]\n";
      c << std::setprecision(8);
      for (const auto &part : all_cells)
        for (std::size_t i = 0; i + 7 <= part.size(); i += 7)
          c << part[i] << ',' << part[i + 1] << ',' << int(part[i + 2]) << ',' << int(part[i + 3]) << ',' << part[i + 4]
            << ',' << part[i + 5] << ',' << part[i + 6] << '\n';
      check(c, prm.output_directory + "/cells.csv");
    });
  }
} // namespace mhbs::macro::wellbore
