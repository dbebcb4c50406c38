// Plane-strain wellbore: a quarter annulus around a borehole of radius a, loaded
// from the in-situ state by reducing the mud pressure (SPEC §7). Effective-stress
// analysis with a uniform pore pressure σw. This header is deal.II-free; the
// solver lives in macro/wellbore/.
#pragma once

#include "macro/material_factory.h"

#include <array>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mhbs::macro
{
  struct WellboreParameters
  {
    // Geometry and mesh. Radial grading is geometric: cells are refined in
    // (ln r, θ), so every cell has about the same aspect ratio.
    double   inner_radius       = 0.1;  ///< a [m]
    double   outer_radius_ratio = 20.0; ///< R/a
    unsigned angular_cells      = 2;    ///< coarse cells over 90°, before refinement
    unsigned global_refinements = 4;
    unsigned fe_degree          = 2;

    // In-situ state, total stresses, compression positive [Pa].
    double sigma_H       = 15e6; ///< along x
    double sigma_h       = 15e6; ///< along y
    double pore_pressure = 10e6; ///< = σw, uniform

    // Loading: the wall traction goes from the in-situ stress to the mud pressure.
    double   mud_pressure = 11e6; ///< final mud pressure, total [Pa]
    unsigned load_steps   = 10;
    unsigned max_cutbacks = 6;
    /// "pressure": each step prescribes the mud pressure (load control), so the
    /// path ends at a limit point. "closure": each step prescribes the mean wall
    /// closure and solves for the mud pressure (a bordered Newton system), so the
    /// path passes the limit point; it ends at `closure`, or at mud_pressure if
    /// the formation stands that far.
    std::string load_control = "pressure";
    double      closure      = 0; ///< closure control: final mean wall closure [m], in load_steps equal steps

    /// "in_situ": outer traction = in-situ stress (the production setting);
    /// "exact": traction of the infinite-medium closed form (verification: Kirsch,
    /// or the Mohr–Coulomb cavity), so only discretisation error remains.
    std::string outer_boundary = "in_situ";

    MaterialSpec material;

    // Newton–Raphson.
    double   newton_tolerance      = 1e-9; ///< ‖R‖ ≤ tol · ‖F_wall(in situ)‖
    unsigned max_newton_iterations = 25;
    /// Anderson mixing of the last n Newton corrections (0: plain Newton); for
    /// the linearly converging DEM points' stiff tangent.
    unsigned    anderson_depth = 0;
    std::string linear_solver  = "direct"; ///< direct | gmres_amg
    /// Threads of the material-update pass (results do not depend on it).
    unsigned threads = 1;

    // Output (all written into output_directory; empty: no files).
    std::string output_directory;
    unsigned    vtu_interval = 1; ///< write VTU every n-th load step (0: only the last)
    /// Load steps after which the Gauss point nearest the wall on θ = 0 writes a
    /// picture of its microstructure (DEM RVE: rve_wall_<step>_{particles,bonds}.vtp).
    std::vector<unsigned> snapshot_steps;
    /// Write checkpoint.<step>.<rank>.h5 every n-th load step and at the end (0:
    /// never); only the newest complete set of all ranks is kept.
    unsigned checkpoint_interval = 5;
    /// Continue from the checkpoint in this directory (a previous output directory).
    std::string restart_directory;
    /// Stop after this many load steps of this run (0: run to the end); with a
    /// checkpoint this splits a long run into pieces.
    unsigned stop_after_steps = 0;
    /// The parameters that define the problem, (name, value): stored in every
    /// checkpoint; a restart whose values differ is refused, naming the first one.
    std::vector<std::pair<std::string, std::string>> problem_parameters;
    /// What the restart refusal tells the user may change (one phrase).
    std::string restart_may_change = "output options and loading/stop_after_steps";
    bool        verbose            = true;
  };

  /// One converged load step.
  struct LoadStepRecord
  {
    double        lambda            = 0; ///< load factor in [0, 1]
    double        mud_pressure      = 0; ///< total [Pa]
    double        wall_closure      = 0; ///< mean inward radial wall displacement [m]
    double        wall_closure_x    = 0; ///< at θ = 0 (along σH) [m]
    double        wall_closure_y    = 0; ///< at θ = 90° [m]
    unsigned      newton_iterations = 0;
    unsigned      yielding_points   = 0;
    unsigned long dem_points        = 0; ///< Gauss points that have run a DEM RVE (adaptive: switched so far)
    /// The failed zone around θ = 90° (along σh, where the Kirsch hoop stress
    /// peaks for σH > σh): the full angular width of the arc of failed Gauss
    /// points next to the wall, centred on θ = 90° (180: the whole wall) [deg],
    /// and its radial depth, the largest r − a of a failed point in that arc [m].
    double              breakout_width_deg = 0, breakout_depth = 0;
    std::vector<double> residuals; ///< ‖R‖/‖F_drawdown‖ at each Newton iteration
  };

  /// Error against the closed form, where one applies (isotropic far field for
  /// Mohr–Coulomb, any far field for the elastic model).
  struct ReferenceError
  {
    bool        available = false;
    std::string name;                        ///< "kirsch" | "mohr_coulomb_cavity"
    double      wall_closure_exact      = 0; ///< [m]
    double      plastic_radius_exact    = 0;
    double      error_wall_displacement = 0; ///< relative
    double      error_plastic_radius    = 0; ///< relative
    double      error_stress_l2         = 0; ///< ‖σh − σ‖/‖σ − σ0‖ over the domain
    double      error_displacement_l2   = 0; ///< ‖uh − u‖/‖u‖ over the domain
  };

  struct WellboreResult
  {
    std::vector<LoadStepRecord> steps;
    double                      plastic_radius   = 0; ///< along θ = 0, from the yield function [m]
    double                      plastic_radius_y = 0; ///< along θ = 90° [m]
    /// Along θ = 0 at the last step, Gauss points next to the line, by radius:
    /// (r [m], σr', σθ' [Pa], effective, compression positive).
    std::vector<std::array<double, 3>> profile;
    ReferenceError                     reference;
    unsigned                           total_newton_iterations = 0;
    unsigned                           cutbacks                = 0;
    /// Where the path ended: "mud_pressure" (loading/mud_pressure reached),
    /// "closure" (closure control: loading/closure reached), "stopped" (stop_after_steps).
    std::string path_end = "mud_pressure";
    /// The limit point of mud pressure against closure (closure control): the
    /// least mud pressure of the path, if the pressure rose after it. The
    /// formation collapses when the mud pressure falls below it.
    bool          limit_point_passed    = false;
    double        collapse_mud_pressure = std::numeric_limits<double>::quiet_NaN(); ///< total [Pa]
    double        collapse_closure      = std::numeric_limits<double>::quiet_NaN(); ///< mean wall closure there [m]
    unsigned      collapse_step         = 0;
    unsigned long switches              = 0; ///< adaptive: surrogate → DEM switches, ahead of a step or after it
    unsigned long switches_ahead        = 0; ///< of those, switched before their step (MaterialPoint::refine_ahead())
    unsigned long recomputed_steps      = 0; ///< load steps solved again because points switched after them
    unsigned long n_dofs = 0, n_cells = 0, n_gauss_points = 0;
    unsigned long dem_points = 0, contact_updates = 0; ///< Gauss points with DEM contacts; their updates
    unsigned long material_updates = 0;                ///< MaterialPoint::update() calls, all points
    unsigned long dem_updates      = 0;                ///< of those, the ones a DEM RVE answered
    /// Intact-bond fraction over the Gauss points with a DEM RVE (NaN: none):
    /// mean and least of their RVEs at preparation, and at the last step [-].
    double prepared_intact_mean = std::numeric_limits<double>::quiet_NaN(), prepared_intact_min = prepared_intact_mean;
    double final_intact_mean = prepared_intact_mean, final_intact_min = prepared_intact_mean;
    unsigned long failed_updates = 0, inaccurate_updates = 0;
    /// The elastic stiffness of the first Gauss point at the start (Mandel, in
    /// plane: xx, yy, √2 xy) [Pa]: for a DEM RVE, its probed tangent.
    std::array<double, 9>         initial_tangent{};
    std::map<std::string, double> timings_s; ///< rank 0's wall time per phase (material update, assembly, ...)
    double                        wall_time_s = 0;
    bool                          complete    = true; ///< false when stopped by stop_after_steps
    std::vector<std::string>      files;              ///< written, relative to output_directory
  };

  /// The step of a path's limit point: its largest load factor (least mud
  /// pressure, for a drawdown) if the load factor fell after it by more than
  /// 1e-3 of its value; none if the path did not turn.
  std::optional<std::size_t> limit_point_step(const std::vector<LoadStepRecord> &steps);

  /// Runs the whole analysis (collective over MPI_COMM_WORLD). Throws InputError
  /// on bad parameters, NumericalFailure when Newton fails after max_cutbacks.
  WellboreResult run_wellbore(const WellboreParameters &p);
} // namespace mhbs::macro
