// The plane-strain wellbore boundary-value problem (SPEC §7), after deal.II's
// step-40 (p4est + Trilinos), step-42 (Newton on a plasticity model) and step-44
// (a material-update pass separate from assembly). Private header of the files
// in macro/wellbore/, one job each:
//
//   log_polar_mesh.cpp   the quarter annulus, graded toward the wall
//   loading.cpp          wall and outer tractions, the load scale, the closed form
//   material_update.cpp  Gauss points: creation, the parallel update pass, commit
//   assembly.cpp         system setup and assembly from the stored responses
//   newton.cpp           linear solves, Newton–Raphson, the line search
//   postprocess.cpp      wall closure, radial profiles, plastic radius, errors
//   output.cpp           VTU/PVD and CSV files
//   checkpoint.cpp       HDF5 checkpoint sets and restart
//   driver.cpp           run(): load stepping with cutbacks; run_wellbore()
//
// Unknown: the displacement u from the in-situ state. Stress at a Gauss point is
// σ = σ0 + (model response to ε(u)); the in-situ effective stress σ0 is in
// equilibrium with the in-situ tractions, so the load is the change of the wall
// traction from σ0·n to the mud pressure. Equilibrium in weak form:
//     R(u) = ∫ σ(ε(u)) : ε(v) dx − ∫_Γwall t_λ·v ds − ∫_Γout t_out·v ds = 0,
// solved by Newton–Raphson with the tangent of each MaterialPoint.
// Sign convention inside: tension positive; reports are compression positive.
#pragma once

#include "macro/analytic_solutions.h"
#include "macro/mandel.h"
#include "macro/material_factory.h"
#include "macro/wellbore.h"
#include "micro/hdf5_file.h"
#include "micro/input_error.h"
#include "micro/interrupt.h"
#include "micro/numerical_failure.h"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/manifold.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace mhbs::macro::wellbore
{
  using namespace dealii;
  constexpr int dim = 2;

  // Boundary ids of the quarter annulus (from the colorized (ln r, θ) rectangle).
  constexpr types::boundary_id wall_id = 0, outer_id = 1, theta0_id = 2, theta90_id = 3;

  /// Cells refined at midpoints of (ln r, θ): geometric radial grading toward
  /// the wall with exact circles.
  class LogPolarManifold : public ChartManifold<dim, dim, dim>
  {
  public:
    Point<dim>                          pull_back(const Point<dim> &x) const override;
    Point<dim>                          push_forward(const Point<dim> &c) const override;
    DerivativeForm<1, dim, dim>         push_forward_gradient(const Point<dim> &c) const override;
    std::unique_ptr<Manifold<dim, dim>> clone() const override;
  };

  /// A coarse (ln r, θ) rectangle of square-ish cells mapped to a ≤ r ≤ R,
  /// 0 ≤ θ ≤ 90°, refined `refinements` times on `manifold`.
  void make_quarter_annulus(parallel::distributed::Triangulation<dim> &tria, const LogPolarManifold &manifold, double a,
                            double R, unsigned angular_cells, unsigned refinements);

  /// A Gauss point: its model, the strain increment of the current trial state,
  /// and the model's last response, which assembly reads.
  struct GaussPoint
  {
    std::unique_ptr<MaterialPoint> model;
    double                         cell_size = 0; ///< h of its cell (softening regularisation)
    Mandel6                        d_strain  = Mandel6::Zero();
    MaterialResponse               response;
  };

  // ----- deal.II ↔ Mandel (macro/mandel.h has the rest) ----------------------

  inline Mandel6 to_mandel(const SymmetricTensor<2, dim> &e)
  {
    Mandel6 m = Mandel6::Zero();
    m[0] = e[0][0], m[1] = e[1][1], m[5] = std::sqrt(2.0) * e[0][1];
    return m;
  }

  inline Tensor<2, dim> in_plane_stress(const Mandel6 &s)
  {
    Tensor<2, dim> t;
    t[0][0] = s[0], t[1][1] = s[1], t[0][1] = t[1][0] = s[5] / std::sqrt(2.0);
    return t;
  }

  /// Tension-positive Cartesian stress from compression-positive polar components.
  inline Tensor<2, dim> cartesian_tension(const PolarSolution &p, double theta)
  {
    const double   c = std::cos(theta), s = std::sin(theta);
    Tensor<2, dim> t;
    t[0][0] = -(p.sigma_r * c * c + p.sigma_theta * s * s - 2 * p.tau_r_theta * s * c);
    t[1][1] = -(p.sigma_r * s * s + p.sigma_theta * c * c + 2 * p.tau_r_theta * s * c);
    t[0][1] = t[1][0] = -((p.sigma_r - p.sigma_theta) * s * c + p.tau_r_theta * (c * c - s * s));
    return t;
  }

  /// One line of the radial profiles: a Gauss point next to a symmetry line.
  struct ProfilePoint
  {
    double r, theta, sigma_r, sigma_theta, tau, sigma_z, eps_p, yield_margin;
    int    yielding;
    double cell_key; ///< the radius of the cell centre: equal for points of one cell
  };

  /// A point has failed (breakouts, the VTU's failed_fraction) when it yields
  /// now, has yielded (plastic strain), or its RVE has lost more than 5 % of its
  /// prepared bonds.
  inline bool has_failed(const MaterialPoint &m)
  {
    const MaterialDiagnostics d = m.diagnostics();
    return m.yielding() || m.equivalent_plastic_strain() > 0 ||
           (std::isfinite(d.intact_bond_fraction) && d.intact_bond_fraction < d.prepared_intact_bond_fraction - 0.05);
  }

  // ----- MPI: rank-local failures become collective ---------------------------

  /// Runs a rank-local action (file I/O); an error on any rank becomes the same
  /// one-line InputError on every rank (the lowest failing rank's), so that no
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

  /// Ends a pass that stopped at `error` (null: none anywhere). A bad input or
  /// a numerical failure (a model that cannot start) becomes the same one-line
  /// InputError on every rank, as collectively(); any other exception (a bug) is
  /// rethrown with its type at once on its rank: the program reports an
  /// internal error (and aborts the other ranks).
  inline void end_collectively(MPI_Comm comm, const std::exception_ptr &error)
  {
    if (error)
      try
        {
          std::rethrow_exception(error);
        }
      catch (const InputError &)
        {}
      catch (const NumericalFailure &)
        {}
      catch (const Interrupted &)
        {}
    collectively(comm, [&] {
      if (error)
        std::rethrow_exception(error);
    });
  }

  /// A termination signal on any rank stops every rank at the same point.
  inline void throw_if_interrupted(MPI_Comm comm)
  {
    if (const int s = Utilities::MPI::max(interrupt_signal(), comm))
      throw Interrupted(s);
  }

  // ----- the problem ----------------------------------------------------------

  class WellboreProblem
  {
  public:
    explicit WellboreProblem(const WellboreParameters &p);
    WellboreResult run();

  private:
    // driver.cpp
    void initialise(WellboreResult &res, double &lambda, double &d_lambda, unsigned &step);
    void load_stepping(WellboreResult &res, double &lambda, double &d_step, unsigned &step);
    /// loading/mud_pressure reached, or (closure control) loading/closure.
    bool path_complete(const WellboreResult &res, double lambda) const;
    /// Adaptive models: refine_gauss_points_ahead() for a step of `increment` in the controlled quantity.
    void        switch_points_ahead(WellboreResult &res, double increment, unsigned step);
    std::string no_equilibrium_message(double lambda, const std::optional<double> &closure_target) const;
    /// A converged, committed step: its record, VTU, snapshot, checkpoint and progress line.
    void record_step(WellboreResult &res, double lambda, unsigned its, unsigned step, unsigned &steps_this_run,
                     double d_step, long &checkpointed_step, Timer &clock);
    void finish(WellboreResult &res, double lambda, double d_lambda, unsigned step, long checkpointed_step);

    // assembly.cpp
    void setup_system();
    /// Residual (and, with `with_matrix`, the tangent matrix) from the responses
    /// stored by the last update_material_points(). Returns ‖R‖.
    double assemble_system(double lambda, bool with_matrix);

    // material_update.cpp
    void setup_gauss_points();
    /// The strain increment u − u_committed at every Gauss point, then every
    /// point's update (OpenMP over the points of this rank: they are
    /// independent, so the result does not depend on the thread count). False if
    /// any point on any rank failed.
    bool update_material_points(TangentRequest tangent);
    void commit_gauss_points();
    /// MaterialPoint::refine_if_needed() at every point (in parallel); the number
    /// of points that switched, summed over the ranks. Throws the lowest failing
    /// point's InputError on every rank if a finer model cannot start.
    unsigned long refine_gauss_points();
    /// The same with MaterialPoint::refine_ahead(increment_ratio), before a load step.
    unsigned long refine_gauss_points_ahead(double increment_ratio);
    /// `try_switch(model)` at every point in parallel: the switched points, summed over the ranks.
    template <class Switch>
    unsigned long switch_points(Switch &&try_switch);
    /// Points whose model has run a DEM RVE (cost().contact_updates > 0), all ranks.
    unsigned long count_dem_points() const;
    void          rollback_gauss_points();
    /// f(model) for every point of the rank, in parallel (points are independent).
    template <class F>
    void for_each_point(F &&f);
    /// Every point's cost and the number of DEM points, summed over the ranks.
    void add_material_cost(WellboreResult &res) const;
    void add_intact_fractions(WellboreResult &res) const;

    // newton.cpp
    /// x_k = K⁻¹ b_k for each (x_k, b_k), with one factorisation (or one
    /// preconditioner) of the tangent; a solver's failure is a NumericalFailure (a cutback).
    using LinearSystems =
        std::vector<std::pair<TrilinosWrappers::MPI::Vector *, const TrilinosWrappers::MPI::Vector *>>;
    void solve_linear(const LinearSystems &systems);
    void solve_linear_systems(const LinearSystems &systems);
    /// Closure control's Newton correction (Batoz–Dhatt bordering): with K a = −R
    /// and K b = ∂F/∂λ, δu = a + δλ b, where δλ makes g·(u + δu) = closure_target.
    /// Returns δλ and sets du.
    double solve_bordered(double lambda, double closure_target, TrilinosWrappers::MPI::Vector &du);
    /// Material update, then assembly: ‖R‖, or NaN if a material point failed.
    double residual(double lambda, TangentRequest tangent);
    /// Newton–Raphson from the committed state to equilibrium at the load factor
    /// `lambda` (pressure control), or, with a closure target, at that mean wall
    /// closure with `lambda` an unknown (closure control).
    bool solve_load_step(double &lambda, std::optional<double> closure_target, unsigned &iterations);
    /// Backtracking along (du, dλ) from (u_start, λ_start) when the full step increased ‖R‖ tenfold;
    /// the tangent there of kind `tangent`.
    double line_search(double &lambda, double lambda_start, double d_lambda,
                       const TrilinosWrappers::MPI::Vector &u_start, const TrilinosWrappers::MPI::Vector &du,
                       double res, double full, TangentRequest tangent);
    void   set_trial(const TrilinosWrappers::MPI::Vector &u);

    // loading.cpp
    Tensor<1, dim> wall_traction(const Point<dim> &x, double lambda) const;
    Tensor<1, dim> outer_traction(const Point<dim> &x, double lambda) const;
    double         effective_wall_pressure(double lambda) const;
    /// The closed form at load factor λ, if one applies to this problem.
    std::optional<WellboreClosedForm> closed_form(double lambda) const;
    /// ‖F‖ of the whole drawdown's load vector, from the tractions alone.
    double load_scale();
    /// ∫ t(x)·φ_i ds over the wall and outer faces, into `out`.
    void   assemble_tractions(const std::function<Tensor<1, dim>(const Point<dim> &, types::boundary_id)> &t,
                              TrilinosWrappers::MPI::Vector                                               &out);
    double traction_norm(const std::function<Tensor<1, dim>(const Point<dim> &, types::boundary_id)> &t);
    /// ∂F/∂λ at λ: the load vector's change per unit load factor.
    void assemble_load_direction(double lambda, TrilinosWrappers::MPI::Vector &out);
    /// Newton's absolute tolerance: the larger of newton_tolerance·‖F_drawdown‖
    /// and the materials' stress noise floor (MaterialPoint::stress_accuracy() ×
    /// the in-situ wall traction), below which no iteration can reduce ‖R‖.
    double newton_threshold() const;
    /// Adds ∫ t(x, boundary id)·φ_i ds over the cell's wall and outer faces to `cell_rhs`.
    void add_boundary_tractions(const typename DoFHandler<dim>::active_cell_iterator &cell, FEFaceValues<dim> &fe_face,
                                Vector<double>                                                              &cell_rhs,
                                const std::function<Tensor<1, dim>(const Point<dim> &, types::boundary_id)> &t) const;

    // postprocess.cpp
    LoadStepRecord measure_wall(double lambda) const;
    /// g with g·u = the mean inward radial wall displacement (the closure that
    /// measure_wall reports: the same face quadrature).
    void setup_closure_functional();
    /// Breakout width and depth of the committed state into `rec` (see LoadStepRecord).
    void measure_breakout(LoadStepRecord &rec) const;
    /// The limit point of the converged path (closure control), into `res`.
    void                      find_limit_point(WellboreResult &res) const;
    std::vector<ProfilePoint> gather_profile(types::boundary_id line) const;
    double                    plastic_radius_from_profile(const std::vector<ProfilePoint> &prof) const;
    void                      compute_reference_error(WellboreResult &res) const;

    // output.cpp
    void write_vtu(unsigned step, double lambda, WellboreResult &res);
    void write_pvd() const;
    /// At the load steps of prm.snapshot_steps: the microstructure picture of the
    /// Gauss point nearest (a, 0), written by the rank that owns it.
    void write_snapshot(unsigned step, WellboreResult &res);
    void write_csv(const WellboreResult &res) const;

    // checkpoint.cpp
    void write_checkpoint(double lambda, double d_lambda, unsigned step, const WellboreResult &res) const;
    /// Removes every checkpoint set but `step`'s (a finished output keeps one).
    void                  keep_only_checkpoint(unsigned step) const;
    std::vector<unsigned> complete_checkpoints() const;
    unsigned              newest_intact_checkpoint() const;
    void                  read_checkpoint(double &lambda, double &d_lambda, unsigned &step, WellboreResult &res);
    /// Refuses a checkpoint of another format, mesh, -np, step or problem.
    void check_checkpoint_identity(const Hdf5File &f, unsigned chosen) const;
    /// Displacements, Gauss-point states, load-step history and counters from `f`.
    void restore_from(const Hdf5File &f, double &lambda, double &d_lambda, unsigned &step, WellboreResult &res);
    void adopt_earlier_vtu_files(WellboreResult &res);

    const WellboreParameters &prm;
    MPI_Comm                  comm;
    const unsigned            rank;
    ConditionalOStream        pcerr;
    mutable TimerOutput       timer; ///< where the time goes; rank-local wall times

    parallel::distributed::Triangulation<dim> triangulation;
    LogPolarManifold                          manifold;
    FESystem<dim>                             fe;
    MappingQ<dim>                             mapping;
    DoFHandler<dim>                           dof_handler;
    QGauss<dim>                               quadrature;
    QGauss<dim - 1>                           face_quadrature;

    IndexSet                       locally_owned, locally_relevant;
    AffineConstraints<double>      constraints;
    TrilinosWrappers::SparseMatrix system_matrix;
    TrilinosWrappers::MPI::Vector  system_rhs;
    TrilinosWrappers::MPI::Vector  u_owned, u_committed_owned; // displacement from in situ
    TrilinosWrappers::MPI::Vector  du_ghost;                   // u − u_committed, ghosted
    TrilinosWrappers::MPI::Vector  closure_functional;         // g: closure = g·u

    MaterialFactory                                                         factory;
    CellDataStorage<typename Triangulation<dim>::cell_iterator, GaussPoint> gauss_points;
    std::vector<GaussPoint *> points; ///< this rank's Gauss points in cell order

    Mandel6 sigma0;        // in-situ effective stress, tension positive
    double  force_scale;   // ‖F‖ of the drawdown's load vector, for the Newton test
    double  in_situ_scale; // ‖F‖ of the in-situ wall traction
    std::vector<std::pair<double, std::string>> pvd_records;
    std::vector<double>                         vtu_steps;        // (step, λ) of every VTU written, for checkpoints
    std::string                                 run_id;           // one per process run: a checkpoint set shares it
    std::vector<double>                         residual_history; // of the last load step
    unsigned long                               failed_updates = 0, inaccurate_updates = 0;
  };
} // namespace mhbs::macro::wellbore
