// Mohr–Coulomb elasto-plasticity (the macroscopic surrogate), deal.II-free.
//
// Return mapping in principal stresses after de Souza Neto, Perić & Owen,
// "Computational Methods for Plasticity" (2008), Boxes 8.4/8.5, in the tension-positive
// convention of macro/: σ1 ≥ σ2 ≥ σ3,
//     f = (σ1 − σ3) + (σ1 + σ3) sinφ − 2 c(ε̄p) cosφ,
//     g = (σ1 − σ3) + (σ1 + σ3) sinψ            (plastic potential, ψ ≤ φ).
// Fully 3D (the out-of-plane σzz of plane strain is a principal stress like the others).
// Returns: to the main plane, to the left edge (σ1 = σ2, triaxial-compression meridian),
// to the right edge (σ2 = σ3, triaxial-extension meridian) and to the apex.
//
// Hardening variable (de Souza Neto): Δε̄p = 2 cosφ Δγ on the plane,
// 2 cosφ (Δγa + Δγb) on an edge, (cosφ / sinψ) Δε_v^p at the apex (for ψ = 0 the
// potential has no apex; sinφ is used there instead of sinψ).
// Optional linear cohesion softening c(ε̄p) = max(c_residual, c + H ε̄p), H ≤ 0;
// H = 0 (default) is perfect plasticity. Mesh regularisation of H (e.g. scaling by a
// characteristic element length) is the FE code's business.
//
// Consistent tangent: the exact derivative of the discrete return map, assembled from
// the principal-space Jacobian and the eigenprojection (spin) terms
// (σi − σj)/(σi^tr − σj^tr); for coincident trial principal values the limit
// ∂σi/∂σi^tr − ∂σi/∂σj^tr is used, and on an edge the ratio of the coincident pair is
// exactly 0. The tangent is unsymmetric for ψ ≠ φ. At the apex without softening the
// exact tangent is ZERO (the stress is the fixed point c cotφ·1);
// `apex_stiffness_fraction` (default 0) adds that fraction of C there if the FE code
// wants a non-singular matrix (the tangent is then no longer exactly consistent).
#pragma once

#include "macro/material_point.h"

#include <memory>

namespace mhbs::macro
{
  /// Which principal stresses the yield function sees. three_dimensional: all
  /// three, σzz of plane strain included (the classical model). in_plane: the
  /// two in-plane ones only, f = (σ1 − σ3) + (σ1 + σ3) sinφ − 2c cosφ with σ1, σ3
  /// the principal values of (σxx, σyy, σxy), and plastic flow in plane (σzz
  /// stays elastic): the strength of a 2D RVE, which has no σzz, so that a
  /// surrogate calibrated on it holds whatever its ν makes of σzz.
  enum class StrengthPlanes
  {
    three_dimensional,
    in_plane
  };

  /// Mohr–Coulomb material constants (SI units, angles in degrees).
  struct MohrCoulombMaterial
  {
    double         E                       = 0;   ///< Young's modulus [Pa] (e.g. E50 of fit::MohrCoulombParameters)
    double         nu                      = 0.3; ///< Poisson's ratio [-]
    double         c                       = 0;   ///< cohesion [Pa]
    double         phi_deg                 = 0;   ///< friction angle [°], 0 < φ < 90
    double         psi_deg                 = 0;   ///< dilatancy angle [°], 0 ≤ ψ ≤ φ (ψ = φ: associated)
    double         c_residual              = 0;   ///< residual cohesion [Pa], 0 ≤ c_res ≤ c (only with H < 0)
    double         softening_modulus       = 0;   ///< H = dc/dε̄p ≤ 0 [Pa]; 0 = perfect plasticity
    double         apex_stiffness_fraction = 0;   ///< ≥ 0, fraction of C added to the apex tangent
    StrengthPlanes strength                = StrengthPlanes::three_dimensional;

    /// Throws mhbs::InputError unless E > 0, 0 ≤ ν < 0.5, c ≥ 0, 0 < φ < 90,
    /// 0 ≤ ψ ≤ φ, H ≤ 0, 0 ≤ c_res ≤ c, apex fraction ≥ 0, and the softening is not
    /// so steep that the local return has no unique solution (material snap-back).
    void validate() const;

    /// c(ε̄p) = max(c_residual, c + H ε̄p) (just c when H = 0).
    double cohesion(double eps_p) const;
    /// dc/dε̄p at ε̄p (H on the softening branch, 0 otherwise).
    double cohesion_slope(double eps_p) const;
  };

  enum class ReturnType
  {
    elastic,
    plane,      ///< main plane f1 = 0
    left_edge,  ///< σ1 = σ2 (f1 = 0 and f(σ2, σ3) = 0)
    right_edge, ///< σ2 = σ3 (f1 = 0 and f(σ1, σ2) = 0)
    apex        ///< σ = c cotφ · 1 (in_plane: the in-plane stress; σzz elastic)
  };
  const char *to_string(ReturnType t);

  /// Result of one return mapping.
  struct MohrCoulombReturn
  {
    Mandel6         stress           = Mandel6::Zero();         ///< σ_{n+1}
    Tangent6        tangent          = Tangent6::Zero();        ///< dσ_{n+1}/dε (consistent, w.r.t. the strain)
    Eigen::Vector3d principal_stress = Eigen::Vector3d::Zero(); ///< σ1 ≥ σ2 ≥ σ3 of σ_{n+1}
    double          delta_gamma      = 0; ///< Δγ (plane), Δγa + Δγb (edges), Δε_v^p (apex)
    double          delta_gamma_a    = 0; ///< edges: multiplier of f(σ1, σ3)
    double          delta_gamma_b    = 0; ///< edges: multiplier of the second active plane
    double          eps_p            = 0; ///< ε̄p_{n+1}
    ReturnType      type             = ReturnType::elastic;
    int             local_iterations = 0; ///< Newton iterations on Δγ (0 if elastic)
  };

  /// The core: return mapping of a trial stress σ_tr = σ_n + C:Δε (tension positive)
  /// from the committed equivalent plastic strain. The tangent is dσ_{n+1}/dΔε, i.e.
  /// it already contains the isotropic elastic C(E, ν) of the material. Pure function,
  /// no heap allocation; the material is NOT validated here (validate() once).
  MohrCoulombReturn mohr_coulomb_return(const MohrCoulombMaterial &m, const Mandel6 &trial_stress,
                                        double eps_p_committed);

  /// f of a stress (principal values sorted internally; in plane only with
  /// StrengthPlanes::in_plane) at ε̄p [Pa]; > 0 outside.
  double mohr_coulomb_yield(const MohrCoulombMaterial &m, const Mandel6 &stress, double eps_p);
  /// f(σ1, σ3) for given principal values (σ1 major, σ3 minor), at cohesion c.
  double mohr_coulomb_yield_principal(double sigma1, double sigma3, double c, double phi_deg);

  /// The MaterialPoint wrapper: committed/trial state around mohr_coulomb_return().
  class MohrCoulombPoint final : public MaterialPoint
  {
  public:
    /// Validates the material (mhbs::InputError). The initial (in-situ) stress should
    /// be admissible; an inadmissible one is returned to the surface by the first
    /// update() (with Δε = 0).
    MohrCoulombPoint(const MohrCoulombMaterial &material, const Mandel6 &initial_stress = Mandel6::Zero());

    void commit() override;
    /// Trial state := committed state; yielding() tells whether the committed step yielded.
    void rollback() override;

    Mandel6 committed_stress() const override { return sigma_n_; }
    /// ε̄p of the trial state.
    double equivalent_plastic_strain() const override { return eps_p_; }
    bool   yielding() const override { return type_ != ReturnType::elastic; }
    /// In-plane Mohr–Coulomb margin of the committed stress, f = 2τ − 2σm sinφ −
    /// 2c cosφ over 2c cosφ + 2σm sinφ, with σm, τ the centre (compression +) and
    /// radius of the in-plane Mohr circle and c the committed cohesion: the yield
    /// function of plane strain while σz is the intermediate stress, and smooth in
    /// r across the elastic zone around a wellbore.
    double yield_margin() const override;
    /// The same margin of the trial state (its stress and cohesion): what the
    /// last update() reached, before commit() (the adaptive switch asks it).
    double                         trial_yield_margin() const;
    Tangent6                       elastic_tangent() const override { return C_; }
    const char                    *model_name() const override { return "mohr_coulomb"; }
    std::unique_ptr<MaterialPoint> clone() const override;
    /// Committed σ, ε^p, ε̄p and return type: 14 reals.
    ModelState save_state() const override;
    void       restore_state(const ModelState &state) override;

    const Mandel6 &trial_stress() const { return sigma_; }
    /// Plastic strain tensor ε^p of the trial state (Mandel; 0 at construction).
    const Mandel6             &plastic_strain() const { return eps_plastic_; }
    double                     committed_equivalent_plastic_strain() const { return eps_p_n_; }
    ReturnType                 last_return() const { return type_; }
    const MohrCoulombMaterial &material() const { return m_; }

  protected:
    /// σ_tr = σ_n + C:Δε with Δε the total strain increment since the last
    /// commit(), returned to the surface; the consistent tangent (C for `elastic`).
    MaterialResponse compute(const Mandel6 &d_strain, TangentRequest tangent) override;

  private:
    /// yield_margin() of stress `s` at ε̄p = `eps_p`.
    double margin_of(const Mandel6 &s, double eps_p) const;

    MohrCoulombMaterial m_;
    Tangent6            C_, S_; // elastic stiffness and compliance
    Mandel6             sigma_n_, sigma_;
    Mandel6             eps_plastic_n_ = Mandel6::Zero(), eps_plastic_ = Mandel6::Zero();
    double              eps_p_n_ = 0, eps_p_ = 0;
    ReturnType          type_n_ = ReturnType::elastic, type_ = ReturnType::elastic;
  };
} // namespace mhbs::macro
