// Degrees of freedom, constraints, and the assembly of residual and tangent
// from the responses that update_material_points() stored at the Gauss points.
#include "macro/wellbore/problem.h"

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/vector_tools.h>

namespace mhbs::macro::wellbore
{
  void WellboreProblem::setup_system()
  {
    dof_handler.distribute_dofs(fe);
    locally_owned = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant);

    // Symmetry planes: u_y = 0 on θ = 0, u_x = 0 on θ = 90°. Newton corrections
    // obey the same homogeneous constraints.
    constraints.clear();
    constraints.reinit(locally_relevant);
    const FEValuesExtractors::Scalar ux(0), uy(1);
    VectorTools::interpolate_boundary_values(mapping, dof_handler, theta0_id, Functions::ZeroFunction<dim>(dim),
                                             constraints, fe.component_mask(uy));
    VectorTools::interpolate_boundary_values(mapping, dof_handler, theta90_id, Functions::ZeroFunction<dim>(dim),
                                             constraints, fe.component_mask(ux));
    constraints.close();

    DynamicSparsityPattern dsp(locally_relevant);
    DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
    SparsityTools::distribute_sparsity_pattern(dsp, locally_owned, comm, locally_relevant);
    system_matrix.reinit(locally_owned, locally_owned, dsp, comm);
    system_rhs.reinit(locally_owned, comm);
    u_owned.reinit(locally_owned, comm);
    u_committed_owned.reinit(locally_owned, comm);
    du_ghost.reinit(locally_owned, locally_relevant, comm);
  }

  double WellboreProblem::assemble_system(double lambda, bool with_matrix)
  {
    TimerOutput::Scope scope(timer, "assembly");
    if (with_matrix)
      system_matrix = 0;
    system_rhs = 0;

    FEValues<dim>                        fe_values(mapping, fe, quadrature, update_gradients | update_JxW_values);
    FEFaceValues<dim>                    fe_face(mapping, fe, face_quadrature,
                                                 update_values | update_quadrature_points | update_JxW_values);
    const unsigned                       dofs_per_cell = fe.n_dofs_per_cell(), n_q = quadrature.size();
    FullMatrix<double>                   cell_matrix(dofs_per_cell, dofs_per_cell);
    Vector<double>                       cell_rhs(dofs_per_cell);
    std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
    std::vector<Eigen::Vector3d>         B(dofs_per_cell), CB(dofs_per_cell); // ε(φ_i) as (xx, yy, √2 xy)
    const FEValuesExtractors::Vector     disp(0);

    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fe_values.reinit(cell);
        cell_matrix    = 0;
        cell_rhs       = 0;
        const auto gps = gauss_points.get_data(cell);
        for (unsigned q = 0; q < n_q; ++q)
          {
            const MaterialResponse &resp = gps[q]->response;
            Eigen::Vector3d         s;
            Eigen::Matrix3d         C;
            for (int i = 0; i < 3; ++i)
              {
                s[i] = resp.stress[plane_index[i]];
                for (int j = 0; j < 3; ++j)
                  C(i, j) = resp.tangent(plane_index[i], plane_index[j]);
              }
            const double JxW = fe_values.JxW(q);
            for (unsigned i = 0; i < dofs_per_cell; ++i)
              {
                const SymmetricTensor<2, dim> e = fe_values[disp].symmetric_gradient(i, q);
                B[i]                            = Eigen::Vector3d(e[0][0], e[1][1], std::sqrt(2.0) * e[0][1]);
              }
            // K_ij = ε(φ_i) : C : ε(φ_j); C is unsymmetric for non-associated flow.
            if (with_matrix)
              for (unsigned j = 0; j < dofs_per_cell; ++j)
                CB[j] = C * B[j];
            for (unsigned i = 0; i < dofs_per_cell; ++i)
              {
                cell_rhs(i) -= B[i].dot(s) * JxW;
                if (with_matrix)
                  for (unsigned j = 0; j < dofs_per_cell; ++j)
                    cell_matrix(i, j) += B[i].dot(CB[j]) * JxW;
              }
          }
        add_boundary_tractions(cell, fe_face, cell_rhs, [this, lambda](const Point<dim> &x, types::boundary_id b) {
          return b == wall_id ? wall_traction(x, lambda) : outer_traction(x, lambda);
        });
        cell->get_dof_indices(dof_indices);
        if (with_matrix)
          constraints.distribute_local_to_global(cell_matrix, cell_rhs, dof_indices, system_matrix, system_rhs);
        else
          constraints.distribute_local_to_global(cell_rhs, dof_indices, system_rhs);
      }
    if (with_matrix)
      system_matrix.compress(VectorOperation::add);
    system_rhs.compress(VectorOperation::add);
    return system_rhs.l2_norm();
  }
} // namespace mhbs::macro::wellbore
