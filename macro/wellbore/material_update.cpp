// The Gauss points and their update pass (as step-44's update_qph_incremental):
// the material is updated for the whole rank first, in parallel, and assembly
// then only reads the stored responses.
#include "macro/update_pass.h"
#include "macro/wellbore/problem.h"

#include <deal.II/fe/fe_values.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace mhbs::macro::wellbore
{
  namespace
  {
    /// An id of a Gauss point that does not depend on the partition: FNV-1a of
    /// the global cell id and the quadrature index (seeds independent RVE realisations).
    std::uint64_t realisation_id(const CellId &cell, unsigned q)
    {
      std::uint64_t h = 1469598103934665603ull;
      for (const char c : cell.to_string() + "/" + std::to_string(q))
        h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
      return h >> 11; // < 2^53
    }

  } // namespace

  void WellboreProblem::setup_gauss_points()
  {
    TimerOutput::Scope                                  scope(timer, "material setup");
    std::vector<std::pair<GaussPoint *, std::uint64_t>> todo;
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          gauss_points.initialize(cell, quadrature.size());
          const double h   = std::sqrt(cell->measure());
          const auto   gps = gauss_points.get_data(cell);
          for (unsigned q = 0; q < gps.size(); ++q)
            {
              gps[q]->cell_size = h;
              points.push_back(gps[q].get());
              todo.emplace_back(gps[q].get(), realisation_id(cell->id(), q));
            }
        }
    // Every point of a dem_rve model holds its RVE twice (trial and committed),
    // the prototype too: refuse what this rank's memory cannot hold before any
    // is prepared. (Adaptive points hold one only once they switch.)
    collectively(comm, [&] {
      if (prm.material.model == "dem_rve")
        micro::dem::check_sample_memory(prm.material.rve.base.sample.particles, 2 * todo.size() + 2, "rve/particles");
    });
    // One prepared prototype per distinct (σ0, h where it matters), cloned per
    // point; independent realisations are prepared per point, in parallel. A
    // failure on one rank stops every rank.
    const auto error = first_exception(long(todo.size()), prm.threads, 1, [&](long i) {
      todo[i].first->model = factory.create(sigma0, todo[i].first->cell_size, todo[i].second);
    });
    end_collectively(comm, error);
  }

  bool WellboreProblem::update_material_points(TangentRequest tangent)
  {
    TimerOutput::Scope scope(timer, "material update");
    // Strain increments at the Gauss points: needs FEValues, cheap, serial.
    FEValues<dim>                        fe_values(mapping, fe, quadrature, update_gradients);
    std::vector<SymmetricTensor<2, dim>> d_strain(quadrature.size());
    const FEValuesExtractors::Vector     disp(0);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values[disp].get_function_symmetric_gradients(du_ghost, d_strain);
          const auto gps = gauss_points.get_data(cell);
          for (unsigned q = 0; q < quadrature.size(); ++q)
            gps[q]->d_strain = to_mandel(d_strain[q]);
        }

    // The model updates: independent per point, each writes only its own slot.
    // A model reports failure through its status or a NumericalFailure (a
    // cutback); any other exception is a bug or a bad input and ends the run.
    const auto error = first_exception(long(points.size()), prm.threads, 16, [&](long i) {
      GaussPoint &gp = *points[i];
      gp.response    = update_or_fail(*gp.model, gp.d_strain, tangent);
    });
    // An RVE stopped by a signal reports a failed update: that is an
    // interruption to propagate, not a non-convergence to cut back.
    throw_if_interrupted(comm);
    end_collectively(comm, error);
    unsigned long failed = 0, inaccurate = 0;
    for (const GaussPoint *gp : points)
      failed += gp->response.status == UpdateStatus::failed,
          inaccurate += gp->response.status == UpdateStatus::inaccurate;
    failed_updates += failed;
    inaccurate_updates += inaccurate;
    return Utilities::MPI::sum(failed, comm) == 0;
  }

  // Commit and rollback copy a model's whole state (an RVE's: ~250 kB), so they
  // run in parallel too; each point is its own.
  template <class F>
  void WellboreProblem::for_each_point(F &&f)
  {
    const long n = long(points.size());
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 16) num_threads(std::max(1u, prm.threads))
#endif
    for (long i = 0; i < n; ++i)
      f(*points[i]->model);
  }

  void WellboreProblem::commit_gauss_points()
  {
    TimerOutput::Scope scope(timer, "commit"); // a DEM point re-probes its tangent here
    for_each_point([](MaterialPoint &m) { m.commit(); });
  }

  void WellboreProblem::rollback_gauss_points()
  {
    for_each_point([](MaterialPoint &m) { m.rollback(); });
  }

  template <class Switch>
  unsigned long WellboreProblem::switch_points(Switch &&try_switch)
  {
    TimerOutput::Scope scope(timer, "model switches");
    std::vector<char>  switched(points.size(), 0);
    const auto         error = first_exception(long(points.size()), prm.threads, 1,
                                               [&](long i) { switched[i] = try_switch(*points[i]->model); });
    end_collectively(comm, error);
    unsigned long count = 0;
    for (const char s : switched)
      count += s;
    return Utilities::MPI::sum(count, comm);
  }

  unsigned long WellboreProblem::refine_gauss_points()
  {
    return switch_points([](MaterialPoint &m) { return m.refine_if_needed(); });
  }

  unsigned long WellboreProblem::refine_gauss_points_ahead(double increment_ratio)
  {
    return switch_points([increment_ratio](MaterialPoint &m) { return m.refine_ahead(increment_ratio); });
  }

  unsigned long WellboreProblem::count_dem_points() const
  {
    unsigned long dem = 0;
    for (const GaussPoint *gp : points)
      dem += gp->model->cost().contact_updates > 0;
    return Utilities::MPI::sum(dem, comm);
  }

  void WellboreProblem::add_intact_fractions(WellboreResult &res) const
  {
    // Sums and minima over the DEM points of this rank, then over the ranks.
    double        prepared = 0, final = 0, prepared_min = 1e300, final_min = 1e300;
    unsigned long n = 0;
    for (const GaussPoint *gp : points)
      if (const MaterialDiagnostics d = gp->model->diagnostics(); std::isfinite(d.prepared_intact_bond_fraction))
        {
          prepared += d.prepared_intact_bond_fraction, final += d.intact_bond_fraction, ++n;
          prepared_min = std::min(prepared_min, d.prepared_intact_bond_fraction);
          final_min    = std::min(final_min, d.intact_bond_fraction);
        }
    n = Utilities::MPI::sum(n, comm);
    if (n == 0)
      return;
    res.prepared_intact_mean = Utilities::MPI::sum(prepared, comm) / double(n);
    res.final_intact_mean    = Utilities::MPI::sum(final, comm) / double(n);
    res.prepared_intact_min  = Utilities::MPI::min(prepared_min, comm);
    res.final_intact_min     = Utilities::MPI::min(final_min, comm);
  }

  void WellboreProblem::add_material_cost(WellboreResult &res) const
  {
    MaterialCost total;
    for (const GaussPoint *gp : points)
      total += gp->model->cost();
    res.material_updates = Utilities::MPI::sum(total.updates, comm);
    res.dem_updates      = Utilities::MPI::sum(total.dem_updates, comm);
    res.contact_updates  = Utilities::MPI::sum(total.contact_updates, comm);
    res.dem_points       = count_dem_points();
    add_intact_fractions(res);
    res.failed_updates     = Utilities::MPI::sum(failed_updates, comm);
    res.inaccurate_updates = Utilities::MPI::sum(inaccurate_updates, comm);
  }
} // namespace mhbs::macro::wellbore
