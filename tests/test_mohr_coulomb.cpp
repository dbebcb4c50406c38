// Mohr–Coulomb return mapping (macro/mohr_coulomb.h): yield consistency, return
// types, consistent tangent vs finite differences, flow direction (ψ), closed-form
// plane-strain limits, commit/rollback/clone, Newton convergence, validation.
// Units: Pa. Tension positive. Material: E = 200 MPa, ν = 0.3, c = 1 MPa, φ = 30°.
#include "macro/linear_elastic.h"
#include "macro/mohr_coulomb.h"
#include "micro/input_error.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace mhbs::macro;

namespace
{
  constexpr double MPa   = 1e6;
  constexpr double deg   = M_PI / 180.0;
  constexpr double sqrt2 = 1.41421356237309504880;

  MohrCoulombMaterial material(double psi_deg = 10.0)
  {
    MohrCoulombMaterial m;
    m.E       = 200e6;
    m.nu      = 0.3;
    m.c       = 1 * MPa;
    m.phi_deg = 30;
    m.psi_deg = psi_deg;
    return m;
  }

  Eigen::Matrix3d to_matrix(const Mandel6 &v)
  {
    Eigen::Matrix3d t;
    t << v[0], v[5] / sqrt2, v[4] / sqrt2, v[5] / sqrt2, v[1], v[3] / sqrt2, v[4] / sqrt2, v[3] / sqrt2, v[2];
    return t;
  }

  Mandel6 to_mandel(const Eigen::Matrix3d &t)
  {
    Mandel6 v;
    v << t(0, 0), t(1, 1), t(2, 2), sqrt2 * t(1, 2), sqrt2 * t(0, 2), sqrt2 * t(0, 1);
    return v;
  }

  /// A generic rotation (all Mandel components non-zero after rotating).
  Eigen::Matrix3d rotation()
  {
    return (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) *
            Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }

  Mandel6 rotated(const Eigen::Vector3d &principal, const Eigen::Matrix3d &R = rotation())
  {
    return to_mandel(R * principal.asDiagonal() * R.transpose());
  }

  /// Descending principal values.
  Eigen::Vector3d principal(const Mandel6 &v)
  {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(to_matrix(v), Eigen::EigenvaluesOnly);
    return es.eigenvalues().reverse();
  }

  Mandel6 isotropic(double p)
  {
    Mandel6 v = Mandel6::Zero();
    v.head<3>().setConstant(p);
    return v;
  }

  /// In-situ state (inside the surface) and the strain increment reaching `trial`.
  struct Case
  {
    MohrCoulombPoint point;
    Mandel6          d_strain;
  };
  Case make_case(const MohrCoulombMaterial &m, const Mandel6 &trial, const Mandel6 &sigma0 = isotropic(-2 * MPa))
  {
    const Tangent6 C = isotropic_elastic_tangent(m.E, m.nu);
    return {MohrCoulombPoint(m, sigma0), C.inverse() * (trial - sigma0)};
  }

  Tangent6 fd_tangent(MohrCoulombPoint &p, const Mandel6 &d_strain, double h)
  {
    Tangent6 D;
    for (int k = 0; k < 6; ++k)
      {
        Mandel6 e = Mandel6::Zero();
        e[k]      = h;
        D.col(k)  = (p.update(d_strain + e).stress - p.update(d_strain - e).stress) / (2 * h);
      }
    p.update(d_strain);
    return D;
  }

  double f_principal(const MohrCoulombMaterial &m, double s1, double s3, double c)
  {
    return mohr_coulomb_yield_principal(s1, s3, c, m.phi_deg);
  }

  // Trial principal stresses (descending) that reach each return for `material()`.
  const Eigen::Vector3d trial_plane(-1 * MPa, -3 * MPa, -8 * MPa);
  const Eigen::Vector3d trial_left(-1 * MPa, -1.2 * MPa, -8 * MPa);
  const Eigen::Vector3d trial_right(1 * MPa, -9.5 * MPa, -10 * MPa);
  const Eigen::Vector3d trial_apex(3 * MPa, 2.5 * MPa, 2 * MPa);
} // namespace

// ---------------------------------------------------------------------------------------
TEST(MohrCoulomb, ElasticStepEqualsCdEps)
{
  // Tolerance 1e-12 relative: the elastic branch returns σ_n + C:Δε itself, only the
  // product's round-off.
  const auto       m  = material();
  const Mandel6    s0 = rotated({-2 * MPa, -3 * MPa, -4 * MPa});
  MohrCoulombPoint p(m, s0);
  Mandel6          de;
  de << 1e-4, -2e-4, 0.5e-4, 1e-4, -0.3e-4, 0.7e-4;
  const auto r = p.update(de);
  const auto C = isotropic_elastic_tangent(m.E, m.nu);
  EXPECT_LE((r.stress - (s0 + C * de)).norm(), 1e-12 * s0.norm());
  EXPECT_LE((r.tangent - C).norm(), 1e-12 * C.norm());
  EXPECT_FALSE(p.yielding());
  EXPECT_EQ(p.last_return(), ReturnType::elastic);
  EXPECT_EQ(p.equivalent_plastic_strain(), 0.0);
  EXPECT_STREQ(p.model_name(), "mohr_coulomb");
}

TEST(MohrCoulomb, ReturnsLieOnSurfaceOrderedAndTyped)
{
  // |f| ≤ 1e-10·max|σ_tr|: the returns are linear solves in principal space, so f is
  // zero to round-off of the eigen decomposition (~1e-15 relative); 1e-10 is a margin.
  struct Expect
  {
    Eigen::Vector3d trial;
    ReturnType      type;
  };
  for (double psi : {0.0, 10.0, 30.0})
    {
      const auto m = material(psi);
      for (const auto &[trial, type] :
           {Expect{trial_plane, ReturnType::plane}, Expect{trial_left, ReturnType::left_edge},
            Expect{trial_right, ReturnType::right_edge}, Expect{trial_apex, ReturnType::apex}})
        {
          SCOPED_TRACE("psi = " + std::to_string(psi) + ", expected " + to_string(type));
          const double scale = trial.cwiseAbs().maxCoeff();
          const auto   r     = mohr_coulomb_return(m, rotated(trial), 0.0);
          ASSERT_EQ(r.type, type) << to_string(r.type);
          const Eigen::Vector3d s = r.principal_stress;
          EXPECT_GE(s[0], s[1]);
          EXPECT_GE(s[1], s[2]);
          // The Mandel stress has these principal values.
          EXPECT_LE((principal(r.stress) - s).cwiseAbs().maxCoeff(), 1e-10 * scale);
          EXPECT_LE(std::abs(mohr_coulomb_yield(m, r.stress, r.eps_p)), 1e-10 * scale);
          EXPECT_LE(std::abs(f_principal(m, s[0], s[2], m.c)), 1e-10 * scale);
          EXPECT_GT(r.delta_gamma, 0.0);
          switch (type)
            {
              case ReturnType::left_edge: // second active plane f(σ2, σ3) and σ1 = σ2
                EXPECT_LE(std::abs(f_principal(m, s[1], s[2], m.c)), 1e-10 * scale);
                // σ1 = σ2 of the returned tensor itself (its own eigenvalues, not the ones assigned).
                EXPECT_LE(std::abs(principal(r.stress)[0] - principal(r.stress)[1]), 1e-10 * scale);
                EXPECT_GE(r.delta_gamma_a, 0.0);
                EXPECT_GE(r.delta_gamma_b, 0.0);
                break;
              case ReturnType::right_edge: // second active plane f(σ1, σ2) and σ2 = σ3
                EXPECT_LE(std::abs(f_principal(m, s[0], s[1], m.c)), 1e-10 * scale);
                EXPECT_LE(std::abs(principal(r.stress)[1] - principal(r.stress)[2]), 1e-10 * scale);
                EXPECT_GE(r.delta_gamma_a, 0.0);
                EXPECT_GE(r.delta_gamma_b, 0.0);
                break;
              case ReturnType::apex: // σ = c cotφ · 1
                for (int i = 0; i < 3; ++i)
                  EXPECT_NEAR(s[i], m.c / std::tan(m.phi_deg * deg), 1e-12 * scale);
                break;
              default:
                break;
            }
          // Principal directions are those of the trial (isotropy).
          const Eigen::Matrix3d S = to_matrix(r.stress), T = to_matrix(rotated(trial));
          EXPECT_LE((S * T - T * S).norm(), 1e-9 * scale * scale);
        }
    }
}

TEST(MohrCoulomb, ConsistentTangentMatchesFiniteDifferences)
{
  // Central differences, h = 1e-7 strain (strains here are ~1e-2): truncation
  // ~ (h / distance-to-kink)² ~ 1e-9, round-off ~ 1e-16·σ/(h·E) ~ 1e-10. Tolerance
  // 1e-6·‖C‖ in the Frobenius norm (the brief asks ≤ 1e-5).
  struct Item
  {
    const char     *name;
    Eigen::Vector3d trial;
    ReturnType      type;
  };
  const Eigen::Vector3d   elastic_trial(-1.5 * MPa, -2 * MPa, -2.6 * MPa);
  const std::vector<Item> items = {{"elastic", elastic_trial, ReturnType::elastic},
                                   {"plane", trial_plane, ReturnType::plane},
                                   {"left", trial_left, ReturnType::left_edge},
                                   {"right", trial_right, ReturnType::right_edge},
                                   {"apex", trial_apex, ReturnType::apex}};
  // Generic 3D axes, and plane-strain axes (z principal, rotation about z only).
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (double psi : {30.0, 10.0, 0.0})
    for (const auto &R : {rotation(), Rz})
      for (const auto &it : items)
        {
          const auto m = material(psi);
          SCOPED_TRACE(std::string(it.name) + ", psi = " + std::to_string(psi));
          auto       c = make_case(m, rotated(it.trial, R));
          const auto r = c.point.update(c.d_strain);
          ASSERT_EQ(c.point.last_return(), it.type);
          const Tangent6 D  = fd_tangent(c.point, c.d_strain, 1e-7);
          const double   nC = isotropic_elastic_tangent(m.E, m.nu).norm();
          EXPECT_LE((r.tangent - D).norm(), 1e-6 * nC) << "analytic\n" << r.tangent << "\nfd\n" << D;
          if (psi == 30.0 && it.type != ReturnType::apex) // associated: symmetric
            {
              EXPECT_LE((r.tangent - r.tangent.transpose()).norm(), 1e-10 * nC);
            }
          if (it.type == ReturnType::apex) // exact apex tangent without softening: 0
            {
              EXPECT_EQ(r.tangent.norm(), 0.0);
            }
        }
}

TEST(MohrCoulomb, TangentWithCoincidentTrialPrincipalValues)
{
  // Trial states with two (or three) equal principal values: the eigenprojection terms
  // use the limit formula / the exact 0 of an edge. Same FD tolerance as above.
  const auto   m  = material(10);
  const double nC = isotropic_elastic_tangent(m.E, m.nu).norm();
  struct Item
  {
    Eigen::Vector3d trial;
    ReturnType      type;
  };
  for (const auto &[trial, type] :
       {Item{{-1 * MPa, -1 * MPa, -8 * MPa}, ReturnType::left_edge},
        Item{{-1 * MPa, -8 * MPa, -8 * MPa}, ReturnType::right_edge},
        Item{{-2 * MPa, -2 * MPa, -2 * MPa}, ReturnType::elastic}, Item{{3 * MPa, 3 * MPa, 3 * MPa}, ReturnType::apex}})
    {
      SCOPED_TRACE(to_string(type));
      auto       c = make_case(m, rotated(trial), isotropic(-2.5 * MPa));
      const auto r = c.point.update(c.d_strain);
      ASSERT_EQ(c.point.last_return(), type);
      EXPECT_TRUE(r.tangent.allFinite());
      const Tangent6 D = fd_tangent(c.point, c.d_strain, 1e-7);
      EXPECT_LE((r.tangent - D).norm(), 1e-6 * nC) << "analytic\n" << r.tangent << "\nfd\n" << D;
    }
}

TEST(MohrCoulomb, NearlyCoincidentAndCohesionless)
{
  // (a) Trial principal values split by 1e-9·scale around the coincident left/right edge
  //     states: the tangent stays finite and equals the coincident one to ~1e-6 (the
  //     eigenvectors of a nearly repeated pair are arbitrary, the tangent is not).
  // (b) c = 0 (apex at the origin): returns on the surface, FD tangent as above.
  const auto   m  = material(10);
  const double nC = isotropic_elastic_tangent(m.E, m.nu).norm();
  for (const auto &[base, type] : {std::pair(Eigen::Vector3d(-1 * MPa, -1 * MPa, -8 * MPa), ReturnType::left_edge),
                                   std::pair(Eigen::Vector3d(-1 * MPa, -8 * MPa, -8 * MPa), ReturnType::right_edge)})
    {
      const auto r0 = mohr_coulomb_return(m, rotated(base), 0);
      for (double split : {1e-9, -1e-9, 1e-12})
        {
          Eigen::Vector3d t = base;
          t[type == ReturnType::left_edge ? 0 : 1] += split * 8 * MPa;
          const auto r = mohr_coulomb_return(m, rotated(t), 0);
          EXPECT_EQ(r.type, type);
          EXPECT_TRUE(r.tangent.allFinite());
          EXPECT_LE((r.tangent - r0.tangent).norm(), 1e-6 * nC) << "split " << split;
        }
    }
  auto mc = material(20);
  mc.c    = 0;
  for (const auto &[trial, type] : {std::pair(Eigen::Vector3d(-1 * MPa, -3 * MPa, -8 * MPa), ReturnType::plane),
                                    std::pair(Eigen::Vector3d(-1 * MPa, -1.2 * MPa, -8 * MPa), ReturnType::left_edge),
                                    std::pair(Eigen::Vector3d(1 * MPa, -9.5 * MPa, -10 * MPa), ReturnType::right_edge),
                                    std::pair(Eigen::Vector3d(1 * MPa, 0.8 * MPa, 0.5 * MPa), ReturnType::apex)})
    {
      SCOPED_TRACE(std::string("c = 0, ") + to_string(type));
      auto       c = make_case(mc, rotated(trial));
      const auto r = c.point.update(c.d_strain);
      ASSERT_EQ(c.point.last_return(), type);
      EXPECT_LE(std::abs(mohr_coulomb_yield(mc, r.stress, 0)), 1e-10 * trial.norm());
      if (type == ReturnType::apex)
        {
          EXPECT_LE(r.stress.norm(), 1e-10 * trial.norm());
        }
      const Tangent6 D = fd_tangent(c.point, c.d_strain, 1e-7);
      EXPECT_LE((r.tangent - D).norm(), 1e-6 * nC);
    }
}

TEST(MohrCoulomb, TangentWithSofteningMatchesFiniteDifferences)
{
  // Softening branch (H < 0) and residual branch; FD as above. The points are chosen
  // away from the kink ε̄p = (c − c_res)/|H| of c(ε̄p).
  auto m              = material(10);
  m.softening_modulus = -10 * MPa; // apex snap-back limit for ψ = 10°: ≈ −19 MPa
  m.c_residual        = 0.2 * MPa;
  m.validate();
  const double nC = isotropic_elastic_tangent(m.E, m.nu).norm();
  for (double eps_p0 : {0.0, 0.1})
    for (const auto &[trial, type] :
         {std::pair(trial_plane, ReturnType::plane), std::pair(trial_left, ReturnType::left_edge),
          std::pair(trial_right, ReturnType::right_edge), std::pair(trial_apex, ReturnType::apex)})
      {
        SCOPED_TRACE(std::string(to_string(type)) + ", eps_p0 = " + std::to_string(eps_p0));
        const Mandel6 st = rotated(trial);
        const auto    r  = mohr_coulomb_return(m, st, eps_p0);
        ASSERT_EQ(r.type, type);
        // On the surface with the updated cohesion.
        EXPECT_LE(std::abs(mohr_coulomb_yield(m, r.stress, r.eps_p)), 1e-10 * st.norm());
        if (eps_p0 == 0.0) // softened, still above the residual (away from the kink)
          {
            EXPECT_LT(m.cohesion(r.eps_p), m.c);
            EXPECT_GT(m.cohesion(r.eps_p), m.c_residual);
          }
        // FD with respect to the trial stress, then times C (same as w.r.t. Δε).
        const Tangent6 C = isotropic_elastic_tangent(m.E, m.nu);
        Tangent6       D;
        const double   h = 1e-7;
        for (int k = 0; k < 6; ++k)
          {
            const Mandel6 e = C.col(k) * h;
            D.col(k) = (mohr_coulomb_return(m, st + e, eps_p0).stress - mohr_coulomb_return(m, st - e, eps_p0).stress) /
                       (2 * h);
          }
        EXPECT_LE((r.tangent - D).norm(), 1e-6 * nC) << "analytic\n" << r.tangent << "\nfd\n" << D;
      }
}

TEST(MohrCoulomb, PlasticFlowFollowsDilatancyAngle)
{
  // Δε^p = S:(σ_tr − σ) = Δγ ∂g/∂σ. Plane: principal Δε^p = Δγ (1+sinψ, 0, −(1−sinψ)),
  // so tr Δε^p / (Δε^p_max − Δε^p_min) = sinψ, tr/(−Δε^p_min) = 2 sinψ/(1 − sinψ) and
  // Δε^p_mid = 0. Edges: right (σ2 = σ3) tr/Δε^p_max = 2 sinψ/(1 + sinψ); left
  // (σ1 = σ2) tr/(−Δε^p_min) = 2 sinψ/(1 − sinψ). Δε̄p = 2 cosφ·Δγ_total.
  // Tolerance 1e-10: closed-form linear algebra, round-off only.
  for (double psi : {0.0, 10.0, 20.0, 30.0})
    {
      const auto   m  = material(psi);
      const double sp = std::sin(psi * deg), cphi = std::cos(m.phi_deg * deg);
      for (const auto &[trial, type] :
           {std::pair(trial_plane, ReturnType::plane), std::pair(trial_left, ReturnType::left_edge),
            std::pair(trial_right, ReturnType::right_edge)})
        {
          SCOPED_TRACE(std::string(to_string(type)) + ", psi = " + std::to_string(psi));
          auto c = make_case(m, rotated(trial));
          c.point.update(c.d_strain);
          ASSERT_EQ(c.point.last_return(), type);
          const Mandel6         ep = c.point.plastic_strain();
          const Eigen::Vector3d e  = principal(ep);
          const double          tr = e.sum(), sc = e.cwiseAbs().maxCoeff();
          ASSERT_GT(sc, 1e-6);
          if (type == ReturnType::plane)
            {
              EXPECT_NEAR(tr / (e[0] - e[2]), sp, 1e-10);
              EXPECT_NEAR(tr / (-e[2]), 2 * sp / (1 - sp), 1e-10);
              EXPECT_NEAR(e[1], 0.0, 1e-10 * sc);
              EXPECT_NEAR(c.point.equivalent_plastic_strain(), cphi * (e[0] - e[2]), 1e-10 * sc);
            }
          else if (type == ReturnType::right_edge)
            {
              EXPECT_NEAR(tr / e[0], 2 * sp / (1 + sp), 1e-10);
              EXPECT_NEAR(c.point.equivalent_plastic_strain(), 2 * cphi * e[0] / (1 + sp), 1e-10 * sc);
            }
          else
            {
              EXPECT_NEAR(tr / (-e[2]), 2 * sp / (1 - sp), 1e-10);
              EXPECT_NEAR(c.point.equivalent_plastic_strain(), 2 * cphi * (-e[2]) / (1 - sp), 1e-10 * sc);
            }
          // Coaxial with the stress.
          const Eigen::Matrix3d S = to_matrix(c.point.trial_stress()), P = to_matrix(ep);
          EXPECT_LE((S * P - P * S).norm(), 1e-9 * S.norm() * P.norm());
        }
    }
}

TEST(MohrCoulomb, PlaneStrainPureShearLimit)
{
  // ψ = 0, in-situ −p0·1, Δε = t(1, −1, 0) with εzz = 0 (plane strain), committed steps.
  // The flow (1, 0, −1) is the imposed strain rate, so the stress freezes at first
  // yield: σ2 = σzz = −p0, (σ1 + σ3)/2 = −p0 and
  //     (σ1 − σ3)/2 = c cosφ − (σ1 + σ3)/2 · sinφ = c cosφ + p0 sinφ.
  // Tolerance 1e-10 relative (linear return, round-off only).
  const auto       m  = material(0);
  const double     p0 = 2 * MPa;
  MohrCoulombPoint p(m, isotropic(-p0));
  const double     tau = m.c * std::cos(m.phi_deg * deg) + p0 * std::sin(m.phi_deg * deg);
  Mandel6          dir = Mandel6::Zero();
  dir << 1, -1, 0, 0, 0, 0;
  for (int step = 0; step < 20; ++step)
    {
      p.update(1e-3 * dir);
      p.commit();
    }
  const Mandel6 s = p.committed_stress();
  EXPECT_TRUE(p.yielding());
  EXPECT_NEAR(s[0], -p0 + tau, 1e-10 * p0);
  EXPECT_NEAR(s[1], -p0 - tau, 1e-10 * p0);
  EXPECT_NEAR(s[2], -p0, 1e-10 * p0);
  EXPECT_NEAR(s.tail<3>().norm(), 0.0, 1e-10 * p0);
}

namespace
{
  /// Mixed control on one material point: the components in `stress_controlled` must
  /// equal `target`, the others take `strain` as given. Newton with the point's tangent
  /// (or C if `elastic_tangent`). Returns the residual history ‖R‖/scale.
  std::vector<double> mixed_control(MohrCoulombPoint &p, Mandel6 &strain, const Mandel6 &target,
                                    const std::vector<int> &free, bool elastic_tangent = false, int max_it = 60)
  {
    const int           n     = static_cast<int>(free.size());
    const double        scale = std::max(target.norm(), p.committed_stress().norm());
    const Tangent6      C     = isotropic_elastic_tangent(p.material().E, p.material().nu);
    std::vector<double> hist;
    for (int it = 0; it < max_it; ++it)
      {
        const auto      r = p.update(strain);
        Eigen::VectorXd R(n);
        Eigen::MatrixXd K(n, n);
        for (int a = 0; a < n; ++a)
          {
            R[a] = r.stress[free[a]] - target[free[a]];
            for (int b = 0; b < n; ++b)
              K(a, b) = elastic_tangent ? C(free[a], free[b]) : r.tangent(free[a], free[b]);
          }
        hist.push_back(R.norm() / scale);
        if (hist.back() < 1e-14)
          break;
        const Eigen::VectorXd d = K.partialPivLu().solve(-R);
        for (int a = 0; a < n; ++a)
          strain[free[a]] += d[a];
      }
    return hist;
  }

  /// Start of the Newton loop: the free strains of the elastic mixed problem.
  Mandel6 elastic_guess(const MohrCoulombMaterial &m, const Mandel6 &sigma0, Mandel6 strain, const Mandel6 &target,
                        const std::vector<int> &free)
  {
    const Tangent6 C = isotropic_elastic_tangent(m.E, m.nu);
    const int      n = static_cast<int>(free.size());
    for (int a = 0; a < n; ++a)
      strain[free[a]] = 0;
    const Mandel6   s = sigma0 + C * strain;
    Eigen::VectorXd R(n);
    Eigen::MatrixXd K(n, n);
    for (int a = 0; a < n; ++a)
      {
        R[a] = target[free[a]] - s[free[a]];
        for (int b = 0; b < n; ++b)
          K(a, b) = C(free[a], free[b]);
      }
    const Eigen::VectorXd d = K.partialPivLu().solve(R);
    for (int a = 0; a < n; ++a)
      strain[free[a]] = d[a];
    return strain;
  }
} // namespace

TEST(MohrCoulomb, PlaneStrainBiaxialLimitAndDilatancy)
{
  // Plane strain (εzz = 0), σyy = −p0 held by Newton on εyy, εxx driven in compression,
  // shear strains 0. At yield σyy = σ1, σzz = σ2, σxx = σ3 and f = 0 gives the limit
  //     σxx = (σ1 (1 + sinφ) − 2 c cosφ) / (1 − sinφ);
  // the flow (1+sinψ, 0, −(1−sinψ)) in (y, z, x) makes dεyy/dεxx = −(1+sinψ)/(1−sinψ)
  // once plastic, and σzz constant. With softening (H < 0) the limit uses c_residual.
  // Tolerances 1e-9 relative: Newton converged to 1e-14, the return to round-off.
  for (double psi : {0.0, 10.0, 30.0})
    for (bool soften : {false, true})
      {
        SCOPED_TRACE("psi = " + std::to_string(psi) + (soften ? ", softening" : ""));
        auto m = material(psi);
        if (soften)
          {
            m.softening_modulus = -10 * MPa;
            m.c_residual        = 0.3 * MPa;
          }
        const double        p0 = 2 * MPa;
        MohrCoulombPoint    p(m, isotropic(-p0));
        const double        sphi = std::sin(m.phi_deg * deg), cphi = std::cos(m.phi_deg * deg);
        const double        c_end  = soften ? m.c_residual : m.c;
        const double        s3     = (-p0 * (1 + sphi) - 2 * c_end * cphi) / (1 - sphi);
        Mandel6             target = isotropic(-p0);
        std::vector<double> exx, eyy, szz;
        for (int step = 1; step <= 60; ++step)
          {
            Mandel6 de      = Mandel6::Zero();
            de[0]           = -2e-3; // εxx increment; εyy solved for; εzz = 0
            target[0]       = 0;     // unused (εxx is strain-controlled)
            const auto hist = mixed_control(p, de, target, {1});
            ASSERT_LT(hist.back(), 1e-12);
            p.commit();
            exx.push_back((exx.empty() ? 0 : exx.back()) + de[0]);
            eyy.push_back((eyy.empty() ? 0 : eyy.back()) + de[1]);
            szz.push_back(p.committed_stress()[2]);
          }
        const Mandel6 s = p.committed_stress();
        EXPECT_TRUE(p.yielding());
        EXPECT_EQ(p.last_return(), ReturnType::plane);
        EXPECT_NEAR(s[1], -p0, 1e-9 * p0);
        EXPECT_NEAR(s[0], s3, 1e-9 * p0);
        EXPECT_LT(s[2], s[1]);
        EXPECT_GT(s[2], s[0]);
        const int n = static_cast<int>(exx.size());
        EXPECT_NEAR((eyy[n - 1] - eyy[n - 2]) / (exx[n - 1] - exx[n - 2]),
                    -(1 + std::sin(psi * deg)) / (1 - std::sin(psi * deg)), 1e-9);
        if (!soften)
          {
            EXPECT_NEAR(szz[n - 1], szz[n - 2], 1e-9 * p0);
          }
        else
          {
            EXPECT_GT(p.equivalent_plastic_strain(), (m.c - m.c_residual) / -m.softening_modulus);
          }
      }
}

TEST(MohrCoulomb, NewtonOnOnePointConvergesQuadratically)
{
  // Mixed control from the in-situ state −2 MPa·1, in 10 committed load steps: the
  // strain components not in `free` follow a prescribed path, the stress components in
  // `free` are held at the target; each step starts from the elastic mixed solution.
  //  - 3D with shear: εxx → −0.1, the other five stresses prescribed (rotating principal
  //    axes: exercises the eigenprojection terms; plane return);
  //  - plane strain (εzz free, σzz = −2 MPa; εxx, εyy prescribed, shear strains 0)
  //    ending on the left edge (σyy = σzz) and on the right edge (σxx = σyy).
  // With the consistent tangent, in the asymptotic range r_{k+1}/r_k² stays bounded
  // (residuals normalised by ‖σ‖; bound 10) and 1e-14 is reached in ≤ 8 iterations per
  // step; the elastic tangent (not consistent) converges only linearly and needs many
  // more. (Stress control of both equal stresses of an edge, or of any stress at the
  // apex, is singular by nature: the edge/apex tangent has the corresponding zero
  // stiffness. Hence the load steps, which keep the iterates out of those states.)
  struct Item
  {
    const char      *name;
    double           psi;
    Mandel6          strain, target;
    std::vector<int> free;
    ReturnType       type;
  };
  Mandel6 shear = isotropic(0), e3d = Mandel6::Zero(), eleft = Mandel6::Zero(), eright = Mandel6::Zero();
  shear << 0, -2 * MPa, -3 * MPa, sqrt2 * 0.3 * MPa, sqrt2 * 0.2 * MPa, sqrt2 * 0.5 * MPa;
  e3d[0]   = -0.1;
  eleft[0] = -0.1, eleft[1] = 0.03;
  eright[0] = -0.1, eright[1] = -0.04;
  const std::vector<int> f5 = {1, 2, 3, 4, 5}, fz = {2};
  const int              steps = 10;
  for (const Item &it : {Item{"3D shear, associated", 30.0, e3d, shear, f5, ReturnType::plane},
                         Item{"3D shear, psi = 10", 10.0, e3d, shear, f5, ReturnType::plane},
                         Item{"3D shear, psi = 0", 0.0, e3d, shear, f5, ReturnType::plane},
                         Item{"plane strain, left", 10.0, eleft, isotropic(-2 * MPa), fz, ReturnType::left_edge},
                         Item{"plane strain, right", 10.0, eright, isotropic(-2 * MPa), fz, ReturnType::right_edge}})
    {
      SCOPED_TRACE(it.name);
      const auto m        = material(it.psi);
      size_t     total[2] = {0, 0};
      for (bool elastic_tangent : {false, true})
        {
          MohrCoulombPoint p(m, isotropic(-2 * MPa));
          for (int step = 1; step <= steps; ++step)
            {
              Mandel6    de   = elastic_guess(m, p.committed_stress(), it.strain / steps, it.target, it.free);
              const auto hist = mixed_control(p, de, it.target, it.free, elastic_tangent, 500);
              total[elastic_tangent] += hist.size();
              ASSERT_LT(hist.back(), 1e-14) << "step " << step;
              p.commit();
              if (elastic_tangent)
                continue;
              if (step == steps)
                {
                  std::printf("  %-22s %-10s last step:", it.name, to_string(p.last_return()));
                  for (double r : hist)
                    std::printf(" %.1e", r);
                  std::printf("\n");
                }
              EXPECT_LE(hist.size(), 8u) << "step " << step;
              for (size_t k = 0; k + 1 < hist.size(); ++k)
                if (hist[k] < 1e-2 && hist[k + 1] > 1e-13)
                  {
                    EXPECT_LE(hist[k + 1] / (hist[k] * hist[k]), 10.0) << "step " << step << ", k = " << k;
                  }
            }
          if (!elastic_tangent)
            {
              EXPECT_EQ(p.last_return(), it.type);
              EXPECT_LE(std::abs(mohr_coulomb_yield(m, p.committed_stress(), 0.0)), 1e-10 * it.target.norm());
            }
        }
      std::printf("  %-22s residual evaluations: %zu consistent vs %zu elastic tangent\n", "", total[0], total[1]);
      EXPECT_GT(total[1], 2 * total[0]);
    }
}

TEST(MohrCoulomb, CommitRollbackAndClone)
{
  // Exact comparisons: no arithmetic between the states compared.
  const auto        m  = material(10);
  const Mandel6     s0 = isotropic(-2 * MPa);
  auto              c  = make_case(m, rotated(trial_plane), s0);
  MohrCoulombPoint &p  = c.point;

  auto r1 = p.update(c.d_strain);
  EXPECT_TRUE(p.yielding());
  EXPECT_EQ(p.committed_stress(), s0);   // update does not commit
  const auto r1b = p.update(c.d_strain); // same committed state → same answer
  EXPECT_EQ(r1.stress, r1b.stress);
  EXPECT_EQ(r1.tangent, r1b.tangent);
  const double ep1 = p.equivalent_plastic_strain();
  EXPECT_GT(ep1, 0.0);
  EXPECT_EQ(p.committed_equivalent_plastic_strain(), 0.0);

  p.rollback();
  EXPECT_FALSE(p.yielding());
  EXPECT_EQ(p.trial_stress(), s0);
  EXPECT_EQ(p.equivalent_plastic_strain(), 0.0);
  EXPECT_EQ(p.update(Mandel6::Zero()).stress, s0);

  p.update(c.d_strain);
  p.commit();
  EXPECT_EQ(p.committed_stress(), r1.stress);
  EXPECT_EQ(p.committed_equivalent_plastic_strain(), ep1);
  // Δε = 0 from a committed plastic state: stays there, elastic (f ≈ 0 to round-off).
  const auto r0 = p.update(Mandel6::Zero());
  EXPECT_LE((r0.stress - r1.stress).norm(), 1e-12 * r1.stress.norm());

  // Clone independence.
  auto q = p.clone();
  EXPECT_STREQ(q->model_name(), "mohr_coulomb");
  EXPECT_EQ(q->committed_stress(), p.committed_stress());
  Mandel6 de = Mandel6::Zero();
  de         = 0.5 * c.d_strain; // further plastic loading
  q->update(de);
  q->commit();
  EXPECT_NE(q->committed_stress(), p.committed_stress());
  EXPECT_EQ(p.committed_stress(), r1.stress);
  EXPECT_EQ(p.committed_equivalent_plastic_strain(), ep1);
  p.update(-de);
  p.rollback();
  EXPECT_GT(q->equivalent_plastic_strain(), ep1);
}

TEST(MohrCoulomb, ParameterValidation)
{
  auto expect_throw = [](auto modify, const char *param) {
    auto m = material();
    modify(m);
    try
      {
        m.validate();
        ADD_FAILURE() << param << " accepted";
      }
    catch (const mhbs::InputError &e)
      {
        EXPECT_EQ(e.parameter(), param) << e.what();
      }
    EXPECT_THROW(MohrCoulombPoint(m, Mandel6::Zero()), mhbs::InputError);
  };
  using M = MohrCoulombMaterial;
  expect_throw([](M &m) { m.E = 0; }, "E");
  expect_throw([](M &m) { m.E = -1; }, "E");
  expect_throw([](M &m) { m.nu = 0.5; }, "nu");
  expect_throw([](M &m) { m.nu = -0.1; }, "nu");
  expect_throw([](M &m) { m.c = -1; }, "c");
  expect_throw([](M &m) { m.phi_deg = 0; }, "phi");
  expect_throw([](M &m) { m.phi_deg = 90; }, "phi");
  expect_throw([](M &m) { m.psi_deg = 31; }, "psi");
  expect_throw([](M &m) { m.psi_deg = -1; }, "psi");
  expect_throw([](M &m) { m.softening_modulus = 1; }, "softening_modulus");
  expect_throw([](M &m) { m.softening_modulus = -1e12; }, "softening_modulus"); // snap-back
  expect_throw([](M &m) { m.c_residual = 2 * MPa; }, "c_residual");
  expect_throw([](M &m) { m.apex_stiffness_fraction = -0.1; }, "apex_stiffness_fraction");
  expect_throw([](M &m) { m.phi_deg = std::nan(""); }, "phi");
  EXPECT_NO_THROW(material().validate());
  auto m = material(30);
  m.c    = 0; // cohesionless sand is allowed
  EXPECT_NO_THROW(m.validate());

  EXPECT_THROW(LinearElasticPoint(0, 0.3), mhbs::InputError);
  EXPECT_THROW(LinearElasticPoint(1e8, 0.5), mhbs::InputError);
}

TEST(MohrCoulomb, ApexStiffnessFractionIsAddedOnlyAtApex)
{
  auto m                    = material(10);
  m.apex_stiffness_fraction = 1e-3;
  const Tangent6 C          = isotropic_elastic_tangent(m.E, m.nu);
  const auto     ra         = mohr_coulomb_return(m, rotated(trial_apex), 0);
  ASSERT_EQ(ra.type, ReturnType::apex);
  EXPECT_LE((ra.tangent - 1e-3 * C).norm(), 1e-12 * C.norm());
  const auto rp = mohr_coulomb_return(m, rotated(trial_plane), 0);
  const auto rq = mohr_coulomb_return(material(10), rotated(trial_plane), 0);
  EXPECT_EQ(rp.tangent, rq.tangent);
}

TEST(LinearElastic, UpdateCommitRollbackClone)
{
  // σ = σ0 + C:Δε to round-off (1e-12 relative).
  const Mandel6      s0 = rotated({-1 * MPa, -2 * MPa, -3 * MPa});
  LinearElasticPoint p(100e6, 0.25, s0);
  Mandel6            de;
  de << 1e-3, 2e-3, -1e-3, 0.5e-3, 0, -0.2e-3;
  const Tangent6 C = isotropic_elastic_tangent(100e6, 0.25);
  const auto     r = p.update(de);
  EXPECT_LE((r.stress - s0 - C * de).norm(), 1e-12 * s0.norm());
  EXPECT_EQ(r.tangent, C);
  EXPECT_EQ(p.committed_stress(), s0);
  auto q = p.clone();
  p.rollback();
  EXPECT_EQ(p.trial_stress(), s0);
  p.update(de);
  p.commit();
  EXPECT_EQ(p.committed_stress(), r.stress);
  EXPECT_EQ(q->committed_stress(), s0);
  EXPECT_STREQ(p.model_name(), "elastic");
  EXPECT_FALSE(p.yielding());
  EXPECT_EQ(p.equivalent_plastic_strain(), 0.0);
}

TEST(MohrCoulomb, InPlaneStrengthIgnoresSigmaZAndItsTangentMatchesFiniteDifferences)
{
  // σ = (−10, −4, −1) MPa (x, y, z; c = 0.3 MPa, φ = 25°): in plane t = 3 MPa,
  // s = 7 MPa, t_f = c cosφ + s sinφ = 3.23 MPa: elastic; with σz = −1 MPa the
  // minor stress, the 3D criterion sees (σ1, σ3) = (−1, −10): far outside.
  MohrCoulombMaterial m;
  m.E = 100e6, m.nu = 0.1, m.c = 0.3e6, m.phi_deg = 25.0, m.psi_deg = 5.0;
  MohrCoulombMaterial m3 = m;
  m.strength             = StrengthPlanes::in_plane;
  Mandel6 s              = Mandel6::Zero();
  s << -10e6, -4e6, -1e6, 0, 0, 0;
  EXPECT_LT(mohr_coulomb_yield(m, s, 0), 0.0);
  EXPECT_GT(mohr_coulomb_yield(m3, s, 0), 0.0);
  EXPECT_EQ(mohr_coulomb_return(m, s, 0).type, ReturnType::elastic);
  // Beyond the in-plane surface (rotated about z): a plane return onto f = 0
  // with no plastic σz flow, and beyond the in-plane apex (tension).
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double          nC = isotropic_elastic_tangent(m.E, m.nu).norm();
  for (const auto &[trial, type] : {std::pair(Eigen::Vector3d(-12e6, -1e6, -2e6), ReturnType::plane),
                                    std::pair(Eigen::Vector3d(1e6, -0.5e6, -3e6), ReturnType::plane),
                                    std::pair(Eigen::Vector3d(3e6, -1e6, 2.5e6), ReturnType::apex)})
    {
      // trial: (σ_a, σz, σ_b) with σ_a, σ_b in plane along the rotated x and y axes.
      const Eigen::Vector3d d(trial[0], trial[2], trial[1]);
      auto                  c = make_case(m, rotated(d, Rz));
      const auto            r = c.point.update(c.d_strain);
      SCOPED_TRACE(to_string(type));
      ASSERT_EQ(c.point.last_return(), type);
      if (type == ReturnType::plane)
        {
          EXPECT_LE(std::abs(mohr_coulomb_yield(m, r.stress, 0)), 1e-10 * trial.norm());
        }
      EXPECT_NEAR(c.point.plastic_strain()[2], 0.0, 1e-15) << "no plastic flow out of plane";
      EXPECT_LE((r.tangent - fd_tangent(c.point, c.d_strain, 1e-7)).norm(), 1e-6 * nC);
    }
}
