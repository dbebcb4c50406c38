// The biaxial stress paths of `mhbs calibrate` on a prepared RVE and their
// post-processing: per path the peak, E50 and the dilation angle; the isotropic
// plane-strain constants of a probed RVE tangent; the Mohr–Coulomb line through
// the peaks in the t–s plane; the surrogate's constants.
// Compression positive, SI units, angles in degrees. No deal.II.
#pragma once

#include "micro/rve.h"

#include <Eigen/Dense>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mhbs::fit
{
  /// One point of a biaxial path (the state after a mixed increment): strains are
  /// logarithmic, compression positive; eps_v is dilation positive.
  struct PathPoint
  {
    double eps_a = 0, eps_lat = 0, eps_v = 0;
    double sigma1 = 0, sigma3 = 0; ///< axial and lateral effective stress [Pa]
    double intact_fraction = 1;    ///< intact bonds / bonds formed [-]
    double t() const { return 0.5 * (sigma1 - sigma3); }
    double s() const { return 0.5 * (sigma1 + sigma3); }
  };

  struct PathSummary
  {
    std::size_t peak_index = 0;
    double      peak_t = 0, peak_s = 0, strain_at_peak = 0, intact_at_peak = 1;
    double      E50      = 0; ///< secant of q = σ1 − σ3 to half its peak [Pa] (NaN: not reached)
    double      E_secant = 0; ///< secant of q to the axial strain secant_strain [Pa] (NaN: not reached)
    /// Dilation angle from peak to the end: sin ψ = Δε_v / (Δε_a − Δε_lat) (NaN
    /// without points after the peak).
    double psi_deg = 0;
  };

  /// E50 of a curve (q against axial strain, first point the start): the secant
  /// from the start to the first point where q reaches q0 + (q_peak − q0)/2,
  /// linearly interpolated between the two points that bracket it — the
  /// definition of micro::evaluate_curve. NaN with fewer than two points or a
  /// peak at the start.
  double secant_modulus_at_half_peak(const std::vector<double> &strain, const std::vector<double> &q);

  /// The secant (q(ε0 + Δε) − q0)/Δε from the start ε0 to the strain ε0 + Δε,
  /// q linearly interpolated between the two points that bracket it. NaN if the
  /// curve ends before it, or Δε ≤ 0.
  double secant_modulus_at_strain(const std::vector<double> &strain, const std::vector<double> &q, double d_strain);

  /// Peak (largest t), E50, the secant at `secant_strain`, strain and intact-bond
  /// fraction at the peak, ψ.
  PathSummary summarise_path(const std::vector<PathPoint> &path, double secant_strain = 1e-3);

  /// Isotropic elastic constants of a plane-strain tangent (3×3 Mandel: xx, yy,
  /// √2·xy). With a = (C_xx,xx + C_yy,yy)/2 = λ + 2G and b = (C_xx,yy + C_yy,xx)/2
  /// = λ: ν = b / (a + b), E = (a − b)(a + 2b) / (a + b); the shear term gives
  /// the independent estimate G_shear = C_xy,xy / 2. M is the axial modulus of the
  /// biaxial path (σxx held, shear ignored): M = C_yy,yy − C_yy,xx C_xx,yy / C_xx,xx,
  /// = E / (1 − ν²) for an isotropic tangent.
  struct ElasticConstants
  {
    double E = 0, nu = 0, G = 0, G_shear = 0, M = 0;
  };
  ElasticConstants plane_strain_isotropic(const Eigen::Matrix3d &C);

  /// t = c cos φ + s sin φ by least squares over the peaks (c, φ from the closed
  /// form of micro::fit_strength_line; their standard errors from the Gauss–Newton
  /// covariance of fit/least_squares at that solution, NaN with only two points).
  struct StrengthFit
  {
    double c = 0, phi_deg = 0;
    double c_standard_error = 0, phi_standard_error_deg = 0;
    double r2 = 0, rmse = 0, max_abs_residual = 0; ///< on t [Pa]
    int    points = 0;
  };
  /// At least two distinct s (InputError otherwise).
  StrengthFit fit_peak_line(const std::vector<double> &s, const std::vector<double> &t);

  /// The settings of one run of biaxial paths of `mhbs calibrate`.
  struct PathSettings
  {
    double max_strain = 0, increment = 0, stop_after_peak = 0, stop_window = 0, secant_strain = 1e-3;
  };

  /// One biaxial path on a freshly prepared RVE, and what it cost.
  struct CalibrationPath
  {
    double                     sigma3 = 0;
    std::vector<PathPoint>     curve; ///< curve[0]: the prepared state
    std::vector<std::uint64_t> steps; ///< DEM steps of each increment (0 for the start)
    PathSummary                summary;
    ElasticConstants           elastic;
    micro::Tangent3            tangent;
    double                     beta = 0, S_MH = 0, prepare_s = 0, tangent_s = 0, wall_s = 0;
    double                     lateral_max_deviation = 0; ///< max |σxx/σ3' − 1| after an increment
    std::uint64_t              contact_updates = 0, unrelaxed_increments = 0;
    bool                       stopped_after_peak = false;
  };

  /// On an RVE prepared at the isotropic σ3': the probed tangent there, then mixed
  /// increments Δεyy with σxx held at σ3' until max_strain or the drop after the
  /// peak. Fills every field of `path` but beta, S_MH, prepare_s and wall_s.
  void follow_biaxial_path(micro::PeriodicRve &rve, double sigma3, const PathSettings &set, CalibrationPath &path);

  /// How the surrogate's constants come from the paths (`calibrate/modulus`,
  /// `calibrate/poisson_ratio`, `calibrate/dilatancy`).
  struct SurrogateOptions
  {
    std::string modulus          = "E50";      ///< E50 | initial | secant
    std::string poisson_ratio    = "material"; ///< material | tangent
    bool        fitted_dilatancy = true;
    double      material_nu      = 0; ///< ν of `poisson_ratio = material`
    double      max_strain       = 0; ///< of the paths, for the messages
    std::string sigma3_text;          ///< calibrate/sigma3 as given, for the messages
  };

  /// The Mohr–Coulomb surrogate: the peak line, E, ν, ψ.
  struct Surrogate
  {
    StrengthFit line;
    double      plane_strain_factor = 1; ///< 1 − ν²: plane-strain biaxial modulus -> Young's modulus
    double      E = 0, nu = 0, psi_deg = 0;
  };

  /// The surrogate's constants from the paths; InputError (naming the calibrate/
  /// parameter) when they do not define a Mohr–Coulomb material.
  Surrogate fit_surrogate(const std::vector<CalibrationPath> &paths, const SurrogateOptions &options);
} // namespace mhbs::fit
