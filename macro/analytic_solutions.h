// Closed-form references for the wellbore problem, used by the verification tests
// and by `mhbs wellbore` to report its error. Compression-positive stresses,
// outward-positive radial displacement, plane strain. No deal.II.
#pragma once

#include <functional>
#include <optional>
#include <string>

namespace mhbs::macro
{
  struct MaterialSpec;

  /// Polar stress components (compression positive) and displacement (outward +).
  struct PolarSolution
  {
    double sigma_r = 0, sigma_theta = 0, tau_r_theta = 0, sigma_z = 0;
    double u_r = 0, u_theta = 0;
  };

  /// Kirsch: circular hole of radius a in an infinite elastic plane-strain medium
  /// under far-field σH (along x) and σh (along y) with wall pressure p_w.
  /// Displacements are those induced by the excavation, relative to the in-situ
  /// state (verified symbolically against Hooke's law and compatibility).
  PolarSolution kirsch_solution(double r, double theta, double a, double sigma_H, double sigma_h, double p_w, double E,
                                double nu);

  /// Elastic–perfectly-plastic Mohr–Coulomb cavity under isotropic far field p0
  /// and internal pressure p_i (Salençon 1969; Yu 2000), plane strain, σz the
  /// intermediate principal stress, dilatancy angle ψ (non-associated if ψ < φ).
  /// Displacement from the small-strain flow rule ε_r^p + Kψ ε_θ^p = 0 integrated
  /// in closed form over the plastic zone.
  class MohrCoulombCavity
  {
  public:
    MohrCoulombCavity(double a, double p0, double p_i, double E, double nu, double c, double phi_deg, double psi_deg);

    double        plastic_radius() const { return R_p_; }     ///< = a when the wall stays elastic
    double        critical_pressure() const { return p_cr_; } ///< p0(1 − sinφ) − c cosφ
    PolarSolution at(double r) const;
    double        wall_displacement() const { return at(a_).u_r; }

  private:
    double a_, p0_, p_i_, G_, nu_, c_cot_, Kp_, Kpsi_, sigma_c_, p_cr_, R_p_;
  };

  /// The closed form that describes a wellbore problem, where one exists: Kirsch
  /// for the elastic model (any far field), the Mohr–Coulomb cavity for
  /// perfectly plastic Mohr–Coulomb under an isotropic far field. The one place
  /// that maps models to closed forms: the FE driver asks it and never tests a
  /// model's name itself.
  struct WellboreClosedForm
  {
    std::string                                          name;           ///< "kirsch" | "mohr_coulomb_cavity"
    double                                               plastic_radius; ///< [m] (= a for Kirsch)
    std::function<PolarSolution(double r, double theta)> at;
  };

  /// `sigma_H`, `sigma_h`: effective far-field stresses, `p_w`: effective wall
  /// pressure (compression +). std::nullopt where no closed form applies.
  std::optional<WellboreClosedForm> wellbore_closed_form(const MaterialSpec &material, double a, double sigma_H,
                                                         double sigma_h, double p_w);
} // namespace mhbs::macro
