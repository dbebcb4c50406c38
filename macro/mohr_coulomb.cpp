// Mohr–Coulomb return mapping in principal stresses (de Souza Neto et al. 2008,
// Boxes 8.4/8.5), tension positive, with the consistent tangent. See mohr_coulomb.h.
#include "macro/mohr_coulomb.h"

#include "macro/mandel.h"

#include "micro/input_error.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace mhbs::macro
{
  namespace
  {
    constexpr double deg = M_PI / 180.0;
    /// Constants derived from the material, computed once per call (a few trig calls).
    struct Constants
    {
      double          G, K, lambda, sphi, cphi, spsi, alpha_apex, cot_phi;
      Eigen::Matrix3d D;      // principal-space elastic matrix
      Eigen::Vector3d M1, N1; // main plane f(σ1, σ3): ∂f/∂σ, ∂g/∂σ
      Eigen::Vector3d Mr, Nr; // right edge second plane f(σ1, σ2)
      Eigen::Vector3d Ml, Nl; // left edge second plane f(σ2, σ3)

      explicit Constants(const MohrCoulombMaterial &m)
      {
        G       = m.E / (2 * (1 + m.nu));
        K       = m.E / (3 * (1 - 2 * m.nu));
        lambda  = K - 2 * G / 3;
        sphi    = std::sin(m.phi_deg * deg);
        cphi    = std::cos(m.phi_deg * deg);
        spsi    = std::sin(m.psi_deg * deg);
        cot_phi = cphi / sphi;
        // Δε̄p = (cosφ/sinψ) Δε_v^p at the apex; ψ = 0 has no potential apex: use φ.
        alpha_apex = cphi / (spsi > 1e-12 ? spsi : sphi);
        D.setConstant(lambda);
        D.diagonal().array() += 2 * G;
        M1 << 1 + sphi, 0, -(1 - sphi);
        N1 << 1 + spsi, 0, -(1 - spsi);
        Mr << 1 + sphi, -(1 - sphi), 0;
        Nr << 1 + spsi, -(1 - spsi), 0;
        Ml << 0, 1 + sphi, -(1 - sphi);
        Nl << 0, 1 + spsi, -(1 - spsi);
      }
    };

    /// Principal-space return. Input: sorted trial principal values st (descending).
    /// Output: principal stresses s, Jacobian J = ∂s/∂st, type, multipliers.
    struct PrincipalReturn
    {
      Eigen::Vector3d s;
      Eigen::Matrix3d J;
      ReturnType      type   = ReturnType::elastic;
      double          dgamma = 0, dgamma_a = 0, dgamma_b = 0, eps_p = 0;
      int             iterations = 0;
    };

    constexpr int max_local_iterations = 50;

    /// One-plane return (main plane). Newton on Δγ with c(ε̄p_n + 2cosφ Δγ).
    void return_plane(const MohrCoulombMaterial &m, const Constants &k, const Eigen::Vector3d &st, double eps_n,
                      double tol, PrincipalReturn &r)
    {
      const Eigen::Vector3d DN  = k.D * k.N1;
      const double          a   = k.M1.dot(DN);
      const double          Mst = k.M1.dot(st);
      double                dg = 0, H = 0;
      for (r.iterations = 1; r.iterations <= max_local_iterations; ++r.iterations)
        {
          const double ep  = eps_n + 2 * k.cphi * dg;
          const double res = Mst - a * dg - 2 * k.cphi * m.cohesion(ep);
          H                = m.cohesion_slope(ep);
          if (std::abs(res) <= tol && r.iterations > 1)
            break;
          dg += res / (a + 4 * k.cphi * k.cphi * H);
        }
      r.dgamma = dg;
      r.eps_p  = eps_n + 2 * k.cphi * dg;
      H        = m.cohesion_slope(r.eps_p);
      r.s      = st - dg * DN;
      r.J      = Eigen::Matrix3d::Identity() - DN * k.M1.transpose() / (a + 4 * k.cphi * k.cphi * H);
      r.type   = ReturnType::plane;
    }

    /// Two-plane return (edge): planes (M1, N1) and (Mb, Nb).
    void return_edge(const MohrCoulombMaterial &m, const Constants &k, const Eigen::Vector3d &Mb,
                     const Eigen::Vector3d &Nb, const Eigen::Vector3d &st, double eps_n, double tol, PrincipalReturn &r)
    {
      Eigen::Matrix<double, 3, 2> DN, Mm;
      DN.col(0)                 = k.D * k.N1;
      DN.col(1)                 = k.D * Nb;
      Mm.col(0)                 = k.M1;
      Mm.col(1)                 = Mb;
      const Eigen::Matrix2d A   = Mm.transpose() * DN; // A_ij = M_i·D·N_j
      const Eigen::Vector2d Mst = Mm.transpose() * st;
      const double          h   = 4 * k.cphi * k.cphi;
      Eigen::Vector2d       dg  = Eigen::Vector2d::Zero();
      double                H   = 0;
      for (r.iterations = 1; r.iterations <= max_local_iterations; ++r.iterations)
        {
          const double          ep  = eps_n + 2 * k.cphi * dg.sum();
          const Eigen::Vector2d res = Mst - A * dg - Eigen::Vector2d::Constant(2 * k.cphi * m.cohesion(ep));
          H                         = m.cohesion_slope(ep);
          if (res.cwiseAbs().maxCoeff() <= tol && r.iterations > 1)
            break;
          Eigen::Matrix2d At = A;
          At.array() += h * H;
          dg += At.inverse() * res;
        }
      r.dgamma_a         = dg[0];
      r.dgamma_b         = dg[1];
      r.dgamma           = dg.sum();
      r.eps_p            = eps_n + 2 * k.cphi * dg.sum();
      H                  = m.cohesion_slope(r.eps_p);
      Eigen::Matrix2d At = A;
      At.array() += h * H;
      r.s = st - DN * dg;
      r.J = Eigen::Matrix3d::Identity() - DN * At.inverse() * Mm.transpose();
    }

    /// Apex return: σ = c(ε̄p) cotφ · 1, Newton on Δε_v^p.
    void return_apex(const MohrCoulombMaterial &m, const Constants &k, const Eigen::Vector3d &st, double eps_n,
                     double tol, PrincipalReturn &r)
    {
      const double pt  = st.sum() / 3;
      double       dev = 0, H = 0;
      for (r.iterations = 1; r.iterations <= max_local_iterations; ++r.iterations)
        {
          const double ep  = eps_n + k.alpha_apex * dev;
          const double res = m.cohesion(ep) * k.cot_phi - pt + k.K * dev;
          H                = m.cohesion_slope(ep);
          if (std::abs(res) <= tol && r.iterations > 1)
            break;
          dev -= res / (k.K + k.alpha_apex * H * k.cot_phi);
        }
      r.dgamma       = dev;
      r.eps_p        = eps_n + k.alpha_apex * dev;
      H              = m.cohesion_slope(r.eps_p);
      const double p = m.cohesion(r.eps_p) * k.cot_phi;
      r.s.setConstant(p);
      // dp/dp_tr = αH cotφ / (K + αH cotφ) (0 without softening); p_tr = Σ st / 3.
      const double dp = k.alpha_apex * H * k.cot_phi / (k.K + k.alpha_apex * H * k.cot_phi);
      r.J.setConstant(dp / 3);
      r.type = ReturnType::apex;
    }

    /// In-plane apex: σ1 = σ3 = c cotφ in plane at the committed cohesion (the
    /// fixed point of perfect plasticity; softening is not followed there), the
    /// in-plane volumetric plastic strain Δε_v^p = (σ1 + σ3 − 2c cotφ)_tr / 2(λ + G)
    /// unloading σzz (slot 1) elastically by λ Δε_v^p.
    void return_apex_in_plane(const MohrCoulombMaterial &m, const Constants &k, const Eigen::Vector3d &st, double eps_n,
                              PrincipalReturn &r)
    {
      const double p   = m.cohesion(eps_n) * k.cot_phi;
      const double dev = (st[0] + st[2] - 2 * p) / (2 * (k.lambda + k.G));
      r.dgamma         = dev;
      r.dgamma_a = r.dgamma_b = 0;
      r.eps_p                 = eps_n + k.alpha_apex * dev;
      r.s << p, st[1] - k.lambda * dev, p;
      r.J.setZero();
      const double dz = k.lambda / (2 * (k.lambda + k.G)); // ∂σzz/∂σ_tr of the in-plane values
      r.J(1, 0) = -dz, r.J(1, 1) = 1, r.J(1, 2) = -dz;
      r.type = ReturnType::apex;
    }

    /// The in-plane criterion: slots (σ1, σzz, σ3) with σ1 ≥ σ3 the in-plane
    /// principal values; the main-plane return leaves σzz out of f and of the
    /// flow (M1, N1 have no middle entry), so only the apex remains beyond it.
    PrincipalReturn principal_return_in_plane(const MohrCoulombMaterial &m, const Constants &k,
                                              const Eigen::Vector3d &st, double eps_n, double scale)
    {
      PrincipalReturn r;
      r.s = st, r.J = Eigen::Matrix3d::Identity(), r.eps_p = eps_n;
      if (k.M1.dot(st) - 2 * k.cphi * m.cohesion(eps_n) <= 1e-12 * scale)
        return r;
      return_plane(m, k, st, eps_n, 1e-13 * scale, r);
      if (r.s[0] < r.s[2]) // beyond the in-plane apex
        return_apex_in_plane(m, k, st, eps_n, r);
      return r;
    }

    PrincipalReturn principal_return(const MohrCoulombMaterial &m, const Constants &k, const Eigen::Vector3d &st,
                                     double eps_n, double scale)
    {
      if (m.strength == StrengthPlanes::in_plane)
        return principal_return_in_plane(m, k, st, eps_n, scale);
      PrincipalReturn r;
      const double    tol = 1e-13 * scale;
      const double    ft  = k.M1.dot(st) - 2 * k.cphi * m.cohesion(eps_n);
      if (ft <= 1e-12 * scale)
        {
          r.s     = st;
          r.J     = Eigen::Matrix3d::Identity();
          r.eps_p = eps_n;
          r.type  = ReturnType::elastic;
          return r;
        }
      return_plane(m, k, st, eps_n, tol, r);
      if (r.s[0] >= r.s[1] && r.s[1] >= r.s[2])
        return r;
      // Box 8.4: which edge, from the trial state.
      const bool right = (1 - k.spsi) * st[0] - 2 * st[1] + (1 + k.spsi) * st[2] > 0;
      if (right)
        {
          return_edge(m, k, k.Mr, k.Nr, st, eps_n, tol, r);
          r.type = ReturnType::right_edge;
          if (r.s[0] >= r.s[1] - 1e-14 * scale)
            {
              r.s[2] = r.s[1]; // coincident by construction; remove round-off
              return r;
            }
        }
      else
        {
          return_edge(m, k, k.Ml, k.Nl, st, eps_n, tol, r);
          r.type = ReturnType::left_edge;
          if (r.s[1] >= r.s[2] - 1e-14 * scale)
            {
              r.s[0] = r.s[1];
              return r;
            }
        }
      r.dgamma_a = r.dgamma_b = 0;
      return_apex(m, k, st, eps_n, tol, r);
      return r;
    }
  } // namespace

  // ---------------------------------------------------------------------------------
  void MohrCoulombMaterial::validate() const
  {
    using mhbs::InputError;
    using mhbs::to_string_exact;
    if (!(E > 0) || !std::isfinite(E))
      throw InputError("E", to_string_exact(E), "must be finite and > 0");
    if (!(nu >= 0 && nu < 0.5))
      throw InputError("nu", to_string_exact(nu), "must be in [0, 0.5)");
    if (!(c >= 0) || !std::isfinite(c))
      throw InputError("c", to_string_exact(c), "must be finite and >= 0");
    if (!(phi_deg > 0 && phi_deg < 90))
      throw InputError("phi", to_string_exact(phi_deg), "must be in (0, 90) degrees");
    if (!(psi_deg >= 0 && psi_deg <= phi_deg))
      throw InputError("psi", to_string_exact(psi_deg), "must be in [0, phi] degrees");
    if (!(softening_modulus <= 0))
      throw InputError("softening_modulus", to_string_exact(softening_modulus),
                       "must be <= 0 (linear cohesion softening; 0 = off)");
    if (!(c_residual >= 0 && c_residual <= c))
      throw InputError("c_residual", to_string_exact(c_residual), "must be in [0, c]");
    if (!(apex_stiffness_fraction >= 0 && apex_stiffness_fraction <= 1))
      throw InputError("apex_stiffness_fraction", to_string_exact(apex_stiffness_fraction), "must be in [0, 1]");
    if (softening_modulus < 0)
      {
        // The local problems must stay uniquely solvable (no material snap-back).
        const Constants k(*this);
        const double    H = softening_modulus, h = 4 * k.cphi * k.cphi * H;
        const double    a  = k.M1.dot(k.D * k.N1);
        bool            ok = a + h > 0 && k.K + k.alpha_apex * H * k.cot_phi > 0;
        for (const auto &[Mb, Nb] : {std::pair(k.Mr, k.Nr), std::pair(k.Ml, k.Nl)})
          {
            Eigen::Matrix2d A;
            A << a, k.M1.dot(k.D * Nb), Mb.dot(k.D * k.N1), Mb.dot(k.D * Nb);
            A.array() += h;
            ok = ok && A.determinant() > 0 && A.trace() > 0;
          }
        if (!ok)
          throw InputError("softening_modulus", to_string_exact(H),
                           "too steep: the local return has no unique solution");
      }
  }

  double MohrCoulombMaterial::cohesion(double eps_p) const
  {
    if (softening_modulus == 0)
      return c;
    return std::max(c_residual, c + softening_modulus * eps_p);
  }

  double MohrCoulombMaterial::cohesion_slope(double eps_p) const
  {
    if (softening_modulus == 0)
      return 0;
    return c + softening_modulus * eps_p > c_residual ? softening_modulus : 0.0;
  }

  const char *to_string(ReturnType t)
  {
    switch (t)
      {
        case ReturnType::elastic:
          return "elastic";
        case ReturnType::plane:
          return "plane";
        case ReturnType::left_edge:
          return "left_edge";
        case ReturnType::right_edge:
          return "right_edge";
        case ReturnType::apex:
          return "apex";
      }
    return "?";
  }

  namespace
  {
    /// The trial principal values in the return's slots and their eigenvectors:
    /// descending σ1 ≥ σ2 ≥ σ3 (three_dimensional), or (σ1, σzz, σ3) with σ1 ≥ σ3
    /// the in-plane ones (in_plane; σzz is principal in plane strain's stress).
    void principal_slots(StrengthPlanes planes, const Mandel6 &stress, Eigen::Vector3d &st, Eigen::Matrix3d &V)
    {
      Eigen::Matrix3d s = to_matrix(stress);
      if (planes == StrengthPlanes::in_plane)
        s(0, 2) = s(2, 0) = s(1, 2) = s(2, 1) = 0; // plane strain: no out-of-plane shear
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s);
      for (int i = 0; i < 3; ++i)
        {
          st[i]    = es.eigenvalues()[2 - i];
          V.col(i) = es.eigenvectors().col(2 - i);
        }
      if (planes == StrengthPlanes::three_dimensional)
        return;
      // Move the z eigenvector (|V(2, i)| = 1) to the middle slot, in-plane ones around it.
      int z = 0;
      for (int i = 1; i < 3; ++i)
        if (std::abs(V(2, i)) > std::abs(V(2, z)))
          z = i;
      int ip[2], n = 0;
      for (int i = 0; i < 3; ++i)
        if (i != z)
          ip[n++] = i;
      const Eigen::Vector3d s_sorted = st;
      const Eigen::Matrix3d V_sorted = V;
      st << s_sorted[ip[0]], s_sorted[z], s_sorted[ip[1]];
      V.col(0) = V_sorted.col(ip[0]), V.col(1) = V_sorted.col(z), V.col(2) = V_sorted.col(ip[1]);
    }
  } // namespace

  double mohr_coulomb_yield_principal(double s1, double s3, double c, double phi_deg)
  {
    return (s1 - s3) + (s1 + s3) * std::sin(phi_deg * deg) - 2 * c * std::cos(phi_deg * deg);
  }

  double mohr_coulomb_yield(const MohrCoulombMaterial &m, const Mandel6 &stress, double eps_p)
  {
    if (m.strength == StrengthPlanes::in_plane)
      {
        const double sm = 0.5 * (stress[0] + stress[1]),
                     r  = std::hypot(0.5 * (stress[0] - stress[1]), stress[5] / sqrt2);
        return mohr_coulomb_yield_principal(sm + r, sm - r, m.cohesion(eps_p), m.phi_deg);
      }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(to_matrix(stress), Eigen::EigenvaluesOnly);
    const Eigen::Vector3d                         &ev = es.eigenvalues(); // ascending
    return mohr_coulomb_yield_principal(ev[2], ev[0], m.cohesion(eps_p), m.phi_deg);
  }

  MohrCoulombReturn mohr_coulomb_return(const MohrCoulombMaterial &m, const Mandel6 &trial_stress,
                                        double eps_p_committed)
  {
    const Constants   k(m);
    MohrCoulombReturn out;

    Eigen::Vector3d st;
    Eigen::Matrix3d V;
    principal_slots(m.strength, trial_stress, st, V);
    const double scale = std::max({st.cwiseAbs().maxCoeff(), m.cohesion(eps_p_committed), 1e-300});

    const PrincipalReturn r = principal_return(m, k, st, eps_p_committed, scale);
    out.type                = r.type;
    out.principal_stress    = r.s;
    out.delta_gamma         = r.dgamma;
    out.delta_gamma_a       = r.dgamma_a;
    out.delta_gamma_b       = r.dgamma_b;
    out.eps_p               = r.eps_p;
    out.local_iterations    = r.iterations;

    if (r.type == ReturnType::elastic)
      {
        out.stress  = trial_stress;
        out.tangent = isotropic_elastic_tangent(m.E, m.nu);
        return out;
      }

    // σ = σ_tr + Σ (σi − σi_tr) Ei keeps the trial's accuracy in the eigenbasis.
    Mandel6 Ei[3];
    for (int i = 0; i < 3; ++i)
      Ei[i] = dyad(V.col(i));
    out.stress = trial_stress;
    for (int i = 0; i < 3; ++i)
      out.stress += (r.s[i] - st[i]) * Ei[i];

    // Tangent: dσ/dσ_tr · C, with dσ/dσ_tr = Σ J_ij Ei⊗Ej + Σ_{i<j} r_ij Bij⊗Bij and
    // C Ej = Σ_k D_kj Ek, C Bij = 2G Bij.
    const Eigen::Matrix3d JD = r.J * k.D;
    Tangent6              T  = Tangent6::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        T.noalias() += JD(i, j) * Ei[i] * Ei[j].transpose();
    constexpr int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (const auto &p : pairs)
      {
        const int  i = p[0], j = p[1];
        double     ratio;
        const bool apex_pair            = m.strength == StrengthPlanes::three_dimensional || (i == 0 && j == 2);
        const bool coincident_by_return = (r.type == ReturnType::apex && apex_pair) ||
                                          (r.type == ReturnType::left_edge && i == 0 && j == 1) ||
                                          (r.type == ReturnType::right_edge && i == 1 && j == 2);
        const double dt = st[i] - st[j];
        if (m.strength == StrengthPlanes::in_plane && (i == 1 || j == 1))
          ratio = 1; // out-of-plane shear: outside the criterion, elastic
        else if (coincident_by_return)
          ratio = 0;
        else if (std::abs(dt) > 1e-12 * scale)
          ratio = (r.s[i] - r.s[j]) / dt;
        else
          ratio = r.J(i, i) - r.J(i, j); // limit for coincident trial values
        const Mandel6 B = sym_dyad(V.col(i), V.col(j));
        T.noalias() += (2 * k.G * ratio) * B * B.transpose();
      }
    if (r.type == ReturnType::apex && m.apex_stiffness_fraction > 0)
      T += m.apex_stiffness_fraction * isotropic_elastic_tangent(m.E, m.nu);
    out.tangent = T;
    return out;
  }

  // ---------------------------------------------------------------------------------
  MohrCoulombPoint::MohrCoulombPoint(const MohrCoulombMaterial &material, const Mandel6 &initial_stress)
    : m_(material)
    , sigma_n_(initial_stress)
    , sigma_(initial_stress)
  {
    m_.validate();
    C_ = isotropic_elastic_tangent(m_.E, m_.nu);
    S_ = C_.inverse();
  }

  MaterialResponse MohrCoulombPoint::compute(const Mandel6 &d_strain, TangentRequest tangent)
  {
    const Mandel6           trial = sigma_n_ + C_ * d_strain;
    const MohrCoulombReturn r     = mohr_coulomb_return(m_, trial, eps_p_n_);
    sigma_                        = r.stress;
    eps_p_                        = r.eps_p;
    type_                         = r.type;
    // Δε^p = Δε − S:(σ − σ_n) = S:(σ_tr − σ).
    eps_plastic_ = eps_plastic_n_;
    if (r.type != ReturnType::elastic)
      eps_plastic_ += S_ * (trial - r.stress);
    MaterialResponse out;
    out.stress = r.stress;
    if (!r.stress.allFinite())
      out.status = UpdateStatus::failed, out.step_ratio = 0.5;
    if (tangent == TangentRequest::consistent)
      out.tangent = r.tangent;
    else if (tangent == TangentRequest::elastic)
      out.tangent = C_;
    return out;
  }

  double MohrCoulombPoint::yield_margin() const { return margin_of(sigma_n_, eps_p_n_); }

  double MohrCoulombPoint::trial_yield_margin() const { return margin_of(sigma_, eps_p_); }

  double MohrCoulombPoint::margin_of(const Mandel6 &s, double eps_p) const
  {
    const double phi = m_.phi_deg * M_PI / 180, c = m_.cohesion(eps_p);
    const double sm  = -0.5 * (s[0] + s[1]);
    const double tau = std::hypot(0.5 * (s[0] - s[1]), s[5] / std::sqrt(2.0));
    const double ref = 2 * c * std::cos(phi) + 2 * sm * std::sin(phi);
    return (2 * tau - 2 * sm * std::sin(phi) - 2 * c * std::cos(phi)) / (ref > 0 ? ref : 1.0);
  }

  void MohrCoulombPoint::commit()
  {
    sigma_n_       = sigma_;
    eps_p_n_       = eps_p_;
    eps_plastic_n_ = eps_plastic_;
    type_n_        = type_;
  }

  void MohrCoulombPoint::rollback()
  {
    sigma_       = sigma_n_;
    eps_p_       = eps_p_n_;
    eps_plastic_ = eps_plastic_n_;
    type_        = type_n_;
  }

  std::unique_ptr<MaterialPoint> MohrCoulombPoint::clone() const { return std::make_unique<MohrCoulombPoint>(*this); }
  ModelState                     MohrCoulombPoint::save_state() const
  {
    ModelState st{model_name(), {}, {}};
    st.reals.insert(st.reals.end(), sigma_n_.data(), sigma_n_.data() + 6);
    st.reals.insert(st.reals.end(), eps_plastic_n_.data(), eps_plastic_n_.data() + 6);
    st.reals.push_back(eps_p_n_);
    st.reals.push_back(double(type_n_)); // post-processing reads yielding() of a restored point
    return st;
  }

  void MohrCoulombPoint::restore_state(const ModelState &st)
  {
    check_state(st, 14);
    const int type = int(st.reals[13]);
    if (!(type >= int(ReturnType::elastic) && type <= int(ReturnType::apex)) || type != st.reals[13])
      throw InputError("checkpoint", "return type " + std::to_string(st.reals[13]), "allowed: a mohr_coulomb state");
    sigma_n_       = Eigen::Map<const Mandel6>(st.reals.data());
    eps_plastic_n_ = Eigen::Map<const Mandel6>(st.reals.data() + 6);
    eps_p_n_       = st.reals[12];
    type_n_        = ReturnType(type);
    rollback(); // trial := committed
  }
} // namespace mhbs::macro
