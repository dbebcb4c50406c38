#include "micro/biaxial_test.h"

#include "micro/input_error.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mhbs::micro
{
  namespace
  {
    double seconds_since(std::chrono::steady_clock::time_point t0)
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  } // namespace

  BiaxialTest::BiaxialTest(BiaxialSpec s)
    : spec_(std::move(s))
  {
    // The prepared sample and the copy each run shears.
    check_bonded_sample_spec(spec_, 2);
    require(spec_.strain_rate > 0, "test/strain_rate", spec_.strain_rate, "allowed: > 0");
    require(spec_.max_strain > 0 && spec_.max_strain < 0.5, "test/max_strain", spec_.max_strain, "allowed: (0, 0.5)");
    if (spec_.wall_kn <= 0)
      spec_.wall_kn = spec_.contact.kn;
  }

  void BiaxialTest::prepare(const BiaxialProgress &progress)
  {
    using namespace dem;
    const auto t0       = std::chrono::steady_clock::now();
    DemSystem &sys      = prepared_;
    sys.cell.walls.kn   = spec_.wall_kn;
    auto consolidate_to = [&](double p, const char *stage) {
      consolidate(sys, p, p, spec_.servo_gain, spec_.stress_tolerance, spec_.ufr_tolerance, spec_.max_equilibrium_steps,
                  [&](double f) {
                    if (progress)
                      progress(stage, f, 0.0);
                  });
    };
    const PreparedSample r = prepare_bonded_sample(sys, spec_, consolidate_to, [&](const std::string &stage, double f) {
      if (progress)
        progress(stage, f, 0.0);
    });
    d50_ = r.d50, e_p_ = r.e_p, beta_ = r.beta, S_MH_ = r.S_MH;
    prep_steps_   = sys.steps;
    prep_updates_ = sys.contact_updates;
    prep_time_    = seconds_since(t0);
  }

  BiaxialResult BiaxialTest::shear(const HydrateState &test_state, double sigma3, const BiaxialProgress &progress,
                                   const BiaxialSnapshot &snapshot) const
  {
    using namespace dem;
    require(sigma3 > 0, "state/sigma3", sigma3, "allowed: > 0 for a biaxial test");
    const auto    t0 = std::chrono::steady_clock::now();
    BiaxialResult res;
    res.test_state = test_state;
    res.sigma3     = sigma3;
    res.beta = beta_, res.S_MH = spec_.bonded ? S_MH_ : 0.0, res.e_p = e_p_;
    DemSystem           sys    = prepared_; // whole-state copy: plain vectors
    const std::uint64_t steps0 = sys.steps, updates0 = sys.contact_updates;

    // 4. σw switch: stiffness and strength from Eq 5 at the test state, forces kept.
    if (spec_.bonded)
      switch_bond_state(sys, beta_, test_state);
    res.bonds_formed = sys.bonds.size();
    sys.dt           = sys.critical_time_step(spec_.dt_safety);
    res.dt           = sys.dt;

    // 5. Isotropic consolidation to σ3'.
    consolidate(sys, sigma3, sigma3, spec_.servo_gain, spec_.stress_tolerance, spec_.ufr_tolerance,
                spec_.max_equilibrium_steps, [&](double f) {
                  if (progress)
                    progress("consolidate", f, 0.0);
                });

    // 6. Shear: platens close at ε̇·H0, lateral walls hold σ3'.
    const double        H0 = sys.cell.walls.height(), A0 = sys.cell.walls.width() * H0;
    const double        v     = spec_.strain_rate * H0;
    const std::uint64_t total = static_cast<std::uint64_t>(std::ceil(spec_.max_strain * H0 / (v * sys.dt)));
    const std::uint64_t every = std::max<std::uint64_t>(1, total / std::max(1, spec_.curve_points));
    std::vector<double> snaps = spec_.snapshot_strains;
    std::sort(snaps.begin(), snaps.end());
    std::size_t next_snap = 0;
    double      ufr_sum   = 0;
    auto        record    = [&]() {
      CurvePoint   c;
      const Stress w  = sys.cell.walls.stress();
      const Stress lw = sys.love_weber_stress();
      c.eps_a         = (H0 - sys.cell.walls.height()) / H0;
      c.eps_v         = (sys.cell.walls.width() * sys.cell.walls.height() - A0) / A0;
      c.sxx = w.xx, c.syy = w.yy, c.s = 0.5 * (w.xx + w.yy), c.t = 0.5 * (w.yy - w.xx);
      c.sxx_lw = lw.xx, c.syy_lw = lw.yy;
      c.intact_fraction = res.bonds_formed ? double(sys.bonds.intact) / res.bonds_formed : 0.0;
      c.coordination    = sys.coordination_number();
      c.ufr             = sys.unbalanced_force_ratio();
      res.curve.push_back(c);
      if (res.curve.size() > 1)
        {
          ufr_sum += c.ufr;
          res.ufr_max              = std::max(res.ufr_max, c.ufr);
          res.sigma3_max_deviation = std::max(res.sigma3_max_deviation, std::abs(c.sxx / sigma3 - 1));
        }
      while (snapshot && next_snap < snaps.size() && snaps[next_snap] <= c.eps_a + 1e-12)
        snapshot(snaps[next_snap++], sys);
    };
    record();
    sys.cell.walls.vel[wall_bottom] = 0.5 * v, sys.cell.walls.vel[wall_top] = -0.5 * v;
    for (std::uint64_t n = 1; n <= total; ++n)
      {
        servo_walls(sys, true, sigma3, spec_.servo_gain);
        sys.step();
        if (n % every == 0 || n == total)
          {
            record();
            if (progress)
              progress("shear", double(n) / total, res.curve.back().eps_a);
          }
      }
    while (snapshot && next_snap < snaps.size()) // strains beyond the end
      snapshot(snaps[next_snap++], sys);

    res.particles                = sys.particles.size();
    res.bonds_intact_end         = sys.bonds.intact;
    res.intact_bond_fraction_end = res.bonds_formed ? double(sys.bonds.intact) / res.bonds_formed : 0.0;
    for (std::size_t k = 0; k < sys.bonds.size(); ++k)
      ++res.breaks_by_mode[static_cast<int>(sys.bonds.mode[k])];
    res.breaks_by_mode[0] = 0;
    res.breaks            = sys.bonds.breaks;
    res.ufr_mean          = res.curve.size() > 1 ? ufr_sum / (res.curve.size() - 1) : 0.0;
    res.inertial_number   = spec_.strain_rate * d50_ * std::sqrt(spec_.sample.density * spec_.density_scaling / sigma3);
    res.steps             = prep_steps_ + (sys.steps - steps0);
    res.contact_updates   = prep_updates_ + (sys.contact_updates - updates0);
    res.wall_time_s       = prep_time_ + seconds_since(t0);
    evaluate_curve(res);
    return res;
  }

  void evaluate_curve(BiaxialResult &r)
  {
    const auto &c = r.curve;
    if (c.size() < 2)
      return;
    std::size_t ip = 0;
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c[k].t > c[ip].t)
        ip = k;
    r.peak_t               = c[ip].t;
    r.axial_strain_at_peak = c[ip].eps_a;
    // E50: secant of q = σyy − σxx from its start to half its peak.
    const double q0 = c[0].syy - c[0].sxx, qp = 2 * r.peak_t, qh = q0 + 0.5 * (qp - q0);
    for (std::size_t k = 1; k <= ip; ++k)
      {
        const double qa = c[k - 1].syy - c[k - 1].sxx, qb = c[k].syy - c[k].sxx;
        if (qb >= qh)
          {
            const double f = qb > qa ? (qh - qa) / (qb - qa) : 1.0;
            const double e = c[k - 1].eps_a + f * (c[k].eps_a - c[k - 1].eps_a);
            r.E50          = e > c[0].eps_a ? (qh - q0) / (e - c[0].eps_a) : 0.0;
            break;
          }
      }
    const double e_end = c.back().eps_a;
    double       sum   = 0;
    int          n     = 0;
    for (const auto &p : c)
      if (p.eps_a >= 0.9 * e_end)
        sum += p.t, ++n;
    r.residual_t   = n ? sum / n : 0.0;
    r.max_dilation = 0;
    for (const auto &p : c)
      r.max_dilation = std::max(r.max_dilation, p.eps_v);
    r.max_dilation_rate = 0;
    for (std::size_t a = 0, b = 0; a < c.size(); ++a)
      {
        while (b < c.size() && c[b].eps_a < c[a].eps_a + 0.01)
          ++b;
        if (b == c.size())
          break;
        r.max_dilation_rate = std::max(r.max_dilation_rate, (c[b].eps_v - c[a].eps_v) / (c[b].eps_a - c[a].eps_a));
      }
  }
} // namespace mhbs::micro
