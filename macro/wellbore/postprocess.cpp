// What a run reports beyond the load-step loop: the wall closure, the radial
// profiles along the symmetry lines, the plastic radius, and the errors against
// the closed form where one applies.
#include "macro/wellbore/problem.h"

#include <deal.II/fe/fe_values.h>

namespace mhbs::macro
{
  std::optional<std::size_t> limit_point_step(const std::vector<LoadStepRecord> &steps)
  {
    // The largest load factor (least mud pressure) of the path is a limit point
    // if the load factor fell after it by more than 1e-3 of its value: the
    // formation needed more support to close further. The margin lies above the
    // Newton bound of a surrogate and below a DEM path's peak-to-residual drop.
    if (steps.size() < 3)
      return std::nullopt;
    std::size_t peak = 0;
    for (std::size_t i = 1; i < steps.size(); ++i)
      if (steps[i].lambda > steps[peak].lambda)
        peak = i;
    const double drop = steps[peak].lambda - steps.back().lambda;
    if (peak + 1 >= steps.size() || !(drop > 1e-3 * steps[peak].lambda))
      return std::nullopt;
    return peak;
  }
} // namespace mhbs::macro

namespace mhbs::macro::wellbore
{
  LoadStepRecord WellboreProblem::measure_wall(double lambda) const
  {
    // Mean inward radial displacement ∫ −u·x/|x| ds / ∫ ds over the wall, and the
    // values at the two ends of the quarter circle.
    TrilinosWrappers::MPI::Vector u_ghost(locally_owned, locally_relevant, comm);
    u_ghost = u_owned;
    const QGaussLobatto<dim - 1> q_face(prm.fe_degree + 2);
    FEFaceValues<dim> fe_face(mapping, fe, q_face, update_values | update_quadrature_points | update_JxW_values);
    std::vector<Tensor<1, dim>>      u_q(q_face.size());
    const FEValuesExtractors::Vector disp(0);
    double                           sums[6] = {0, 0, 0, 0, 0, 0}; // ∫u_r, ∫ds, u_x(θ=0), count, u_y(θ=90), count
    const double                     a       = prm.inner_radius;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary() && face->boundary_id() == wall_id)
            {
              fe_face.reinit(cell, face);
              fe_face[disp].get_function_values(u_ghost, u_q);
              for (unsigned q = 0; q < q_face.size(); ++q)
                {
                  const Point<dim> &x = fe_face.quadrature_point(q);
                  sums[0] += -(u_q[q] * x) / x.norm() * fe_face.JxW(q);
                  sums[1] += fe_face.JxW(q);
                  if (std::abs(x[1]) < 1e-10 * a)
                    sums[2] += -u_q[q][0], sums[3] += 1;
                  if (std::abs(x[0]) < 1e-10 * a)
                    sums[4] += -u_q[q][1], sums[5] += 1;
                }
            }
    Utilities::MPI::sum(ArrayView<const double>(sums, 6), comm, ArrayView<double>(sums, 6));
    LoadStepRecord r;
    r.lambda          = lambda;
    r.mud_pressure    = effective_wall_pressure(lambda) + prm.pore_pressure;
    r.wall_closure    = sums[0] / sums[1];
    r.wall_closure_x  = sums[3] > 0 ? sums[2] / sums[3] : 0;
    r.wall_closure_y  = sums[5] > 0 ? sums[4] / sums[5] : 0;
    unsigned yielding = 0;
    for (const GaussPoint *gp : points)
      yielding += gp->model->yielding() ? 1 : 0;
    r.yielding_points = Utilities::MPI::sum(yielding, comm);
    measure_breakout(r);
    return r;
  }

  void WellboreProblem::setup_closure_functional()
  {
    // g_i = ∫ −φ_i·x/|x| ds / ∫ ds over the wall, with measure_wall's quadrature,
    // so that g·u is the closure it reports. Constrained (symmetry) entries are
    // dropped: those displacement components are zero.
    const QGaussLobatto<dim - 1> q_face(prm.fe_degree + 2);
    FEFaceValues<dim> fe_face(mapping, fe, q_face, update_values | update_quadrature_points | update_JxW_values);
    const unsigned    dofs_per_cell = fe.n_dofs_per_cell();
    Vector<double>    cell_g(dofs_per_cell);
    std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
    closure_functional.reinit(locally_owned, comm);
    double length = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary() && face->boundary_id() == wall_id)
            {
              fe_face.reinit(cell, face);
              cell_g = 0;
              for (unsigned q = 0; q < q_face.size(); ++q)
                {
                  const Point<dim> &x = fe_face.quadrature_point(q);
                  length += fe_face.JxW(q);
                  for (unsigned i = 0; i < dofs_per_cell; ++i)
                    cell_g(i) += -x[fe.system_to_component_index(i).first] / x.norm() * fe_face.shape_value(i, q) *
                                 fe_face.JxW(q);
                }
              cell->get_dof_indices(dof_indices);
              constraints.distribute_local_to_global(cell_g, dof_indices, closure_functional);
            }
    closure_functional.compress(VectorOperation::add);
    closure_functional /= Utilities::MPI::sum(length, comm);
  }

  void WellboreProblem::measure_breakout(LoadStepRecord &rec) const
  {
    // (θ, r, failed, next to the wall) of every Gauss point, gathered on all ranks.
    FEValues<dim>       fe_values(mapping, fe, quadrature, update_quadrature_points);
    std::vector<double> local;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        bool at_wall = false;
        for (const auto &face : cell->face_iterators())
          at_wall = at_wall || (face->at_boundary() && face->boundary_id() == wall_id);
        fe_values.reinit(cell);
        const auto gps   = gauss_points.get_data(cell);
        double     r_min = 1e300; // the cell's row of points nearest the wall
        for (unsigned q = 0; q < quadrature.size(); ++q)
          r_min = std::min(r_min, fe_values.quadrature_point(q).norm());
        for (unsigned q = 0; q < quadrature.size(); ++q)
          {
            const Point<dim> &x         = fe_values.quadrature_point(q);
            const bool        first_row = at_wall && x.norm() <= r_min * (1 + 1e-3); // rows lie ≥ 1 % apart in r
            local.insert(local.end(), {std::atan2(x[1], x[0]), x.norm(), has_failed(*gps[q]->model) ? 1.0 : 0.0,
                                       first_row ? 1.0 : 0.0});
          }
      }
    // The arc grows from θ = 90° while the points of the row nearest the wall
    // are failed: its edge is the smallest θ down to which every one has failed.
    std::vector<std::array<double, 4>> wall, all;
    for (const auto &part : Utilities::MPI::all_gather(comm, local))
      for (std::size_t i = 0; i + 4 <= part.size(); i += 4)
        (part[i + 3] > 0 ? wall : all).push_back({part[i], part[i + 1], part[i + 2], part[i + 3]});
    std::sort(wall.begin(), wall.end(), [](const auto &a, const auto &b) { return a[0] > b[0]; });
    double edge = 0.5 * M_PI; // no failed point next to θ = 90°: no breakout
    bool   any  = false;
    for (const auto &w : wall)
      {
        if (w[2] == 0)
          break;
        edge = w[0], any = true;
      }
    const bool whole       = any && wall.back()[2] > 0 && edge == wall.back()[0];
    rec.breakout_width_deg = !any ? 0.0 : whole ? 180.0 : 2 * (0.5 * M_PI - edge) * 180 / M_PI;
    rec.breakout_depth     = 0;
    all.insert(all.end(), wall.begin(), wall.end());
    if (any)
      for (const auto &g : all)
        if (g[2] > 0 && g[0] >= edge)
          rec.breakout_depth = std::max(rec.breakout_depth, g[1] - prm.inner_radius);
  }

  void WellboreProblem::find_limit_point(WellboreResult &res) const
  {
    if (const auto k = limit_point_step(res.steps))
      {
        res.limit_point_passed    = true;
        res.collapse_mud_pressure = res.steps[*k].mud_pressure;
        res.collapse_closure      = res.steps[*k].wall_closure;
        res.collapse_step         = unsigned(*k);
      }
  }

  std::vector<ProfilePoint> WellboreProblem::gather_profile(types::boundary_id line) const
  {
    // The row of Gauss points closest to a symmetry line, in cells touching it.
    FEValues<dim>       fe_values(mapping, fe, quadrature, update_quadrature_points);
    std::vector<double> local;
    const double        theta_line = line == theta0_id ? 0.0 : 0.5 * M_PI;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned() || !cell->at_boundary())
          continue;
        bool touches = false;
        for (const auto &face : cell->face_iterators())
          touches = touches || (face->at_boundary() && face->boundary_id() == line);
        if (!touches)
          continue;
        fe_values.reinit(cell);
        const auto gps  = gauss_points.get_data(cell);
        double     dmin = 1e300;
        for (unsigned q = 0; q < quadrature.size(); ++q)
          {
            const Point<dim> &x = fe_values.quadrature_point(q);
            dmin                = std::min(dmin, std::abs(std::atan2(x[1], x[0]) - theta_line));
          }
        for (unsigned q = 0; q < quadrature.size(); ++q)
          {
            const Point<dim> &x     = fe_values.quadrature_point(q);
            const double      theta = std::atan2(x[1], x[0]);
            if (std::abs(theta - theta_line) > dmin + 1e-12)
              continue;
            const Mandel6       s = gps[q]->model->committed_stress();
            const PolarSolution p = polar_compression(s, theta);
            local.insert(local.end(), {x.norm(), theta, p.sigma_r, p.sigma_theta, p.tau_r_theta, p.sigma_z,
                                       gps[q]->model->equivalent_plastic_strain(), gps[q]->model->yield_margin(),
                                       gps[q]->model->yielding() ? 1.0 : 0.0, cell->center().norm()});
          }
      }
    // Gather to every rank (small) so that all ranks agree on the plastic radius.
    const auto                all = Utilities::MPI::all_gather(comm, local);
    std::vector<ProfilePoint> prof;
    for (const auto &v : all)
      for (std::size_t i = 0; i + 10 <= v.size(); i += 10)
        prof.push_back(
            {v[i], v[i + 1], v[i + 2], v[i + 3], v[i + 4], v[i + 5], v[i + 6], v[i + 7], int(v[i + 8]), v[i + 9]});
    std::sort(prof.begin(), prof.end(), [](const ProfilePoint &a, const ProfilePoint &b) { return a.r < b.r; });
    return prof;
  }

  double WellboreProblem::plastic_radius_from_profile(const std::vector<ProfilePoint> &prof) const
  {
    // The elastic–plastic boundary lies in the cell holding the outermost yielding
    // point, where the FE stress is smeared over the kink. Beyond that cell the
    // rock is elastic and the yield margin along a ray follows the Lamé shape
    // f = A + B/r² (exact for an isotropic far field, leading order otherwise):
    // fit it by least squares on the next 6 points and take its root.
    int last = -1;
    for (std::size_t i = 0; i < prof.size(); ++i)
      if (prof[i].yielding)
        last = int(i);
    if (last < 0)
      return prm.inner_radius;
    std::size_t first = last + 1;
    while (first < prof.size() && prof[first].cell_key == prof[last].cell_key)
      ++first;
    const std::size_t end = std::min(prof.size(), first + 6);
    if (end < first + 2)
      return prof[last].r;
    double S[5] = {0, 0, 0, 0, 0}; // Σ1, Σx, Σx², Σf, Σxf with x = 1/r²
    for (std::size_t i = first; i < end; ++i)
      {
        const double x = 1 / (prof[i].r * prof[i].r);
        S[0] += 1, S[1] += x, S[2] += x * x, S[3] += prof[i].yield_margin, S[4] += x * prof[i].yield_margin;
      }
    const double det = S[0] * S[2] - S[1] * S[1];
    const double B = (S[0] * S[4] - S[1] * S[3]) / det, A = (S[3] - B * S[1]) / S[0];
    if (!(A < 0) || !(B > 0))
      return prof[last].r;
    return std::clamp(std::sqrt(-B / A), prof[last].r, prof[first].r);
  }

  void WellboreProblem::compute_reference_error(WellboreResult &res) const
  {
    ReferenceError &ref = res.reference;
    if (!res.complete) // the closed forms describe the end of the drawdown
      return;
    const auto closed = closed_form(res.steps.back().lambda);
    if (!closed)
      return;
    const double a           = prm.inner_radius;
    const auto  &exact       = closed->at;
    ref.name                 = closed->name;
    ref.plastic_radius_exact = closed->plastic_radius;
    ref.available            = true;
    // The closed forms are for an infinite medium: with the in-situ outer traction
    // the finite domain adds an O((a/R)²) error, which the error then includes.
    // The cos 2θ part of u_r averages out over the quarter wall: the mean closure
    // is the isotropic part, u_r at θ = 45°.
    ref.wall_closure_exact = -exact(a, 0.25 * M_PI).u_r;
    ref.error_wall_displacement =
        std::abs(res.steps.back().wall_closure - ref.wall_closure_exact) / std::abs(ref.wall_closure_exact);
    ref.error_plastic_radius = std::abs(res.plastic_radius - ref.plastic_radius_exact) / ref.plastic_radius_exact;

    // L2 errors of stress (relative to the stress change) and displacement.
    TrilinosWrappers::MPI::Vector u_ghost(locally_owned, locally_relevant, comm);
    u_ghost = u_owned;
    FEValues<dim> fe_values(mapping, fe, quadrature, update_values | update_quadrature_points | update_JxW_values);
    std::vector<Tensor<1, dim>>      u_q(quadrature.size());
    const FEValuesExtractors::Vector disp(0);
    double                           e[4] = {0, 0, 0, 0}; // ∫|Δσ_err|², ∫|σ−σ0|², ∫|Δu|², ∫|u|²
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values[disp].get_function_values(u_ghost, u_q);
          const auto gps = gauss_points.get_data(cell);
          for (unsigned q = 0; q < quadrature.size(); ++q)
            {
              const Point<dim>    &x = fe_values.quadrature_point(q);
              const double         r = x.norm(), t = std::atan2(x[1], x[0]);
              const PolarSolution  ex = exact(r, t);
              const Tensor<2, dim> se = cartesian_tension(ex, t);
              const Tensor<2, dim> sh = in_plane_stress(gps[q]->model->committed_stress());
              const Tensor<2, dim> s0 = in_plane_stress(sigma0);
              e[0] += (sh - se).norm_square() * fe_values.JxW(q);
              e[1] += (se - s0).norm_square() * fe_values.JxW(q);
              Tensor<1, dim> ue;
              ue[0] = ex.u_r * std::cos(t) - ex.u_theta * std::sin(t);
              ue[1] = ex.u_r * std::sin(t) + ex.u_theta * std::cos(t);
              e[2] += (u_q[q] - ue).norm_square() * fe_values.JxW(q);
              e[3] += ue.norm_square() * fe_values.JxW(q);
            }
        }
    Utilities::MPI::sum(ArrayView<const double>(e, 4), comm, ArrayView<double>(e, 4));
    ref.error_stress_l2       = std::sqrt(e[0] / e[1]);
    ref.error_displacement_l2 = std::sqrt(e[2] / e[3]);
  }
} // namespace mhbs::macro::wellbore
