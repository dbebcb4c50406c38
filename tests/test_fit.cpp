// Fits of the macroscopic laws: a synthetic campaign generated from known
// constants must give them back (exactly without noise, within the noise with it).
#include "fit/law_fits.h"
#include "fit/least_squares.h"
#include "micro/dem/rng.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

using namespace mhbs::fit;

namespace
{
  /// The paper's grid of states: σw 5–20 MPa, S_MH 0.3–0.5, σ3' 1–3 MPa, T 1–5 °C,
  /// ρ 0.88–0.92 g/cm³; E50, c, φ from the given constants, times (1 + noise·N(0,1)).
  std::vector<CampaignRecord> synthetic(const MacroLawConstants &k, double noise, bool use_eq12_family)
  {
    mhbs::micro::dem::Rng       rng(42); // portable: std::normal_distribution is implementation-defined
    std::vector<CampaignRecord> out;
    for (double sw : {5e6, 10e6, 15e6, 20e6})
      for (double S : {0.3, 0.4, 0.5})
        for (double s3 : {1e6, 2e6, 3e6})
          for (double T : {1.0, 5.0})
            for (double rho : {880.0, 920.0})
              {
                CampaignRecord r;
                r.state.hydrate = {sw, T, rho};
                r.state.S_MH    = S;
                r.state.sigma3  = s3;
                r.E50 = (use_eq12_family ? E50_eq12(r.state, k) : E50_eq8(r.state, k)) * (1 + noise * rng.normal());
                r.c   = (use_eq12_family ? cohesion_eq14(r.state, k) : cohesion_eq10a(r.state, k)) *
                      (1 + noise * rng.normal());
                r.phi = (use_eq12_family ? friction_angle_eq16(r.state, k) : friction_angle_eq10b(r.state, k)) *
                        (1 + noise * rng.normal());
                out.push_back(r);
              }
    return out;
  }

  const LawFit &find(const std::vector<LawFit> &fits, const std::string &law)
  {
    for (const auto &f : fits)
      if (f.law == law)
        return f;
    throw std::runtime_error("no fit " + law);
  }
} // namespace

TEST(LeastSquares, RecoversAnExponentialDecay)
{
  // y = 3 exp(−0.7 x) sampled exactly: LM from (1, 0.1) must land on (3, 0.7).
  const auto res = levenberg_marquardt(
      [](const Eigen::VectorXd &p, int i) { return p[0] * std::exp(-p[1] * 0.1 * i) - 3 * std::exp(-0.07 * i); }, 50,
      Eigen::Vector2d(1.0, 0.1));
  EXPECT_TRUE(res.converged);
  EXPECT_NEAR(res.params[0], 3.0, 1e-8);
  EXPECT_NEAR(res.params[1], 0.7, 1e-8);
  EXPECT_LT(res.rss, 1e-20);
}

TEST(LeastSquares, MovesAConstantThatStartsAtZeroInLargeUnits)
{
  // An offset in Pa on values ~1e9 Pa, started at 0: the first difference step
  // (1e-9 Pa) is below the values' round-off, a column of zeros; the step must
  // grow (the E50 transition law's t0). Relative residuals as fit_laws() uses.
  const auto res = levenberg_marquardt(
      [](const Eigen::VectorXd &p, int i) {
        const double x = 1e9 * (1 + i);
        return ((p[0] + p[1] * x) - (4e8 + 2 * x)) / 5e9;
      },
      20, Eigen::Vector2d(0.0, 1.0));
  EXPECT_TRUE(res.converged);
  EXPECT_NEAR(res.params[0] / 4e8, 1, 1e-6);
  EXPECT_NEAR(res.params[1], 2, 1e-9);
}

TEST(LawFits, ExactDataGivesTheConstantsBack)
{
  // The σw-only family (Eqs 8, 10a, 10b) and the E_MH/σtMH family (12, 14, 16)
  // from perturbed starts: noise-free data pins every constant to 1e-6 relative.
  const MacroLawConstants truth;
  for (bool family12 : {false, true})
    {
      const auto        data = synthetic(truth, 0.0, family12);
      MacroLawConstants k    = truth;
      for (double *p : {&k.A1, &k.A2, &k.A3, &k.A4, &k.B1, &k.B3, &k.C0, &k.C1, &k.C2, &k.a1, &k.a2, &k.a3, &k.b1,
                        &k.b2, &k.phi_host, &k.c1, &k.c2})
        *p *= 1.3; // start 30 % off
      const auto fits = fit_laws(data, k);
      for (const char *law : family12 ? std::vector<const char *>{"eq12", "eq14", "eq16"}
                                      : std::vector<const char *>{"eq8", "eq10a", "eq10b"})
        {
          const auto &f = find(fits, law);
          EXPECT_TRUE(f.converged) << law;
          EXPECT_GT(f.r2, 1 - 1e-10) << law;
        }
      const double tol = 1e-6;
      if (family12)
        {
          EXPECT_NEAR(k.a1 / truth.a1, 1, tol);
          EXPECT_NEAR(k.a2 / truth.a2, 1, tol);
          EXPECT_NEAR(k.a3 / truth.a3, 1, tol);
          EXPECT_NEAR(k.b1 / truth.b1, 1, tol);
          EXPECT_NEAR(k.b2 / truth.b2, 1, tol);
          EXPECT_NEAR(k.phi_host / truth.phi_host, 1, tol);
          EXPECT_NEAR(k.c1 / truth.c1, 1, tol);
          EXPECT_NEAR(k.c2 / truth.c2, 1, tol);
        }
      else
        {
          EXPECT_NEAR(k.A1 / truth.A1, 1, tol);
          EXPECT_NEAR(k.A3 / truth.A3, 1, tol);
          EXPECT_NEAR(k.A4 / truth.A4, 1, tol);
          EXPECT_NEAR(k.B1 / truth.B1, 1, tol);
          EXPECT_NEAR(k.C1 / truth.C1, 1, tol);
          EXPECT_NEAR(k.C2 / truth.C2, 1, tol);
        }
    }
}

TEST(LawFits, TransitionLawIsRecoveredFromItsOwnData)
{
  // The E50 law that is not the paper's: the bonded modulus below σ* = t4 σtMH
  // (S − S0)^t5, the sand's t0 + t1 σ3' above it (t1 given). Data made from known constants on
  // the campaign's grid (and a finer σ3' grid that resolves the transition) give
  // them back from the default start values; by hand at one state first.
  MacroLawConstants truth;
  truth.t0 = 3e8, truth.t1 = 180, truth.t2 = 14, truth.t3 = 0.1, truth.t4 = 0.45, truth.t5 = 0.25, truth.t6 = 5;
  MacroState s;
  s.hydrate = {10e6, 1.0, 900.0}, s.S_MH = 0.4, s.sigma3 = 2e6;
  const auto   h          = mhbs::micro::hydrate_properties_eq5(s.hydrate);
  const double sigma_star = 0.45 * h.sigma_t * std::pow(0.2, 0.25);
  EXPECT_NEAR(E50_transition(s, truth),
              3e8 + 180 * 2e6 + 14 * h.E * std::pow(0.2, 0.1) / (1 + std::pow(2e6 / sigma_star, 5)), 1e-6);
  std::vector<CampaignRecord> data;
  for (double sw : {5e6, 10e6, 20e6})
    for (double S : {0.3, 0.4, 0.5})
      for (double s3 : {0.5e6, 1e6, 1.5e6, 2e6, 2.5e6, 3e6})
        {
          CampaignRecord r;
          r.state.hydrate = {sw, 1.0, 900.0}, r.state.S_MH = S, r.state.sigma3 = s3;
          r.E50 = E50_transition(r.state, truth), r.c = r.phi = NAN;
          data.push_back(r);
        }
  MacroLawConstants k;
  k.t1 = truth.t1, k.t6 = truth.t6; // given, not fitted
  const auto  fits = fit_laws(data, k);
  const auto &f    = find(fits, "E50_transition");
  EXPECT_TRUE(f.converged);
  EXPECT_EQ(f.names.size(), 5u);
  EXPECT_GT(f.r2, 1 - 1e-10);
  for (auto [fitted, exact] :
       {std::pair{k.t0, truth.t0}, {k.t2, truth.t2}, {k.t3, truth.t3}, {k.t4, truth.t4}, {k.t5, truth.t5}})
    EXPECT_NEAR(fitted / exact, 1, 1e-6);
  // The given constants go into surrogate.prm beside the fitted ones: the file
  // means what the fit meant.
  const std::string prm = surrogate_prm(k, fits, "synthetic");
  EXPECT_NE(prm.find("set t1 = 180   # given"), std::string::npos) << prm;
  EXPECT_NE(prm.find("set t6 = 5   # given"), std::string::npos) << prm;

  // The sharpness freed (`fit/free = t6`): from the default start t6 = 10 the fit
  // finds 5 again, and surrogate.prm lists it once, as fitted.
  MacroLawConstants k6;
  k6.t1           = truth.t1;
  const auto  f6  = fit_laws(data, k6, {"t6"});
  const auto &tr6 = find(f6, "E50_transition");
  EXPECT_EQ(tr6.names.back(), "t6");
  EXPECT_NEAR(k6.t6 / truth.t6, 1, 1e-6);
  EXPECT_NEAR(k6.t4 / truth.t4, 1, 1e-6);
  const std::string prm6 = surrogate_prm(k6, f6, "synthetic");
  const auto        at6  = prm6.find("set t6 = ");
  ASSERT_NE(at6, std::string::npos) << prm6;
  EXPECT_EQ(prm6.find("set t6 = ", at6 + 1), std::string::npos) << prm6; // once
  EXPECT_LT(prm6.find("# ± ", at6), prm6.find('\n', at6)) << prm6;       // as fitted
  EXPECT_THROW(fit_laws(data, k6, {"t4"}), mhbs::InputError);            // fitted already: not a given constant
}

TEST(LawFits, LinearCohesionLawIsRecoveredFromItsOwnData)
{
  // c = pa (g1 σtMH/pa + g2 + g4 (S − S0))(S − S0)^g3 (not the paper's): by hand
  // at one state, then data on the campaign's grid (T and ρ varied, so that σtMH
  // is not σw) give the constants back from the default start (g4 = 0).
  MacroLawConstants truth;
  truth.g1 = 0.42, truth.g2 = -1.5, truth.g3 = 0.61, truth.g4 = 3.0;
  MacroState s;
  s.hydrate = {10e6, 1.0, 900.0}, s.S_MH = 0.4;
  const double pa = 1.01e5, st = mhbs::micro::hydrate_properties_eq5(s.hydrate).sigma_t;
  EXPECT_NEAR(cohesion_linear(s, truth), pa * (0.42 * st / pa - 1.5 + 3.0 * 0.2) * std::pow(0.2, 0.61), 1e-6);
  std::vector<CampaignRecord> data;
  for (auto r : synthetic(truth, 0.0, true))
    r.c = cohesion_linear(r.state, truth), data.push_back(r);
  MacroLawConstants k;
  const auto        fits = fit_laws(data, k);
  EXPECT_GT(find(fits, "c_linear").r2, 1 - 1e-10);
  for (auto [fitted, exact] : {std::pair{k.g1, truth.g1}, {k.g2, truth.g2}, {k.g3, truth.g3}, {k.g4, truth.g4}})
    EXPECT_NEAR(fitted / exact, 1, 1e-6);
}

TEST(LawFits, PhiDecayLawIsRecoveredFromItsOwnData)
{
  // φ = h0 + (h4 − h0) exp(−max(0, σtMH/pa − h2)(S − S0)^h3 / h1) (not the
  // paper's): by hand at one state, exactly the host's h4 below the threshold
  // strength h2, then its own data on the campaign's grid give h0–h3 back from
  // the default start with h4 given (unchanged by the fit).
  MacroLawConstants truth;
  truth.h0 = 15.5, truth.h1 = 4.5, truth.h2 = 25.0, truth.h3 = 0.9;
  MacroState s;
  s.hydrate = {10e6, 1.0, 900.0}, s.S_MH = 0.4;
  const double pa = 1.01e5, st = mhbs::micro::hydrate_properties_eq5(s.hydrate).sigma_t;
  ASSERT_GT(st / pa, truth.h2);
  EXPECT_NEAR(friction_angle_decay(s, truth),
              15.5 + (24.5 - 15.5) * std::exp(-(st / pa - 25.0) * std::pow(0.2, 0.9) / 4.5), 1e-12);
  MacroState weak      = s;
  weak.hydrate.sigma_w = 0.5e6; // σtMH ≈ 1.8 MPa < h2 pa = 2.5 MPa: no bond effect yet
  ASSERT_LT(mhbs::micro::hydrate_properties_eq5(weak.hydrate).sigma_t / pa, truth.h2);
  EXPECT_EQ(friction_angle_decay(weak, truth), truth.h4);
  std::vector<CampaignRecord> data;
  for (auto r : synthetic(truth, 0.0, true))
    r.phi = friction_angle_decay(r.state, truth), data.push_back(r);
  MacroLawConstants k;
  const auto        fits = fit_laws(data, k);
  EXPECT_GT(find(fits, "phi_decay").r2, 1 - 1e-10);
  for (auto [fitted, exact] : {std::pair{k.h0, truth.h0}, {k.h1, truth.h1}, {k.h2, truth.h2}, {k.h3, truth.h3}})
    EXPECT_NEAR(fitted / exact, 1, 1e-6);
  EXPECT_EQ(k.h4, truth.h4) << "h4 is given";
}

TEST(LawFits, NoisyDataGivesConstantsWithinTheirStandardErrors)
{
  // 1 % multiplicative noise on 144 tests: each fitted constant lies within 4
  // standard errors of the truth (a 4σ band fails by chance with p ≈ 6e-5).
  const MacroLawConstants truth;
  MacroLawConstants       k    = truth;
  const auto              fits = fit_laws(synthetic(truth, 0.01, true), k);
  for (const char *law : {"eq12", "eq14", "eq16"})
    {
      const auto &f = find(fits, law);
      EXPECT_GT(f.r2, 0.95) << law;
      for (std::size_t j = 0; j < f.names.size(); ++j)
        {
          const double exact = f.names[j] == "a1"         ? truth.a1
                               : f.names[j] == "a2"       ? truth.a2
                               : f.names[j] == "a3"       ? truth.a3
                               : f.names[j] == "b1"       ? truth.b1
                               : f.names[j] == "b2"       ? truth.b2
                               : f.names[j] == "phi_host" ? truth.phi_host
                               : f.names[j] == "c1"       ? truth.c1
                                                          : truth.c2;
          EXPECT_LT(std::abs(f.values[j] - exact), 4 * f.standard_errors[j] + 1e-12)
              << law << " " << f.names[j] << " = " << f.values[j] << " ± " << f.standard_errors[j];
        }
    }
}

TEST(LawFits, RowsRepeatingOneStrengthLineCountOnce)
{
  // A campaign writes c and φ of a peak line on each of its σ3' rows. Tripling every
  // row that way must leave the c and φ fits — points, constants, standard errors —
  // unchanged (counting the copies would shrink the errors by √3), while the same
  // line from another seed is an independent measurement and counts again.
  const MacroLawConstants     truth;
  std::vector<CampaignRecord> once;
  for (const auto &r : synthetic(truth, 0.01, true))
    if (r.state.sigma3 == 1e6)
      once.push_back(r);
  std::vector<CampaignRecord> tripled, two_seeds;
  for (auto r : once)
    for (double s3 : {1e6, 2e6, 3e6})
      {
        r.state.sigma3 = s3;
        tripled.push_back(r);
        for (long seed : {1, 2})
          r.seed = seed, two_seeds.push_back(r);
        r.seed = 0;
      }
  MacroLawConstants k1 = truth, k3 = truth, k2 = truth;
  const auto        f1 = fit_laws(once, k1), f3 = fit_laws(tripled, k3), f2 = fit_laws(two_seeds, k2);
  for (const char *law : {"eq14", "eq16"})
    {
      const auto &a = find(f1, law), &b = find(f3, law), &c = find(f2, law);
      EXPECT_EQ(b.points, a.points) << law;
      EXPECT_EQ(c.points, 2 * a.points) << law;
      for (std::size_t j = 0; j < a.names.size(); ++j)
        {
          EXPECT_NEAR(b.values[j], a.values[j], 1e-9 * std::abs(a.values[j])) << law;
          EXPECT_NEAR(b.standard_errors[j], a.standard_errors[j], 1e-6 * a.standard_errors[j]) << law;
        }
    }
  EXPECT_EQ(find(f3, "eq12").points, 3 * find(f1, "eq12").points); // E50 is per test
}

TEST(LawFits, LackOfFitAndTheMeansR2AgainstAnIndependentRegression)
{
  // φ of five states (S_MH, σw), three seeds each: the state means sit off the
  // linear φ law by o_g, the seeds at mean − d, mean, mean + d. The linear law is
  // linear in (f0, f1, f2), so with equal seeds per state its least-squares fit is
  // the regression of the means, solved here by QR; and with 5 − 3 = 2 degrees of
  // freedom of lack of fit, P(F > x) = (1 + 2x/d2)^(−d2/2) in closed form.
  // Tolerances: 1e-7 relative (the Levenberg–Marquardt fit converges to 1e-12).
  const double                                 pa = 1.01e5, d = 0.3; // p_a of the laws
  const std::vector<std::pair<double, double>> states{{0.3, 5e6}, {0.3, 20e6}, {0.4, 10e6}, {0.5, 5e6}, {0.5, 20e6}};
  for (const double off : {0.0, 1.5})
    {
      const double                offsets[5] = {off, -off, 0.5 * off, 0.0, -0.5 * off};
      std::vector<CampaignRecord> rows;
      Eigen::MatrixXd             X(5, 3);
      Eigen::VectorXd             means(5);
      for (int g = 0; g < 5; ++g)
        {
          CampaignRecord r;
          r.state.hydrate = {states[g].second, 1.0, 900.0};
          r.state.S_MH    = states[g].first;
          r.state.sigma3  = 1e6;
          r.E50 = NAN, r.c = NAN;
          const double st_pa = mhbs::micro::hydrate_properties_eq5(r.state.hydrate).sigma_t / pa;
          means[g]           = 25.0 - 12.0 * (r.state.S_MH - 0.2) - 0.07 * st_pa + offsets[g];
          X.row(g) << 1.0, -(r.state.S_MH - 0.2), -st_pa;
          for (int seed = 1; seed <= 3; ++seed)
            r.seed = seed, r.phi = means[g] + (seed - 2) * d, rows.push_back(r);
        }
      MacroLawConstants     k;
      const auto            fits = fit_laws(rows, k);
      const auto           &f    = find(fits, "phi_linear");
      const Eigen::VectorXd beta = X.colPivHouseholderQr().solve(means), lof = means - X * beta;
      double                ss_means = 0, grand = means.mean();
      for (int g = 0; g < 5; ++g)
        ss_means += (means[g] - grand) * (means[g] - grand);
      const double ss_pe = 5 * 2 * d * d, s2 = ss_pe / (15 - 5); // three seeds: (−d)² + 0 + d² per state
      EXPECT_EQ(f.points, 15);
      EXPECT_EQ(f.states, 5);
      EXPECT_NEAR(f.values[0], beta[0], 1e-7 * std::abs(beta[0]));
      EXPECT_NEAR(f.r2_ceiling, 1 - ss_pe / (3 * ss_means + ss_pe), 1e-7); // SS_tot = n SS_means + SS_pe
      EXPECT_NEAR(f.r2_means, 1 - lof.squaredNorm() / ss_means, 1e-7);
      EXPECT_NEAR(f.r2_means_expected, 1 - 2.0 / 5.0 * (5 * s2 / 3) / ss_means, 1e-7);
      const double F = (3 * lof.squaredNorm() / 2) / (ss_pe / 10);
      EXPECT_NEAR(f.lack_of_fit_F, F, 1e-7 * F + 1e-9) << "offset " << off;
      EXPECT_NEAR(f.lack_of_fit_p, std::pow(1 + 2 * F / 10, -5), 1e-7) << "offset " << off;
      if (off == 0)
        EXPECT_GT(f.lack_of_fit_p, 0.999); // on the law in the mean: no lack of fit
      else
        EXPECT_LT(f.lack_of_fit_p, 0.01); // 1.5° off (mostly absorbed by the fit) against a 0.3° seed scatter
    }
  // One point per state: no replicates, no statistics against the scatter.
  MacroLawConstants k;
  const auto        fits   = fit_laws(synthetic(k, 0.01, true), k);
  const auto       &single = find(fits, "eq12"); // E50: one test per state
  EXPECT_TRUE(std::isnan(single.r2_means) && std::isnan(single.lack_of_fit_p));
}

TEST(LawFits, TableRoundTripAndPrmOutput)
{
  const MacroLawConstants truth;
  auto                    data = synthetic(truth, 0.0, true);
  data[7].seed                 = 12345;
  const std::string path       = testing::TempDir() + "mhbs_campaign.csv";
  {
    std::ofstream f(path);
    f << "# synthetic\n" << campaign_table_header();
    for (const auto &r : data)
      f << campaign_table_row(r);
  }
  const auto back = read_campaign_table(path);
  ASSERT_EQ(back.size(), data.size());
  EXPECT_DOUBLE_EQ(back[7].E50, data[7].E50);
  EXPECT_DOUBLE_EQ(back[7].state.hydrate.rho, data[7].state.hydrate.rho);
  EXPECT_EQ(back[7].seed, 12345);
  EXPECT_EQ(back[6].seed, 0);
  MacroLawConstants k    = truth;
  const auto        fits = fit_laws(back, k);
  const std::string prm  = surrogate_prm(k, fits, path);
  EXPECT_NE(prm.find("subsection laws"), std::string::npos);
  EXPECT_NE(prm.find("set a2 = "), std::string::npos);
  EXPECT_THROW(read_campaign_table("/nonexistent.csv"), mhbs::InputError);
  {
    std::ofstream f(path);
    f << "sigma_w[Pa],T[degC]\n1,2\n";
  }
  EXPECT_THROW(read_campaign_table(path), mhbs::InputError);
}

namespace
{
  std::string table_error(const std::string &name, const std::string &text)
  {
    const std::string path = testing::TempDir() + "mhbs_table_" + name + ".csv";
    std::ofstream(path) << text;
    try
      {
        read_campaign_table(path);
      }
    catch (const mhbs::InputError &e)
      {
        return e.what();
      }
    return "";
  }
  const std::string header = "sigma_w[Pa],T[degC],rho[kg/m^3],S_MH[-],sigma3[Pa],E50[Pa],c[Pa],phi[deg]\n";
} // namespace

TEST(CampaignTable, NonFiniteAndUnstableRowsNameFileLineAndColumn)
{
  // Issue 7, item 11.
  const std::string ok = "10e6,1,900,0.4,1e6,1e8,6e5,19\n";
  EXPECT_EQ(table_error("ok", header + ok + "20e6,1,900,0.4,1e6,1.2e8,nan,\n"), "");
  auto msg = table_error("inf", header + ok + "10e6,1,900,0.4,1e6,inf,6e5,19\n");
  EXPECT_NE(msg.find(":3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("E50"), std::string::npos) << msg;
  msg = table_error("hex", header + "0x989680,1,900,0.4,1e6,1e8,6e5,19\n");
  EXPECT_NE(msg.find(":2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sigma_w"), std::string::npos) << msg;
  msg = table_error("unstable", header + ok + ok + "2e6,1,900,0.4,1e6,1e8,6e5,19\n");
  EXPECT_NE(msg.find(":4:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sigma_w"), std::string::npos) << msg;
  EXPECT_NE(msg.find("P_eq"), std::string::npos) << msg;
  msg = table_error("missing_state", header + "10e6,1,,0.4,1e6,1e8,6e5,19\n");
  EXPECT_NE(msg.find("rho"), std::string::npos) << msg;
  // The optional seed column: an integer.
  const std::string with_seed = header.substr(0, header.size() - 1) + ",seed[-]\n";
  EXPECT_EQ(table_error("seed_ok", with_seed + "10e6,1,900,0.4,1e6,1e8,6e5,19,3\n"), "");
  msg = table_error("seed_bad", with_seed + "10e6,1,900,0.4,1e6,1e8,6e5,19,1.5\n");
  EXPECT_NE(msg.find(":2: column seed"), std::string::npos) << msg;
}

TEST(CampaignTable, BomAndCrlfAreAcceptedMessagesAreOneLine)
{
  const std::string path = testing::TempDir() + "mhbs_table_bom.csv";
  std::ofstream(path) << "\xEF\xBB\xBF# made on Windows\r\n"
                      << header.substr(0, header.size() - 1) << "\r\n"
                      << "10e6,1,900,0.4,1e6,1e8,6e5,19\r\n";
  const auto rows = read_campaign_table(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].phi, 19);
  const auto msg = table_error("missing_column", "sigma_w[Pa],T[degC]\n1,2\n");
  EXPECT_NE(msg.find("missing column"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}
