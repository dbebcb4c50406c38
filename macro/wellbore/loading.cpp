// The load: the wall traction goes from the in-situ σ0·n to the mud pressure
// (effective: minus σw) as λ goes from 0 to 1; the outer boundary carries the
// in-situ traction, or, for verification, the closed form's traction.
#include "macro/wellbore/problem.h"

#include <deal.II/fe/fe_values.h>

namespace mhbs::macro::wellbore
{
  double WellboreProblem::effective_wall_pressure(double lambda) const
  {
    const double p_insitu = 0.5 * (prm.sigma_H + prm.sigma_h) - prm.pore_pressure;
    return (1 - lambda) * p_insitu + lambda * (prm.mud_pressure - prm.pore_pressure);
  }

  std::optional<WellboreClosedForm> WellboreProblem::closed_form(double lambda) const
  {
    return wellbore_closed_form(prm.material, prm.inner_radius, -sigma0[0], -sigma0[1],
                                effective_wall_pressure(lambda));
  }

  Tensor<1, dim> WellboreProblem::wall_traction(const Point<dim> &x, double lambda) const
  {
    // t = [(1−λ) σ0 − λ p_w' I]·n, n = −x/|x| the outward normal of the rock.
    const Tensor<1, dim> n  = -x / x.norm();
    const Tensor<2, dim> s0 = in_plane_stress(sigma0);
    const double         pw = prm.mud_pressure - prm.pore_pressure;
    return (1 - lambda) * (s0 * n) - lambda * pw * n;
  }

  Tensor<1, dim> WellboreProblem::outer_traction(const Point<dim> &x, double lambda) const
  {
    const Tensor<1, dim> n = x / x.norm();
    if (prm.outer_boundary == "in_situ")
      return in_plane_stress(sigma0) * n;
    // The infinite medium's traction at the current wall pressure (run_wellbore
    // checked that a closed form applies).
    const double theta = std::atan2(x[1], x[0]);
    return cartesian_tension(closed_form(lambda)->at(x.norm(), theta), theta) * n;
  }

  double WellboreProblem::load_scale()
  {
    // F = ∫ (t(λ=1) − t(λ=0))·v ds: the load of the whole drawdown. σ0 balances
    // the in-situ tractions, so this is the residual at u = 0, λ = 1 without
    // evaluating any material point.
    const double drawdown = traction_norm([this](const Point<dim> &x, types::boundary_id b) {
      return b == wall_id ? wall_traction(x, 1) - wall_traction(x, 0) : outer_traction(x, 1) - outer_traction(x, 0);
    });
    // ‖∫ σ0·n v ds‖ over the wall: the scale of a material's stress noise.
    in_situ_scale = traction_norm([this](const Point<dim> &x, types::boundary_id b) {
      return b == wall_id ? wall_traction(x, 0) : Tensor<1, dim>();
    });
    return std::max(drawdown, 1e-12 * std::abs(sigma0[0]) * prm.inner_radius);
  }

  void
  WellboreProblem::assemble_tractions(const std::function<Tensor<1, dim>(const Point<dim> &, types::boundary_id)> &t,
                                      TrilinosWrappers::MPI::Vector                                               &out)
  {
    FEFaceValues<dim>                    fe_face(mapping, fe, face_quadrature,
                                                 update_values | update_quadrature_points | update_JxW_values);
    const unsigned                       dofs_per_cell = fe.n_dofs_per_cell();
    Vector<double>                       cell_rhs(dofs_per_cell);
    std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
    out = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned() || !cell->at_boundary())
          continue;
        cell_rhs = 0;
        add_boundary_tractions(cell, fe_face, cell_rhs, t);
        cell->get_dof_indices(dof_indices);
        constraints.distribute_local_to_global(cell_rhs, dof_indices, out);
      }
    out.compress(VectorOperation::add);
  }

  double WellboreProblem::traction_norm(const std::function<Tensor<1, dim>(const Point<dim> &, types::boundary_id)> &t)
  {
    TrilinosWrappers::MPI::Vector f(locally_owned, comm);
    assemble_tractions(t, f);
    return f.l2_norm();
  }

  void WellboreProblem::assemble_load_direction(double lambda, TrilinosWrappers::MPI::Vector &out)
  {
    // The wall traction is linear in λ, the in-situ outer traction constant; the
    // closed form's outer traction ("exact") is smooth in λ: a forward difference
    // (the closed form has no injection side, λ < 0), whose O(h) error only
    // slows Newton's last digits.
    const double h = 1e-6;
    assemble_tractions(
        [this, lambda, h](const Point<dim> &x, types::boundary_id b) {
          if (b == wall_id)
            return wall_traction(x, 1) - wall_traction(x, 0);
          if (prm.outer_boundary == "in_situ")
            return Tensor<1, dim>();
          return (outer_traction(x, lambda + h) - outer_traction(x, lambda)) / h;
        },
        out);
  }

  void WellboreProblem::add_boundary_tractions(
      const typename DoFHandler<dim>::active_cell_iterator &cell, FEFaceValues<dim> &fe_face, Vector<double> &cell_rhs,
      const std::function<Tensor<1, dim>(const Point<dim> &, types::boundary_id)> &t) const
  {
    for (const auto &face : cell->face_iterators())
      {
        if (!face->at_boundary() || (face->boundary_id() != wall_id && face->boundary_id() != outer_id))
          continue;
        fe_face.reinit(cell, face);
        for (unsigned q = 0; q < fe_face.n_quadrature_points; ++q)
          {
            const Tensor<1, dim> tq = t(fe_face.quadrature_point(q), face->boundary_id());
            for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
              cell_rhs(i) += tq[fe.system_to_component_index(i).first] * fe_face.shape_value(i, q) * fe_face.JxW(q);
          }
      }
  }
} // namespace mhbs::macro::wellbore
