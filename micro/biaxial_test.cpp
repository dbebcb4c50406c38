#include "micro/biaxial_test.h"

#include "micro/input_error.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace mhbs::micro
{
  namespace
  {
    double seconds_since(std::chrono::steady_clock::time_point t0)
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    /// Elastic energy stored in the grain contacts, the intact bonds and the wall
    /// contacts [J/m]: ½f²/k for every spring.
    double stored_elastic_energy(const dem::DemSystem &sys)
    {
      using namespace dem;
      double      e = 0;
      const auto &c = sys.contact;
      for (std::size_t k = 0; k < sys.pairs.size(); ++k)
        if (sys.pairs.fn[k] != 0)
          e += 0.5 * sys.pairs.fn[k] * sys.pairs.fn[k] / c.kn +
               (c.ks > 0 ? 0.5 * sys.pairs.fs[k] * sys.pairs.fs[k] / c.ks : 0.0);
      for (std::size_t k = 0; k < sys.bonds.size(); ++k)
        if (sys.bonds.state[k].intact)
          {
            const BondParameters &p = sys.bonds.params[k];
            const BondState      &b = sys.bonds.state[k];
            e += 0.5 * (b.Fn * b.Fn / p.kn + b.Fs * b.Fs / p.ks + b.M * b.M / p.kr);
          }
      const Walls     &w = sys.cell.walls;
      const Particles &p = sys.particles;
      for (std::size_t k = 0; k < p.size(); ++k)
        {
          const double ov[4] = {p.r[k] - (p.x[k] - w.pos[wall_left]), p.r[k] - (w.pos[wall_right] - p.x[k]),
                                p.r[k] - (p.y[k] - w.pos[wall_bottom]), p.r[k] - (w.pos[wall_top] - p.y[k])};
          for (double o : ov)
            if (o > 0)
              e += 0.5 * w.kn * o * o;
        }
      return e;
    }
  } // namespace

  StepResponse::StepResponse(double eps0, double q0, double secant_strain, double tangent_from, double tangent_to)
    : eps0_(eps0)
    , q0_(q0)
    , eps_s_(secant_strain)
    , t_from_(tangent_from)
    , t_to_(tangent_to)
    , eps_last_(eps0)
    , q_last_(q0)
    , q_max_(q0)
    , eps_max_(eps0)
  {}

  void StepResponse::add(double eps, double q)
  {
    const double x = eps - eps0_;
    if (secant_ == 0 && x >= eps_s_ && eps > eps_last_)
      {
        const double f  = (eps0_ + eps_s_ - eps_last_) / (eps - eps_last_);
        const double qs = q_last_ + f * (q - q_last_);
        secant_         = (qs - q0_) / eps_s_;
      }
    if (x >= t_from_ && x <= t_to_)
      {
        fit_.add(x, q - q0_);
        (2 * x < t_from_ + t_to_ ? first_half_ : second_half_).add(x, q - q0_);
      }
    if (q > q_max_)
      {
        rec_.push_back({eps_last_, q_last_, eps, q});
        q_max_ = q, eps_max_ = eps;
        // A final peak is ≥ q_max_: its half level is ≥ this one, so the
        // records below it are never the first crossing of a half level.
        const double level = q0_ + 0.5 * (q_max_ - q0_);
        while (rec_[head_].q < level)
          ++head_;
        if (head_ > 1024 && 2 * head_ > rec_.size())
          rec_.erase(rec_.begin(), rec_.begin() + static_cast<std::ptrdiff_t>(head_)), head_ = 0;
        max_stored_ = std::max(max_stored_, rec_.size() - head_);
      }
    eps_last_ = eps, q_last_ = q;
  }

  double StepResponse::E50() const
  {
    if (!(q_max_ > q0_))
      return 0.0;
    const double level = q0_ + 0.5 * (q_max_ - q0_);
    for (std::size_t k = head_; k < rec_.size(); ++k)
      if (rec_[k].q >= level)
        {
          const Record &r = rec_[k];
          const double  f = (level - r.q_prev) / (r.q - r.q_prev); // q_prev < level <= q
          const double  e = r.eps_prev + f * (r.eps - r.eps_prev) - eps0_;
          return e > 0 ? (level - q0_) / e : 0.0;
        }
    return 0.0;
  }

  void StepResponse::LineFit::add(double x, double y)
  {
    // Welford's update of the means and co-moments of (x, y).
    n += 1;
    const double dx = x - mx;
    mx += dx / n;
    my += (y - my) / n;
    cxx += dx * (x - mx);
    cxy += dx * (y - my);
  }

  double StepResponse::tangent() const { return fit_.slope(); }

  double StepResponse::tangent_spread() const
  {
    const double e = tangent();
    if (first_half_.n < 2 || second_half_.n < 2 || e == 0)
      return std::nan("");
    return std::abs(first_half_.slope() - second_half_.slope()) / std::abs(e);
  }

  BiaxialTest::BiaxialTest(BiaxialSpec s)
    : spec_(std::move(s))
  {
    // The prepared sample and the copy each run shears.
    check_bonded_sample_spec(spec_, 2);
    require(spec_.strain_rate > 0, "test/strain_rate", spec_.strain_rate, "allowed: > 0");
    require(spec_.relax_ufr_tolerance > 0, "test/relax_ufr_tolerance", spec_.relax_ufr_tolerance, "allowed: > 0");
    require(spec_.relax_check_steps > 0, "test/relax_check_steps", double(spec_.relax_check_steps), "allowed: > 0");
    require(spec_.adaptive_ufr >= 0, "test/adaptive_ufr", spec_.adaptive_ufr, "allowed: >= 0 (0: constant rate)");
    if (spec_.adaptive_ufr > 0)
      require(spec_.min_strain_rate > 0 && spec_.min_strain_rate <= spec_.strain_rate, "test/min_strain_rate",
              spec_.min_strain_rate, "allowed: 0 < x <= test/strain_rate = " + to_string_exact(spec_.strain_rate));
    require(spec_.relax_increment >= 0, "test/relax_increment", spec_.relax_increment, "allowed: >= 0 (0: none)");
    require(spec_.max_strain > 0 && spec_.max_strain < 0.5, "test/max_strain", spec_.max_strain, "allowed: (0, 0.5)");
    require(spec_.secant_strain > 0 && spec_.secant_strain < 0.5, "test/secant_strain", spec_.secant_strain,
            "allowed: (0, 0.5)");
    require(spec_.tangent_from >= 0 && spec_.tangent_from < spec_.tangent_to, "test/tangent_from", spec_.tangent_from,
            "allowed: 0 <= test/tangent_from < test/tangent_to = " + to_string_exact(spec_.tangent_to));
    if (spec_.wall_kn <= 0)
      spec_.wall_kn = spec_.contact.kn;
  }

  void BiaxialTest::consolidate_walls(dem::DemSystem &sys, double p, const char *stage,
                                      const BiaxialProgress &progress) const
  {
    // Bounded by test/max_equilibrium_steps; a stage that cannot reach its
    // stress ends the run with the parameters that made it impossible.
    const std::uint64_t n = consolidate(sys, p, p, spec_.servo_gain, spec_.stress_tolerance, spec_.ufr_tolerance,
                                        spec_.max_equilibrium_steps, [&](double f) {
                                          if (progress)
                                            progress(stage, f, 0.0);
                                        });
    if (n >= spec_.max_equilibrium_steps)
      throw InputError("biaxial preparation: stage '" + std::string(stage) + "' did not reach " + to_string_exact(p) +
                       " Pa within " + std::to_string(spec_.max_equilibrium_steps) +
                       " DEM steps (contact/kn = " + to_string_exact(spec_.contact.kn) +
                       " N/m^2, test/sigma_consolidation = " + to_string_exact(spec_.sigma_consolidation) +
                       " Pa, sample/porosity = " + to_string_exact(spec_.sample.porosity) +
                       "); allowed: a grain stiffness and stresses the sample resolves (the defaults do)");
  }

  void BiaxialTest::prepare(const BiaxialProgress &progress)
  {
    using namespace dem;
    const auto t0          = std::chrono::steady_clock::now();
    DemSystem &sys         = prepared_;
    sys.cell.walls.kn      = spec_.wall_kn;
    auto consolidate_to    = [&](double p, const char *stage) { consolidate_walls(sys, p, stage, progress); };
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
    check_resolvable_stress(sigma3, spec_.contact.kn, "state/sigma3", "contact/kn");
    const auto    t0 = std::chrono::steady_clock::now();
    BiaxialResult res;
    res.test_state = test_state;
    res.sigma3     = sigma3;
    res.beta = beta_, res.S_MH = spec_.bonded ? S_MH_ : 0.0, res.e_p = e_p_;
    DemSystem           sys    = prepared_; // whole-state copy: plain vectors
    const std::uint64_t steps0 = sys.steps, updates0 = sys.contact_updates, rebuilds0 = sys.rebuilds;

    // 4. σw switch: stiffness and strength from Eq 5 at the test state, forces kept.
    if (spec_.bonded)
      switch_bond_state(sys, beta_, test_state, spec_.bond_stiffness_factor);
    res.bonds_formed = sys.bonds.size();
    sys.dt           = sys.critical_time_step(spec_.dt_safety);
    res.dt           = sys.dt;

    // 5. Isotropic consolidation to σ3'.
    consolidate_walls(sys, sigma3, "consolidate", progress);
    res.consolidation_broken_fraction =
        res.bonds_formed ? double(res.bonds_formed - sys.bonds.intact) / res.bonds_formed : 0.0;

    // 6. Shear: platens close at ε̇·H0, lateral walls hold σ3'.
    const double        H0 = sys.cell.walls.height(), A0 = sys.cell.walls.width() * H0;
    const double        v     = spec_.strain_rate * H0;
    const std::uint64_t total = static_cast<std::uint64_t>(std::ceil(spec_.max_strain * H0 / (v * sys.dt)));
    const std::uint64_t every = std::max<std::uint64_t>(1, total / std::max(1, spec_.curve_points));
    std::vector<double> snaps = spec_.snapshot_strains;
    std::sort(snaps.begin(), snaps.end());
    std::size_t next_snap = 0;
    double      ufr_sum   = 0;
    // The state at the best curve point so far: the hold of the rate indicator
    // starts from it (a copy, so the test itself is untouched).
    DemSystem peak_state;
    double    peak_curve_t = -std::numeric_limits<double>::infinity();
    auto      record       = [&]() {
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
      if (spec_.hold_steps > 0 && c.t > peak_curve_t)
        peak_state = sys, peak_curve_t = c.t;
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
    const auto   q_of = [](const Stress &w) { return w.yy - w.xx; };
    StepResponse fine(res.curve.front().eps_a, q_of(sys.cell.walls.stress()), spec_.secant_strain, spec_.tangent_from,
                      spec_.tangent_to);
    const auto   feed = [&] { fine.add((H0 - sys.cell.walls.height()) / H0, q_of(sys.cell.walls.stress())); };
    const auto   move = [&](double vp) {
      sys.cell.walls.vel[wall_bottom] = 0.5 * vp, sys.cell.walls.vel[wall_top] = -0.5 * vp;
    };
    // A pause: platens stopped, lateral servo on, until the unbalanced-force ratio
    // is below its tolerance (checked every relax_check_steps) or max_relax_steps.
    const auto pause = [&](double v_after) {
      move(0);
      std::uint64_t k       = 0;
      bool          relaxed = false;
      while (k < spec_.max_relax_steps && !relaxed)
        {
          const std::uint64_t m = std::min(spec_.relax_check_steps, spec_.max_relax_steps - k);
          for (std::uint64_t j = 0; j < m; ++j)
            {
              servo_walls(sys, true, sigma3, spec_.servo_gain);
              sys.step();
              feed();
            }
          k += m;
          relaxed = sys.unbalanced_force_ratio() < spec_.relax_ufr_tolerance;
        }
      res.relax_steps += k, ++res.pauses;
      if (!relaxed)
        ++res.unrelaxed_pauses;
      move(v_after);
    };
    const double        eps_step = v * sys.dt / H0; // axial strain of one loading step at the full rate
    const std::uint64_t incr_steps =
        spec_.relax_increment > 0 ? std::max<std::uint64_t>(1, std::llround(spec_.relax_increment / eps_step)) : 0;
    // The loading progress p counts steps at the full rate (exact integers at a
    // constant rate, so those runs record where they always did): a curve point
    // every `every` of them, the end at `total`. f is the platen rate over
    // strain_rate; the adaptive rule halves it when the unbalanced-force ratio
    // exceeds adaptive_ufr and raises it by 1/4 below half of that.
    const bool    adaptive = spec_.adaptive_ufr > 0;
    const double  f_min    = adaptive ? spec_.min_strain_rate / spec_.strain_rate : 1.0;
    double        f = 1, p = 0;
    std::uint64_t n = 0, next_record = every, next_increment = incr_steps;
    move(v);
    while (p < double(total))
      {
        servo_walls(sys, true, sigma3, spec_.servo_gain);
        const std::size_t intact = sys.bonds.intact;
        sys.step();
        feed();
        ++n, p += f;
        const bool broke = sys.bonds.intact != intact;
        if (adaptive && n % spec_.relax_check_steps == 0)
          {
            const double u = sys.unbalanced_force_ratio();
            if (u > spec_.adaptive_ufr)
              f = std::max(f_min, 0.5 * f);
            else if (u < 0.5 * spec_.adaptive_ufr)
              f = std::min(1.0, 1.25 * f);
            move(f * v);
          }
        const bool end = p >= double(total);
        if (!end && spec_.pause_on_break && broke)
          pause(f * v);
        if (incr_steps && p >= double(next_increment))
          {
            next_increment += incr_steps;
            if (!end)
              pause(f * v);
          }
        if (p >= double(next_record) || end)
          {
            next_record += every;
            record();
            if (progress)
              progress("shear", std::min(1.0, p / double(total)), res.curve.back().eps_a);
          }
      }
    res.loading_steps    = n;
    res.mean_strain_rate = res.curve.back().eps_a / (double(n + res.relax_steps) * sys.dt);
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
    res.shear_rebuilds    = sys.rebuilds - rebuilds0;
    evaluate_curve(res);
    res.E50                       = fine.E50();
    res.E_secant                  = fine.secant();
    res.E_tangent                 = fine.tangent();
    res.E_tangent_spread          = fine.tangent_spread();
    res.peak_t_step               = 0.5 * fine.peak_q();
    res.axial_strain_at_peak_step = fine.strain_at_peak();
    res.step_record_max           = fine.max_stored();

    // Rate indicators at the curve's peak, on the copy of that state.
    if (spec_.hold_steps > 0 && std::isfinite(peak_curve_t))
      {
        DemSystem   &h  = peak_state;
        const double ek = h.kinetic_energy(), ee = stored_elastic_energy(h);
        res.kinetic_energy_fraction_peak = ee > 0 ? ek / ee : 0.0;
        const std::size_t intact0        = h.bonds.intact;
        h.cell.walls.vel[wall_bottom] = 0, h.cell.walls.vel[wall_top] = 0;
        for (std::uint64_t n = 0; n < spec_.hold_steps; ++n)
          {
            servo_walls(h, true, sigma3, spec_.servo_gain);
            h.step();
          }
        const Stress w           = h.cell.walls.stress();
        res.hold_t_drop          = peak_curve_t > 0 ? 1 - 0.5 * (w.yy - w.xx) / peak_curve_t : 0.0;
        res.hold_broken_fraction = res.bonds_formed ? double(intact0 - h.bonds.intact) / res.bonds_formed : 0.0;
      }
    res.wall_time_s = prep_time_ + seconds_since(t0);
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
            r.E50_curve    = e > c[0].eps_a ? (qh - q0) / (e - c[0].eps_a) : 0.0;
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
