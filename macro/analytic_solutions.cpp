#include "macro/analytic_solutions.h"

#include "macro/material_factory.h"

#include <algorithm>
#include <cmath>

namespace mhbs::macro
{
  PolarSolution kirsch_solution(double r, double t, double a, double SH, double Sh, double pw, double E, double nu)
  {
    const double  G = E / (2 * (1 + nu)), pm = 0.5 * (SH + Sh), q = 0.5 * (SH - Sh);
    const double  a2 = a * a / (r * r), a4 = a2 * a2, c2 = std::cos(2 * t), s2 = std::sin(2 * t);
    PolarSolution s;
    s.sigma_r      = pm * (1 - a2) + q * (1 - 4 * a2 + 3 * a4) * c2 + pw * a2;
    s.sigma_theta  = pm * (1 + a2) - q * (1 + 3 * a4) * c2 - pw * a2;
    s.tau_r_theta  = -q * (1 + 2 * a2 - 3 * a4) * s2;
    s.sigma_z      = nu * (s.sigma_r + s.sigma_theta); // in-situ σz = ν(σH + σh) plus the change
    const double k = a * a / (4 * G * r);
    s.u_r          = -k * ((SH + Sh - 2 * pw) + (SH - Sh) * (4 * (1 - nu) - a2) * c2);
    s.u_theta      = k * (SH - Sh) * (2 * (1 - 2 * nu) + a2) * s2;
    return s;
  }

  MohrCoulombCavity::MohrCoulombCavity(double a, double p0, double p_i, double E, double nu, double c, double phi_deg,
                                       double psi_deg)
    : a_(a)
    , p0_(p0)
    , p_i_(p_i)
    , G_(E / (2 * (1 + nu)))
    , nu_(nu)
  {
    const double phi = phi_deg * M_PI / 180, psi = psi_deg * M_PI / 180;
    c_cot_   = c / std::tan(phi);
    Kp_      = (1 + std::sin(phi)) / (1 - std::sin(phi));
    Kpsi_    = (1 + std::sin(psi)) / (1 - std::sin(psi));
    sigma_c_ = 2 * c * std::cos(phi) / (1 - std::sin(phi));
    p_cr_    = p0 * (1 - std::sin(phi)) - c * std::cos(phi);
    R_p_     = p_i >= p_cr_ ? a : a * std::pow((p_cr_ + c_cot_) / (p_i + c_cot_), 1.0 / (Kp_ - 1));
  }

  PolarSolution MohrCoulombCavity::at(double r) const
  {
    PolarSolution s;
    const double  sigma_R = std::max(p_i_, p_cr_); // radial stress at the elastic boundary
    if (r >= R_p_)
      {
        const double d = (p0_ - sigma_R) * (R_p_ / r) * (R_p_ / r);
        s.sigma_r      = p0_ - d;
        s.sigma_theta  = p0_ + d;
        s.sigma_z      = 2 * nu_ * p0_; // σr + σθ = 2 p0 in the elastic zone
        s.u_r          = -(p0_ - sigma_R) * R_p_ * R_p_ / (2 * G_ * r);
        return s;
      }
    // Plastic zone: σr + c cotφ = (p_i + c cotφ)(r/a)^(Kp−1), σθ = Kp σr + σc.
    const double Q = p_i_ + c_cot_, P = p0_ + c_cot_;
    s.sigma_r     = -c_cot_ + Q * std::pow(r / a_, Kp_ - 1);
    s.sigma_theta = Kp_ * s.sigma_r + sigma_c_;
    s.sigma_z     = p0_ * 2 * nu_ + nu_ * (s.sigma_r + s.sigma_theta - 2 * p0_);
    // du/dr + Kψ u/r = h(r) = ε_r^e + Kψ ε_θ^e (plastic parts cancel by the flow rule);
    // h = [P(α+β) − Q(α+Kpβ)(r/a)^(Kp−1)]/(2G), α = 1−ν−νKψ, β = Kψ(1−ν)−ν.
    const double alpha = 1 - nu_ - nu_ * Kpsi_, beta = Kpsi_ * (1 - nu_) - nu_;
    const double m = Kpsi_ + 1, n = Kp_ + Kpsi_;
    const double integral =
        (P * (alpha + beta) * (std::pow(R_p_, m) - std::pow(r, m)) / m -
         Q * (alpha + Kp_ * beta) * std::pow(a_, 1 - Kp_) * (std::pow(R_p_, n) - std::pow(r, n)) / n) /
        (2 * G_);
    const double u_Rp = -(p0_ - sigma_R) * R_p_ / (2 * G_);
    s.u_r             = (u_Rp * std::pow(R_p_, Kpsi_) - integral) / std::pow(r, Kpsi_);
    return s;
  }

  std::optional<WellboreClosedForm> wellbore_closed_form(const MaterialSpec &m, double a, double SH, double Sh,
                                                         double pw)
  {
    if (m.model == "elastic")
      return WellboreClosedForm{"kirsch", a, [=](double r, double t) {
                                  return kirsch_solution(r, t, a, SH, Sh, pw, m.constants.E, m.constants.nu);
                                }};
    const bool isotropic = std::abs(SH - Sh) <= 1e-12 * std::abs(SH);
    if (m.model == "mohr_coulomb" && isotropic && m.constants.softening_modulus == 0)
      {
        const MohrCoulombCavity cav(a, SH, pw, m.constants.E, m.constants.nu, m.constants.c, m.constants.phi_deg,
                                    m.constants.psi_deg);
        return WellboreClosedForm{"mohr_coulomb_cavity", cav.plastic_radius(),
                                  [cav](double r, double) { return cav.at(r); }};
      }
    return std::nullopt;
  }
} // namespace mhbs::macro
