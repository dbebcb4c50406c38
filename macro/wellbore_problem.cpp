// The plane-strain wellbore boundary-value problem (SPEC §7), after deal.II's
// step-40 (p4est + Trilinos) and step-42 (Newton on a plasticity model).
//
// Unknown: the displacement u from the in-situ state. Stress at a Gauss point is
// σ = σ0 + (model response to ε(u)); the in-situ effective stress σ0 is in
// equilibrium with the in-situ tractions, so the load is the change of the wall
// traction from σ0·n to the mud pressure. Equilibrium in weak form:
//     R(u) = ∫ σ(ε(u)) : ε(v) dx − ∫_Γwall t_λ·v ds − ∫_Γout t_out·v ds = 0,
// solved by Newton–Raphson with the consistent tangent of each MaterialPoint.
// Sign convention inside: tension positive; reports are compression positive.
#include "macro/analytic_solutions.h"
#include "micro/hdf5_file.h"
#include "macro/wellbore.h"
#include "micro/input_error.h"
#include "micro/interrupt.h"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <iomanip>
#include <sstream>

namespace mhbs::macro
{
  using namespace dealii;

  namespace
  {
    constexpr int dim = 2;

    // Boundary ids of the quarter annulus (from the colorized (ln r, θ) rectangle).
    constexpr types::boundary_id wall_id = 0, outer_id = 1, theta0_id = 2, theta90_id = 3;

    /// Cells refined at midpoints of (ln r, θ): geometric radial grading toward
    /// the wall with exact circles.
    class LogPolarManifold : public ChartManifold<dim, dim, dim>
    {
    public:
      Point<dim> pull_back(const Point<dim> &x) const override
      {
        return Point<dim>(std::log(x.norm()), std::atan2(x[1], x[0]));
      }
      Point<dim> push_forward(const Point<dim> &c) const override
      {
        const double r = std::exp(c[0]);
        return Point<dim>(r * std::cos(c[1]), r * std::sin(c[1]));
      }
      DerivativeForm<1, dim, dim> push_forward_gradient(const Point<dim> &c) const override
      {
        const double r = std::exp(c[0]), ct = std::cos(c[1]), st = std::sin(c[1]);
        DerivativeForm<1, dim, dim> d;
        d[0][0] = r * ct, d[0][1] = -r * st;
        d[1][0] = r * st, d[1][1] = r * ct;
        return d;
      }
      std::unique_ptr<Manifold<dim, dim>> clone() const override
      {
        return std::make_unique<LogPolarManifold>();
      }
    };

    struct GaussPoint
    {
      std::unique_ptr<MaterialPoint> model;
    };

    // In-plane Mandel components used by a 2D displacement field: xx, yy, √2·xy.
    constexpr int plane_index[3] = {0, 1, 5};

    Mandel6 to_mandel(const SymmetricTensor<2, dim> &e)
    {
      Mandel6 m = Mandel6::Zero();
      m[0] = e[0][0], m[1] = e[1][1], m[5] = std::sqrt(2.0) * e[0][1];
      return m;
    }

    Tensor<2, dim> in_plane_stress(const Mandel6 &s)
    {
      Tensor<2, dim> t;
      t[0][0] = s[0], t[1][1] = s[1], t[0][1] = t[1][0] = s[5] / std::sqrt(2.0);
      return t;
    }

    /// Polar components (compression positive) of a tension-positive Mandel stress at angle θ.
    PolarSolution polar_compression(const Mandel6 &s, double theta)
    {
      const double c = std::cos(theta), sn = std::sin(theta), sxy = s[5] / std::sqrt(2.0);
      PolarSolution p;
      p.sigma_r     = -(s[0] * c * c + s[1] * sn * sn + 2 * sxy * sn * c);
      p.sigma_theta = -(s[0] * sn * sn + s[1] * c * c - 2 * sxy * sn * c);
      p.tau_r_theta = -((s[1] - s[0]) * sn * c + sxy * (c * c - sn * sn));
      p.sigma_z     = -s[2];
      return p;
    }

    /// Tension-positive Cartesian stress from compression-positive polar components.
    Tensor<2, dim> cartesian_tension(const PolarSolution &p, double theta)
    {
      const double c = std::cos(theta), s = std::sin(theta);
      Tensor<2, dim> t;
      t[0][0] = -(p.sigma_r * c * c + p.sigma_theta * s * s - 2 * p.tau_r_theta * s * c);
      t[1][1] = -(p.sigma_r * s * s + p.sigma_theta * c * c + 2 * p.tau_r_theta * s * c);
      t[0][1] = t[1][0] = -((p.sigma_r - p.sigma_theta) * s * c + p.tau_r_theta * (c * c - s * s));
      return t;
    }

    /// One line of the radial profiles: a Gauss point next to a symmetry line.
    struct ProfilePoint
    {
      double r, theta, sigma_r, sigma_theta, tau, sigma_z, eps_p, yield_value;
      int    yielding;
      double cell_key; ///< the radius of the cell centre: equal for points of one cell
    };

    /// Runs a rank-local action (file I/O); an InputError on any rank becomes the
    /// same one-line error on every rank (the lowest failing rank's), so that no
    /// rank is left waiting in the next collective call.
    template <class F>
    void collectively(MPI_Comm comm, F &&action)
    {
      std::string error;
      try
        {
          action();
        }
      catch (const Interrupted &)
        {
          throw;
        }
      catch (const std::exception &e) // InputError, or a library's I/O error
        {
          std::string what = *e.what() ? e.what() : "error";
          std::replace(what.begin(), what.end(), '\n', ' ');
          error = what;
        }
      for (const auto &e : Utilities::MPI::all_gather(comm, error))
        if (!e.empty())
          throw InputError(e);
    }

    /// A termination signal on any rank stops every rank at the same point.
    void throw_if_interrupted(MPI_Comm comm)
    {
      if (const int s = Utilities::MPI::max(interrupt_signal(), comm))
        throw Interrupted(s);
    }
  } // namespace

  class WellboreProblem
  {
  public:
    explicit WellboreProblem(const WellboreParameters &p);
    WellboreResult run();

  private:
    void make_grid();
    void setup_system();
    void setup_gauss_points();
    /// Assembles tangent (if wanted) and residual for displacement u; updates the
    /// trial state of every Gauss point. Returns the residual norm.
    double assemble(double lambda, bool with_matrix);
    void   solve_linear(TrilinosWrappers::MPI::Vector &du);
    bool   solve_load_step(double lambda, unsigned &iterations);
    void   commit_gauss_points();
    void   rollback_gauss_points();

    Tensor<1, dim> wall_traction(const Point<dim> &x, double lambda) const;
    Tensor<1, dim> outer_traction(const Point<dim> &x, double lambda) const;
    double         effective_wall_pressure(double lambda) const;

    LoadStepRecord measure_wall(double lambda) const;
    std::vector<ProfilePoint> gather_profile(types::boundary_id line) const;
    double plastic_radius_from_profile(const std::vector<ProfilePoint> &prof) const;
    double yield_function(const Mandel6 &s) const;
    void   compute_reference_error(WellboreResult &res) const;
    void   write_vtu(unsigned step, double lambda, WellboreResult &res);
    void   write_csv(const WellboreResult &res) const;
    void   write_checkpoint(double lambda, double d_lambda, unsigned step, const WellboreResult &res) const;
    unsigned newest_complete_checkpoint() const;
    void   read_checkpoint(double &lambda, double &d_lambda, unsigned &step, WellboreResult &res);
    void   write_pvd() const;

    const WellboreParameters &prm;
    MPI_Comm                  comm;
    const unsigned            rank;
    ConditionalOStream        pcerr;

    parallel::distributed::Triangulation<dim> triangulation;
    LogPolarManifold                          manifold;
    FESystem<dim>                             fe;
    MappingQ<dim>                             mapping;
    DoFHandler<dim>                           dof_handler;
    QGauss<dim>                               quadrature;
    QGauss<dim - 1>                           face_quadrature;

    IndexSet                      locally_owned, locally_relevant;
    AffineConstraints<double>     constraints;
    TrilinosWrappers::SparseMatrix system_matrix;
    TrilinosWrappers::MPI::Vector  system_rhs;
    TrilinosWrappers::MPI::Vector  u_owned, u_committed_owned;  // displacement from in situ
    TrilinosWrappers::MPI::Vector  du_ghost;                     // u − u_committed, ghosted

    CellDataStorage<typename Triangulation<dim>::cell_iterator, GaussPoint> gauss_points;

    Mandel6 sigma0;      // in-situ effective stress, tension positive
    double  force_scale; // ‖F‖ of the in-situ wall traction, for the Newton test
    std::vector<std::pair<double, std::string>> pvd_records;
    std::vector<double> vtu_steps; // (step, λ) of every VTU written, for checkpoints
    std::string run_id;            // one per process run: a checkpoint set shares it
    std::vector<double> residual_history; // of the last load step
  };

  WellboreProblem::WellboreProblem(const WellboreParameters &p)
    : prm(p)
    , comm(MPI_COMM_WORLD)
    , rank(Utilities::MPI::this_mpi_process(MPI_COMM_WORLD))
    , pcerr(std::cerr, rank == 0 && p.verbose)
    , triangulation(MPI_COMM_WORLD)
    , fe(FE_Q<dim>(p.fe_degree), dim)
    , mapping(p.fe_degree)
    , dof_handler(triangulation)
    , quadrature(p.fe_degree + 1)
    , face_quadrature(p.fe_degree + 1)
  {
    // In-situ effective stress; σzz from plane-strain loading, ν(σxx + σyy).
    sigma0    = Mandel6::Zero();
    sigma0[0] = -(p.sigma_H - p.pore_pressure);
    sigma0[1] = -(p.sigma_h - p.pore_pressure);
    sigma0[2] = p.material.nu * (sigma0[0] + sigma0[1]);
    std::ostringstream id;
    id << std::hex << std::random_device{}() << '-' << std::chrono::system_clock::now().time_since_epoch().count();
    run_id = Utilities::MPI::broadcast(comm, id.str(), 0);
  }

  // ----- mesh -----------------------------------------------------------------

  void WellboreProblem::make_grid()
  {
    // A coarse (ln r, θ) rectangle with cells of aspect ratio ~1, mapped to the
    // quarter annulus, then refined on the log-polar manifold.
    const double   a = prm.inner_radius, R = prm.inner_radius * prm.outer_radius_ratio;
    const double   dtheta = 0.5 * M_PI / prm.angular_cells;
    const unsigned n_r    = std::max(1u, unsigned(std::lround(std::log(R / a) / dtheta)));
    Triangulation<dim> coarse;
    GridGenerator::subdivided_hyper_rectangle(coarse, {n_r, prm.angular_cells},
                                              Point<dim>(std::log(a), 0.0),
                                              Point<dim>(std::log(R), 0.5 * M_PI), true);
    GridTools::transform([this](const Point<dim> &c) { return manifold.push_forward(c); }, coarse);
    triangulation.copy_triangulation(coarse);
    triangulation.set_all_manifold_ids(0);
    triangulation.set_manifold(0, manifold);
    triangulation.refine_global(prm.global_refinements);
  }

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
    VectorTools::interpolate_boundary_values(mapping, dof_handler, theta0_id,
                                             Functions::ZeroFunction<dim>(dim), constraints,
                                             fe.component_mask(uy));
    VectorTools::interpolate_boundary_values(mapping, dof_handler, theta90_id,
                                             Functions::ZeroFunction<dim>(dim), constraints,
                                             fe.component_mask(ux));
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

  void WellboreProblem::setup_gauss_points()
  {
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          gauss_points.initialize(cell, quadrature.size());
          const double h = std::sqrt(cell->measure());
          for (auto &gp : gauss_points.get_data(cell))
            gp->model = make_material_point(prm.material, sigma0, h);
        }
  }

  // ----- loading --------------------------------------------------------------

  double WellboreProblem::effective_wall_pressure(double lambda) const
  {
    const double p_insitu = 0.5 * (prm.sigma_H + prm.sigma_h) - prm.pore_pressure;
    return (1 - lambda) * p_insitu + lambda * (prm.mud_pressure - prm.pore_pressure);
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
    // Exact infinite-medium traction at the current wall pressure.
    const double r = x.norm(), theta = std::atan2(x[1], x[0]);
    const double SH = -sigma0[0], Sh = -sigma0[1], pw = effective_wall_pressure(lambda);
    PolarSolution s;
    if (prm.material.model == "elastic")
      s = kirsch_solution(r, theta, prm.inner_radius, SH, Sh, pw, prm.material.E, prm.material.nu);
    else
      s = MohrCoulombCavity(prm.inner_radius, SH, pw, prm.material.E, prm.material.nu,
                            prm.material.c, prm.material.phi, prm.material.psi)
            .at(r);
    return cartesian_tension(s, theta) * n;
  }

  // ----- Newton ---------------------------------------------------------------

  double WellboreProblem::assemble(double lambda, bool with_matrix)
  {
    if (with_matrix)
      system_matrix = 0;
    system_rhs = 0;

    FEValues<dim>     fe_values(mapping, fe, quadrature,
                            update_gradients | update_JxW_values | update_quadrature_points);
    FEFaceValues<dim> fe_face(mapping, fe, face_quadrature,
                              update_values | update_quadrature_points | update_JxW_values);
    const unsigned    dofs_per_cell = fe.n_dofs_per_cell(), n_q = quadrature.size();
    FullMatrix<double> cell_matrix(dofs_per_cell, dofs_per_cell);
    Vector<double>     cell_rhs(dofs_per_cell);
    std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
    std::vector<SymmetricTensor<2, dim>> d_strain(n_q);
    std::vector<Eigen::Vector3d>         B(dofs_per_cell), CB(dofs_per_cell); // ε(φ_i) as (xx, yy, √2 xy)
    const FEValuesExtractors::Vector     disp(0);

    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fe_values.reinit(cell);
        cell_matrix = 0;
        cell_rhs    = 0;
        fe_values[disp].get_function_symmetric_gradients(du_ghost, d_strain);
        const auto gps = gauss_points.get_data(cell);
        for (unsigned q = 0; q < n_q; ++q)
          {
            const MaterialResponse resp = gps[q]->model->update(to_mandel(d_strain[q]));
            Eigen::Vector3d        s;
            Eigen::Matrix3d        C;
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
                B[i] = Eigen::Vector3d(e[0][0], e[1][1], std::sqrt(2.0) * e[0][1]);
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
        for (const auto &face : cell->face_iterators())
          {
            if (!face->at_boundary() || (face->boundary_id() != wall_id && face->boundary_id() != outer_id))
              continue;
            fe_face.reinit(cell, face);
            for (unsigned q = 0; q < face_quadrature.size(); ++q)
              {
                const Point<dim>     &x = fe_face.quadrature_point(q);
                const Tensor<1, dim> t = face->boundary_id() == wall_id ? wall_traction(x, lambda)
                                                                        : outer_traction(x, lambda);
                for (unsigned i = 0; i < dofs_per_cell; ++i)
                  {
                    const unsigned comp = fe.system_to_component_index(i).first;
                    cell_rhs(i) += t[comp] * fe_face.shape_value(i, q) * fe_face.JxW(q);
                  }
              }
          }
        cell->get_dof_indices(dof_indices);
        if (with_matrix)
          constraints.distribute_local_to_global(cell_matrix, cell_rhs, dof_indices, system_matrix,
                                                 system_rhs);
        else
          constraints.distribute_local_to_global(cell_rhs, dof_indices, system_rhs);
      }
    if (with_matrix)
      system_matrix.compress(VectorOperation::add);
    system_rhs.compress(VectorOperation::add);
    return system_rhs.l2_norm();
  }

  void WellboreProblem::solve_linear(TrilinosWrappers::MPI::Vector &du)
  {
    if (prm.linear_solver == "direct")
      {
        SolverControl                                  control(1, 0);
        TrilinosWrappers::SolverDirect::AdditionalData data(false, "Amesos_Klu");
        TrilinosWrappers::SolverDirect                 solver(control, data);
        solver.solve(system_matrix, du, system_rhs);
      }
    else
      {
        // GMRES, since the tangent is unsymmetric for non-associated flow; AMG on
        // the (elliptic) displacement block. The tolerance keeps Newton's quadratic
        // convergence down to the Newton tolerance.
        SolverControl control(2000, 1e-3 * prm.newton_tolerance * force_scale);
        TrilinosWrappers::PreconditionAMG                 amg;
        TrilinosWrappers::PreconditionAMG::AdditionalData data;
        data.elliptic              = true;
        data.higher_order_elements = prm.fe_degree > 1;
        amg.initialize(system_matrix, data);
        // Right preconditioning: the stopping test then sees the true residual.
        SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData gmres_data(100, true);
        SolverGMRES<TrilinosWrappers::MPI::Vector>                 gmres(control, gmres_data);
        gmres.solve(system_matrix, du, system_rhs, amg);
      }
    constraints.distribute(du);
  }

  bool WellboreProblem::solve_load_step(double lambda, unsigned &iterations)
  {
    // Newton–Raphson from the committed state. Each update δu is damped by a
    // backtracking line search on ‖R‖ (α = 1, ½, ¼, ...): while the set of
    // yielding points still changes, full steps can overshoot; near the solution
    // α = 1 is accepted and convergence is quadratic.
    TrilinosWrappers::MPI::Vector du(locally_owned, comm), u_start(locally_owned, comm);
    const double                  tol = prm.newton_tolerance * force_scale;
    auto set_trial = [&](const TrilinosWrappers::MPI::Vector &u) {
      TrilinosWrappers::MPI::Vector diff(u);
      diff -= u_committed_owned;
      du_ghost = diff;
    };
    set_trial(u_owned);
    double res = assemble(lambda, true);
    residual_history.clear();
    for (iterations = 0;; ++iterations)
      {
        residual_history.push_back(res / force_scale);
        if (std::getenv("MHBS_NEWTON_TRACE"))
          pcerr << "  newton " << iterations << " |R|/|F| " << res / force_scale << "\n";
        if (!std::isfinite(res))
          return false;
        if (res <= tol)
          return true;
        if (iterations == prm.max_newton_iterations)
          return false;
        throw_if_interrupted(comm);
        du = 0;
        // A singular tangent (e.g. many apex returns) counts as a failed step:
        // the load step is cut back rather than aborting the run.
        int ok = 1;
        try
          {
            solve_linear(du);
          }
        catch (const std::exception &)
          {
            ok = 0;
          }
        if (Utilities::MPI::min(ok, comm) == 0)
          return false;
        // Full step first, assembled with its tangent (the usual case costs nothing
        // extra); on a tenfold increase of ‖R‖ halve α with residual-only assemblies.
        u_start = u_owned;
        u_owned.add(1.0, du);
        set_trial(u_owned);
        const double full = assemble(lambda, true);
        if (std::isfinite(full) && full < 10 * res) // non-monotone: the active set may still move
          {
            res = full;
            continue;
          }
        double best = full, best_alpha = 1.0;
        for (double alpha = 0.5; alpha > 0.05; alpha *= 0.5)
          {
            u_owned = u_start;
            u_owned.add(alpha, du);
            set_trial(u_owned);
            const double r = assemble(lambda, false);
            if (std::isfinite(r) && (r < best || !std::isfinite(best)))
              best = r, best_alpha = alpha;
            if (r < res)
              break;
          }
        u_owned = u_start;
        u_owned.add(best_alpha, du);
        set_trial(u_owned);
        res = assemble(lambda, true); // tangent at the accepted point
      }
  }

  void WellboreProblem::commit_gauss_points()
  {
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        for (auto &gp : gauss_points.get_data(cell))
          gp->model->commit();
  }

  void WellboreProblem::rollback_gauss_points()
  {
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        for (auto &gp : gauss_points.get_data(cell))
          gp->model->rollback();
  }

  // ----- measurements ---------------------------------------------------------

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
    double sums[6] = {0, 0, 0, 0, 0, 0}; // ∫u_r, ∫ds, u_x(θ=0), count, u_y(θ=90), count
    const double a = prm.inner_radius;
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
    r.lambda         = lambda;
    r.mud_pressure   = effective_wall_pressure(lambda) + prm.pore_pressure;
    r.wall_closure   = sums[0] / sums[1];
    r.wall_closure_x = sums[3] > 0 ? sums[2] / sums[3] : 0;
    r.wall_closure_y = sums[5] > 0 ? sums[4] / sums[5] : 0;
    unsigned yielding = 0;
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto &gp : gauss_points.get_data(cell))
          yielding += gp->model->yielding() ? 1 : 0;
    r.yielding_points = Utilities::MPI::sum(yielding, comm);
    return r;
  }

  double WellboreProblem::yield_function(const Mandel6 &s) const
  {
    // In-plane Mohr–Coulomb margin, f = 2τ − 2σm sinφ − 2c cosφ with σm, τ the centre
    // (compression +) and radius of the in-plane Mohr circle, scaled by
    // 2c cosφ + 2σm sinφ. It is the yield function of plane strain as long as σz is
    // the intermediate stress, and smooth in r across the elastic zone.
    const double phi = prm.material.phi * M_PI / 180, c = prm.material.c;
    const double sm  = -0.5 * (s[0] + s[1]);
    const double tau = std::hypot(0.5 * (s[0] - s[1]), s[5] / std::sqrt(2.0));
    const double ref = 2 * c * std::cos(phi) + 2 * sm * std::sin(phi);
    return (2 * tau - 2 * sm * std::sin(phi) - 2 * c * std::cos(phi)) / (ref > 0 ? ref : 1.0);
  }

  std::vector<ProfilePoint> WellboreProblem::gather_profile(types::boundary_id line) const
  {
    // The row of Gauss points closest to a symmetry line, in cells touching it.
    FEValues<dim>             fe_values(mapping, fe, quadrature, update_quadrature_points);
    std::vector<double>       local;
    const double              theta_line = line == theta0_id ? 0.0 : 0.5 * M_PI;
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
        const auto gps = gauss_points.get_data(cell);
        double     dmin = 1e300;
        for (unsigned q = 0; q < quadrature.size(); ++q)
          {
            const Point<dim> &x = fe_values.quadrature_point(q);
            dmin = std::min(dmin, std::abs(std::atan2(x[1], x[0]) - theta_line));
          }
        for (unsigned q = 0; q < quadrature.size(); ++q)
          {
            const Point<dim> &x     = fe_values.quadrature_point(q);
            const double      theta = std::atan2(x[1], x[0]);
            if (std::abs(theta - theta_line) > dmin + 1e-12)
              continue;
            const Mandel6       s = gps[q]->model->committed_stress();
            const PolarSolution p = polar_compression(s, theta);
            local.insert(local.end(), {x.norm(), theta, p.sigma_r, p.sigma_theta, p.tau_r_theta,
                                       p.sigma_z, gps[q]->model->equivalent_plastic_strain(),
                                       yield_function(s), gps[q]->model->yielding() ? 1.0 : 0.0,
                                       cell->center().norm()});
          }
      }
    // Gather to every rank (small) so that all ranks agree on the plastic radius.
    const auto all = Utilities::MPI::all_gather(comm, local);
    std::vector<ProfilePoint> prof;
    for (const auto &v : all)
      for (std::size_t i = 0; i + 10 <= v.size(); i += 10)
        prof.push_back({v[i], v[i + 1], v[i + 2], v[i + 3], v[i + 4], v[i + 5], v[i + 6], v[i + 7],
                        int(v[i + 8]), v[i + 9]});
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
        S[0] += 1, S[1] += x, S[2] += x * x, S[3] += prof[i].yield_value, S[4] += x * prof[i].yield_value;
      }
    const double det = S[0] * S[2] - S[1] * S[1];
    const double B   = (S[0] * S[4] - S[1] * S[3]) / det, A = (S[3] - B * S[1]) / S[0];
    if (!(A < 0) || !(B > 0))
      return prof[last].r;
    return std::clamp(std::sqrt(-B / A), prof[last].r, prof[first].r);
  }

  void WellboreProblem::compute_reference_error(WellboreResult &res) const
  {
    ReferenceError &ref = res.reference;
    if (!res.complete) // the closed forms describe the end of the drawdown
      return;
    const bool      isotropic = std::abs(prm.sigma_H - prm.sigma_h) <= 1e-12 * std::abs(prm.sigma_H);
    const double    SH = -sigma0[0], Sh = -sigma0[1], pw = effective_wall_pressure(res.steps.back().lambda);
    const double    a = prm.inner_radius;
    std::function<PolarSolution(double, double)> exact;
    if (prm.material.model == "elastic")
      {
        ref.name = "kirsch";
        exact    = [&](double r, double t) { return kirsch_solution(r, t, a, SH, Sh, pw, prm.material.E, prm.material.nu); };
        ref.plastic_radius_exact = a;
      }
    else if (prm.material.model == "mohr_coulomb" && isotropic && prm.material.softening_modulus == 0)
      {
        ref.name = "mohr_coulomb_cavity";
        const MohrCoulombCavity cav(a, SH, pw, prm.material.E, prm.material.nu, prm.material.c,
                                    prm.material.phi, prm.material.psi);
        exact                    = [cav](double r, double) { return cav.at(r); };
        ref.plastic_radius_exact = cav.plastic_radius();
      }
    else
      return;
    ref.available = true;
    // The closed forms are for an infinite medium: with the in-situ outer traction
    // the finite domain adds an O((a/R)²) error, which the error then includes.
    // The cos 2θ part of u_r averages out over the quarter wall: the mean closure
    // is the isotropic part, u_r at θ = 45°.
    ref.wall_closure_exact      = -exact(a, 0.25 * M_PI).u_r;
    ref.error_wall_displacement = std::abs(res.steps.back().wall_closure - ref.wall_closure_exact) /
                                  std::abs(ref.wall_closure_exact);
    ref.error_plastic_radius =
      std::abs(res.plastic_radius - ref.plastic_radius_exact) / ref.plastic_radius_exact;

    // L2 errors of stress (relative to the stress change) and displacement.
    TrilinosWrappers::MPI::Vector u_ghost(locally_owned, locally_relevant, comm);
    u_ghost = u_owned;
    FEValues<dim> fe_values(mapping, fe, quadrature, update_values | update_quadrature_points | update_JxW_values);
    std::vector<Tensor<1, dim>>      u_q(quadrature.size());
    const FEValuesExtractors::Vector disp(0);
    double e[4] = {0, 0, 0, 0}; // ∫|Δσ_err|², ∫|σ−σ0|², ∫|Δu|², ∫|u|²
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values[disp].get_function_values(u_ghost, u_q);
          const auto gps = gauss_points.get_data(cell);
          for (unsigned q = 0; q < quadrature.size(); ++q)
            {
              const Point<dim> &x = fe_values.quadrature_point(q);
              const double      r = x.norm(), t = std::atan2(x[1], x[0]);
              const PolarSolution ex = exact(r, t);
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

  // ----- output ---------------------------------------------------------------

  void WellboreProblem::write_vtu(unsigned step, double lambda, WellboreResult &res)
  {
    if (prm.output_directory.empty())
      return;
    TrilinosWrappers::MPI::Vector u_ghost(locally_owned, locally_relevant, comm);
    u_ghost = u_owned;
    // Cell averages of the Gauss-point fields (compression-positive stress).
    const unsigned n = triangulation.n_active_cells();
    Vector<float>  sxx(n), syy(n), sxy(n), szz(n), eps_p(n), plastic(n), model(n), subdomain(n);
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
            }
          model[i]     = model_id(gps[0]->model->model_name());
          subdomain[i] = triangulation.locally_owned_subdomain();
        }
    DataOut<dim> data_out;
    data_out.attach_dof_handler(dof_handler);
    const std::vector<std::string> names(dim, "displacement");
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> interp(
      dim, DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(u_ghost, names, DataOut<dim>::type_dof_data, interp);
    data_out.add_data_vector(sxx, "stress_xx");
    data_out.add_data_vector(syy, "stress_yy");
    data_out.add_data_vector(sxy, "stress_xy");
    data_out.add_data_vector(szz, "stress_zz");
    data_out.add_data_vector(eps_p, "equivalent_plastic_strain");
    data_out.add_data_vector(plastic, "plastic_fraction");
    data_out.add_data_vector(model, "material_model");
    data_out.add_data_vector(subdomain, "subdomain");
    data_out.build_patches(mapping, prm.fe_degree, DataOut<dim>::curved_inner_cells);
    const std::string pvtu = data_out.write_vtu_with_pvtu_record(prm.output_directory + "/", "wellbore", step, comm, 4);
    pvd_records.emplace_back(lambda, pvtu);
    vtu_steps.insert(vtu_steps.end(), {double(step), lambda});
    write_pvd();
    if (rank == 0)
      res.files.push_back(pvtu);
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
           "closure_theta90[m],newton_iterations[-],yielding_gauss_points[-]\n";
      w << std::setprecision(10);
      for (const auto &s : res.steps)
        w << s.lambda << ',' << s.mud_pressure << ',' << s.mud_pressure - prm.pore_pressure << ','
          << s.wall_closure << ',' << s.wall_closure_x << ',' << s.wall_closure_y << ','
          << s.newton_iterations << ',' << s.yielding_points << '\n';
      check(w, prm.output_directory + "/wall.csv");
      std::ofstream f(prm.output_directory + "/profile.csv");
      f << "# radial profiles at the final load step, Gauss points next to the symmetry lines;"
           " effective stresses, compression positive\n"
        << "line[deg],r[m],theta[rad],sigma_r[Pa],sigma_theta[Pa],tau_r_theta[Pa],sigma_z[Pa],"
           "equivalent_plastic_strain[-],yield_margin[-],yielding[-]\n";
      f << std::setprecision(10);
      for (const auto *prof : {&p0, &p90})
        for (const auto &p : *prof)
          f << (prof == &p0 ? 0 : 90) << ',' << p.r << ',' << p.theta << ',' << p.sigma_r << ','
            << p.sigma_theta << ',' << p.tau << ',' << p.sigma_z << ',' << p.eps_p << ','
            << p.yield_value << ',' << p.yielding << '\n';
      check(f, prm.output_directory + "/profile.csv");
    });
  }

  // ----- checkpoint / restart -----------------------------------------------
  //
  // A checkpoint is a set of files checkpoint.<step>.<rank>.h5, one per rank:
  // its displacement entries (in the order of its locally owned dofs), the
  // committed state of its Gauss points (in cell order), the load-step history,
  // the VTU steps written, and the run's identity and problem parameters. Each
  // file is written under a temporary name and renamed; the previous set is
  // removed only once every rank holds the new one, so that a crash at any
  // moment leaves at least one complete set.

  namespace
  {
    constexpr int    record_size       = 7; // λ, mud pressure, closure mean/θ0/θ90, Newton, yielding
    constexpr double checkpoint_format = 2; // 2: step-numbered sets, run id, parameters, VTU steps

    std::string checkpoint_name(const std::string &dir, unsigned step, unsigned rank)
    {
      return dir + "/checkpoint." + Utilities::int_to_string(step, 6) + "." + std::to_string(rank) + ".h5";
    }

    /// (step, rank) of a file name checkpoint.<step>.<rank>.h5; false for other names.
    bool parse_checkpoint_name(const std::string &name, unsigned &step, unsigned &rank)
    {
      unsigned long s = 0, r = 0;
      int           n = 0;
      if (std::sscanf(name.c_str(), "checkpoint.%lu.%lu.h5%n", &s, &r, &n) != 2 || std::size_t(n) != name.size())
        return false;
      step = unsigned(s), rank = unsigned(r);
      return true;
    }

    std::string vtu_stem(unsigned step) { return "wellbore_" + Utilities::int_to_string(step, 4); }

    std::string join_parameters(const std::vector<std::pair<std::string, std::string>> &p)
    {
      std::string s;
      for (const auto &[k, v] : p)
        s += k + "=" + v + "\n";
      return s;
    }
  } // namespace

  void WellboreProblem::write_checkpoint(double lambda, double d_lambda, unsigned step,
                                         const WellboreResult &res) const
  {
    if (prm.output_directory.empty())
      return;
    std::vector<double> u, gp, steps;
    for (const auto i : locally_owned)
      u.push_back(u_committed_owned[i]);
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto &g : gauss_points.get_data(cell))
          g->model->save_state(gp);
    for (const auto &r : res.steps)
      steps.insert(steps.end(), {r.lambda, r.mud_pressure, r.wall_closure, r.wall_closure_x, r.wall_closure_y,
                                 double(r.newton_iterations), double(r.yielding_points)});
    const std::string name = checkpoint_name(prm.output_directory, step, rank);
    collectively(comm, [&] {
      {
        Hdf5File f(name + ".part", Hdf5File::Mode::write);
        f.set_attribute("format", checkpoint_format);
        f.set_text_attribute("run_id", run_id);
        f.set_text_attribute("parameters", join_parameters(prm.problem_parameters));
        f.set_attribute("ranks", Utilities::MPI::n_mpi_processes(comm));
        f.set_attribute("dofs", dof_handler.n_dofs());
        f.set_attribute("cells", triangulation.n_global_active_cells());
        f.set_attribute("step", step);
        f.set_attribute("lambda", lambda);
        f.set_attribute("d_lambda", d_lambda);
        f.set_attribute("cutbacks", res.cutbacks);
        f.set_attribute("newton_iterations", res.total_newton_iterations);
        f.write("displacement", u);
        f.write("gauss_point_states", gp);
        f.write("load_steps", steps);
        f.write("vtu_steps", vtu_steps);
      }
      if (std::rename((name + ".part").c_str(), name.c_str()) != 0)
        throw InputError("cannot write the checkpoint '" + name + "': " + std::strerror(errno));
    });
    // Every rank holds the new set (collectively() synchronised): drop this rank's older ones.
    std::error_code ec;
    for (const auto &e : std::filesystem::directory_iterator(prm.output_directory, ec))
      {
        unsigned s = 0, r = 0;
        if (parse_checkpoint_name(e.path().filename().string(), s, r) && r == rank && s != step)
          std::filesystem::remove(e.path(), ec);
      }
  }

  unsigned WellboreProblem::newest_complete_checkpoint() const
  {
    // Rank 0 lists the directory: the newest step for which every rank's file exists.
    const unsigned n_ranks = Utilities::MPI::n_mpi_processes(comm);
    long           chosen  = -1;
    collectively(comm, [&] {
      if (rank != 0)
        return;
      std::error_code ec;
      if (!std::filesystem::is_directory(prm.restart_directory, ec))
        throw InputError("restart/directory", prm.restart_directory, "is not a directory; allowed: an earlier wellbore output");
      std::map<unsigned, std::vector<unsigned>> ranks_of_step;
      for (const auto &e : std::filesystem::directory_iterator(prm.restart_directory, ec))
        {
          unsigned s = 0, r = 0;
          if (parse_checkpoint_name(e.path().filename().string(), s, r))
            ranks_of_step[s].push_back(r);
        }
      for (auto it = ranks_of_step.rbegin(); it != ranks_of_step.rend() && chosen < 0; ++it)
        {
          std::vector<unsigned> &r = it->second;
          std::sort(r.begin(), r.end());
          const bool complete = r.size() == n_ranks && r.back() == n_ranks - 1;
          if (complete)
            chosen = it->first;
          else if (!r.empty() && r.back() >= n_ranks)
            throw InputError("restart/directory", prm.restart_directory,
                             "its checkpoint was written by " + std::to_string(r.back() + 1) +
                               " or more ranks; allowed: the same mpirun -np as the run that wrote it (" +
                               std::to_string(n_ranks) + " now)");
        }
      if (chosen < 0)
        throw InputError("restart/directory", prm.restart_directory,
                         ranks_of_step.empty() ? "holds no checkpoint; allowed: an output written with output/checkpoint_interval > 0"
                                               : "holds no complete checkpoint set for " + std::to_string(n_ranks) +
                                                   " rank(s); allowed: the same mpirun -np as the run that wrote it");
    });
    return unsigned(Utilities::MPI::broadcast(comm, chosen, 0));
  }

  void WellboreProblem::read_checkpoint(double &lambda, double &d_lambda, unsigned &step, WellboreResult &res)
  {
    const unsigned    chosen = newest_complete_checkpoint();
    const std::string dir    = prm.restart_directory;
    std::string       their_run;
    auto refuse = [&](const std::string &why) { throw InputError("restart/directory", dir, why); };
    collectively(comm, [&] {
      const std::string name = checkpoint_name(dir, chosen, rank);
      const Hdf5File    f(name, Hdf5File::Mode::read);
      if (!f.has_attribute("format") || f.attribute("format") != checkpoint_format)
        refuse("its checkpoint is of an older format; allowed: a checkpoint of this mhbs version");
      const double ranks = f.attribute("ranks"), dofs = f.attribute("dofs");
      if (ranks != Utilities::MPI::n_mpi_processes(comm) || dofs != dof_handler.n_dofs())
        refuse("its checkpoint has " + std::to_string(long(dofs)) + " dofs on " + std::to_string(long(ranks)) +
               " ranks; allowed: the same mesh parameters and mpirun -np as the run that wrote it");
      if (f.attribute("step") != chosen)
        refuse("the checkpoint file " + name + " holds another step; allowed: files written by mhbs");
      // The problem must be the one the checkpoint belongs to.
      std::map<std::string, std::string> theirs;
      std::istringstream                 lines(f.text_attribute("parameters"));
      for (std::string line; std::getline(lines, line);)
        if (const auto eq = line.find('='); eq != std::string::npos)
          theirs[line.substr(0, eq)] = line.substr(eq + 1);
      for (const auto &[key, value] : prm.problem_parameters)
        {
          const auto it = theirs.find(key);
          if (it == theirs.end() || it->second != value)
            throw InputError(key, value,
                             "the checkpoint in " + dir + " was written with " + key + " = " +
                               (it == theirs.end() ? "(not set)" : it->second) +
                               "; a restart continues the same problem: allowed to change are " +
                               prm.restart_may_change);
        }
      their_run = f.text_attribute("run_id");
      step      = unsigned(f.attribute("step"));
      lambda    = f.attribute("lambda");
      d_lambda  = f.attribute("d_lambda");
      res.cutbacks                = unsigned(f.attribute("cutbacks"));
      res.total_newton_iterations = unsigned(f.attribute("newton_iterations"));
      const auto u = f.read("displacement"), gp = f.read("gauss_point_states"), steps = f.read("load_steps");
      vtu_steps    = f.read("vtu_steps");
      if (u.size() != locally_owned.n_elements())
        refuse("its checkpoint does not match this rank's mesh part; allowed: the same mesh and -np");
      std::size_t k = 0;
      for (const auto i : locally_owned)
        u_owned[i] = u[k++];
      const double *in  = gp.data();
      const double *end = gp.data() + gp.size();
      for (const auto &cell : triangulation.active_cell_iterators())
        if (cell->is_locally_owned())
          for (auto &g : gauss_points.get_data(cell))
            {
              if (in >= end)
                refuse("its Gauss-point states do not match material/model; allowed: the same model");
              in = g->model->restore_state(in);
            }
      if (in != end)
        refuse("its Gauss-point states do not match material/model; allowed: the same model");
      for (std::size_t i = 0; i + record_size <= steps.size(); i += record_size)
        {
          LoadStepRecord r;
          r.lambda = steps[i], r.mud_pressure = steps[i + 1], r.wall_closure = steps[i + 2];
          r.wall_closure_x = steps[i + 3], r.wall_closure_y = steps[i + 4];
          r.newton_iterations = unsigned(steps[i + 5]), r.yielding_points = unsigned(steps[i + 6]);
          res.steps.push_back(r);
        }
    });
    // A set is one run's: every rank's file must carry the same run identity.
    for (const auto &id : Utilities::MPI::all_gather(comm, their_run))
      if (id != their_run)
        refuse("its checkpoint files of step " + std::to_string(chosen) +
               " come from different runs; allowed: one run's complete set");
    u_owned.compress(VectorOperation::insert);
    u_committed_owned = u_owned;

    // The output is whole: the restarted run lists (and, from another directory,
    // copies) the VTU files of the steps before the checkpoint.
    pvd_records.clear();
    for (std::size_t i = 0; i + 1 < vtu_steps.size(); i += 2)
      pvd_records.emplace_back(vtu_steps[i + 1], vtu_stem(unsigned(vtu_steps[i])) + ".pvtu");
    namespace fs = std::filesystem;
    std::error_code ec;
    collectively(comm, [&] {
      if (rank != 0 || prm.output_directory.empty() || fs::equivalent(dir, prm.output_directory, ec))
        return;
      for (const auto &e : fs::directory_iterator(dir, ec))
        {
          const std::string n = e.path().filename().string();
          for (const auto &rec : pvd_records)
            if (n.rfind(rec.second.substr(0, rec.second.size() - 4), 0) == 0) // "wellbore_NNNN."
              {
                fs::copy_file(e.path(), prm.output_directory + "/" + n, fs::copy_options::overwrite_existing, ec);
                if (ec)
                  throw InputError("cannot copy " + e.path().string() + " into the output: " + ec.message());
              }
        }
    });
    write_pvd();
    if (rank == 0)
      for (const auto &rec : pvd_records)
        res.files.push_back(rec.second);
  }

  // ----- driver ---------------------------------------------------------------

  WellboreResult WellboreProblem::run()
  {
    Timer          timer(comm, true);
    WellboreResult res;
    make_grid();
    setup_system();
    setup_gauss_points();
    res.n_cells        = triangulation.n_global_active_cells();
    res.n_dofs         = dof_handler.n_dofs();
    res.n_gauss_points = res.n_cells * quadrature.size();

    // Newton's force scale: the norm of the whole drawdown's load vector, which is
    // the residual R(u = 0, λ = 1) since σ0 balances the in-situ tractions.
    du_ghost    = 0;
    force_scale = assemble(1.0, false);
    rollback_gauss_points();
    force_scale = std::max(force_scale, 1e-12 * std::abs(sigma0[0]) * prm.inner_radius);
    double   lambda = 0, d_lambda = 1.0 / prm.load_steps;
    unsigned step   = 0;
    if (!prm.restart_directory.empty())
      read_checkpoint(lambda, d_lambda, step, res); // before any output: a refusal is the only line
    pcerr << "wellbore: " << res.n_cells << " cells, " << res.n_dofs << " dofs, "
          << Utilities::MPI::n_mpi_processes(comm) << " rank(s), model " << prm.material.model << "\n";
    if (prm.restart_directory.empty())
      {
        res.steps.push_back(measure_wall(0.0));
        write_vtu(step, 0.0, res);
      }
    else
      pcerr << "wellbore: restarted from " << prm.restart_directory << " at step " << step << ", lambda "
            << lambda << "\n";
    unsigned steps_this_run = 0;
    long     checkpointed_step = -1; // by this run, into its own output
    while (lambda < 1.0 - 1e-12)
      {
        throw_if_interrupted(comm);
        if (prm.stop_after_steps > 0 && steps_this_run == prm.stop_after_steps)
          {
            res.complete = false;
            pcerr << "wellbore: stopping after " << steps_this_run << " steps as asked; restart from the checkpoint\n";
            break;
          }
        const double target = std::min(1.0, lambda + d_lambda);
        unsigned     its    = 0;
        if (solve_load_step(target, its))
          {
            commit_gauss_points();
            u_committed_owned = u_owned;
            lambda            = target;
            ++step;
            LoadStepRecord rec    = measure_wall(lambda);
            rec.newton_iterations = its;
            rec.residuals         = residual_history;
            res.total_newton_iterations += its;
            res.steps.push_back(rec);
            ++steps_this_run;
            const bool last = lambda >= 1.0 - 1e-12;
            if (last || (prm.vtu_interval > 0 && step % prm.vtu_interval == 0))
              write_vtu(step, lambda, res);
            if (prm.checkpoint_interval > 0 &&
                (step % prm.checkpoint_interval == 0 || last || steps_this_run == prm.stop_after_steps))
              write_checkpoint(lambda, d_lambda, step, res), checkpointed_step = step;
            const double t = timer.wall_time();
            pcerr << "wellbore: step " << step << "  lambda " << std::setprecision(3) << lambda
                  << "  mud pressure " << rec.mud_pressure / 1e6 << " MPa  closure " << rec.wall_closure * 1e3
                  << " mm  Newton " << its << "  yielding " << rec.yielding_points << "  "
                  << int(100 * lambda) << "%  ETA " << std::setprecision(2) << t * (1 - lambda) / lambda << " s\n";
          }
        else
          {
            rollback_gauss_points();
            u_owned = u_committed_owned;
            if (++res.cutbacks > prm.max_cutbacks)
              throw InputError("wellbore: Newton did not converge at load factor " + to_string_exact(target) +
                               " after " + std::to_string(prm.max_cutbacks) +
                               " cutbacks; allowed: a gentler drawdown (more loading/load_steps), more "
                               "solver/max_cutbacks, or a mud pressure nearer the in-situ stress");
            d_lambda *= 0.5;
            pcerr << "wellbore: no convergence at lambda " << target << ", cutting the step to " << d_lambda << "\n";
          }
      }
    // Every output with checkpoints ends with one, so that it can be continued.
    if (prm.checkpoint_interval > 0 && checkpointed_step != long(step))
      write_checkpoint(lambda, d_lambda, step, res);
    const auto prof0  = gather_profile(theta0_id);
    const auto prof90 = gather_profile(theta90_id);
    res.plastic_radius   = prm.material.model == "elastic" ? prm.inner_radius : plastic_radius_from_profile(prof0);
    res.plastic_radius_y = prm.material.model == "elastic" ? prm.inner_radius : plastic_radius_from_profile(prof90);
    compute_reference_error(res);
    write_csv(res);
    if (!prm.output_directory.empty())
      res.files.insert(res.files.end(), {"wellbore.pvd", "wall.csv", "profile.csv"});
    if (!prm.output_directory.empty() && prm.checkpoint_interval > 0)
      res.files.push_back("checkpoint.<step>.<rank>.h5");
    res.wall_time_s = timer.wall_time();
    return res;
  }

  WellboreResult run_wellbore(const WellboreParameters &p)
  {
    if (!(p.inner_radius > 0))
      throw InputError("geometry/inner_radius", to_string_exact(p.inner_radius), "allowed: > 0 m");
    if (!(p.outer_radius_ratio >= 2))
      throw InputError("geometry/outer_radius_ratio", to_string_exact(p.outer_radius_ratio), "allowed: >= 2");
    if (!(p.sigma_H > p.pore_pressure) || !(p.sigma_h > p.pore_pressure))
      throw InputError("in_situ/sigma_H, sigma_h", to_string_exact(p.sigma_H) + ", " + to_string_exact(p.sigma_h),
                       "allowed: total far-field stresses above the pore pressure " + to_string_exact(p.pore_pressure) + " Pa");
    if (p.outer_boundary != "in_situ" && p.outer_boundary != "exact")
      throw InputError("loading/outer_boundary", p.outer_boundary, "allowed: in_situ|exact");
    if (p.outer_boundary == "exact" && p.material.model != "elastic" && p.sigma_H != p.sigma_h)
      throw InputError("loading/outer_boundary", p.outer_boundary,
                       "the exact Mohr-Coulomb cavity traction needs sigma_H = sigma_h; allowed: in_situ");
    WellboreProblem problem(p);
    return problem.run();
  }
} // namespace mhbs::macro
