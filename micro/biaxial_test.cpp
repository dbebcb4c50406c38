#include "micro/biaxial_test.h"

#include "micro/input_error.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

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
    if (n >= spec_.max_equilibrium_steps && !spec_.accept_unconverged_consolidation)
      throw InputError("biaxial preparation: stage '" + std::string(stage) + "' did not reach " + to_string_exact(p) +
                       " Pa within test/max_equilibrium_steps = " + std::to_string(spec_.max_equilibrium_steps) +
                       " DEM steps (contact/kn = " + to_string_exact(spec_.contact.kn) +
                       " N/m^2, test/sigma_consolidation = " + to_string_exact(spec_.sigma_consolidation) +
                       " Pa, sample/porosity = " + to_string_exact(spec_.sample.porosity) +
                       "); allowed: more test/max_equilibrium_steps, or a grain stiffness and stresses the sample "
                       "resolves (the defaults do)");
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

  namespace
  {
    using dem::DemSystem;
    using dem::Stress;

    /// Stage 6 of a biaxial test: the platens close at ε̇·H0 while the lateral
    /// walls hold σ3'; curve points, pauses (after a break or an increment), the
    /// adaptive rate rule, and a copy of the state at the curve's peak for the
    /// rate indicators' hold.
    class Shear
    {
    public:
      Shear(const BiaxialSpec &spec, DemSystem &sys, BiaxialResult &res, const BiaxialProgress &progress,
            const BiaxialSnapshot &snapshot)
        : spec_(spec)
        , sys_(sys)
        , res_(res)
        , progress_(progress)
        , snapshot_(snapshot)
        , sigma3_(res.sigma3)
        , H0_(sys.cell.walls.height())
        , A0_(sys.cell.walls.width() * H0_)
        , v_(spec.strain_rate * H0_)
        , total_(static_cast<std::uint64_t>(std::ceil(spec.max_strain * H0_ / (v_ * sys.dt))))
        , every_(std::max<std::uint64_t>(1, total_ / std::max(1, spec.curve_points)))
        , snaps_(spec.snapshot_strains)
      {
        std::sort(snaps_.begin(), snaps_.end());
      }

      /// The loading loop to max_strain, then the snapshots beyond the end.
      void load();
      /// Rate indicators at the curve's peak: hold the copied peak state for hold_steps.
      void                hold_at_peak();
      const StepResponse &step_response() const { return *fine_; }
      double              ufr_sum() const { return ufr_sum_; }

    private:
      void record();
      void feed() { fine_->add((H0_ - sys_.cell.walls.height()) / H0_, q_of(sys_.cell.walls.stress())); }
      void move(double vp)
      {
        sys_.cell.walls.vel[dem::wall_bottom] = 0.5 * vp, sys_.cell.walls.vel[dem::wall_top] = -0.5 * vp;
      }
      void          pause(double v_after);
      static double q_of(const Stress &w) { return w.yy - w.xx; }

      const BiaxialSpec          &spec_;
      DemSystem                  &sys_;
      BiaxialResult              &res_;
      const BiaxialProgress      &progress_;
      const BiaxialSnapshot      &snapshot_;
      const double                sigma3_, H0_, A0_, v_;
      const std::uint64_t         total_, every_;
      std::vector<double>         snaps_;
      std::size_t                 next_snap_ = 0;
      double                      ufr_sum_   = 0;
      DemSystem                   peak_state_; // the state at the best curve point so far (a copy)
      double                      peak_curve_t_ = -std::numeric_limits<double>::infinity();
      std::optional<StepResponse> fine_;
    };

    void Shear::record()
    {
      CurvePoint   c;
      const Stress w  = sys_.cell.walls.stress();
      const Stress lw = sys_.love_weber_stress();
      c.eps_a         = (H0_ - sys_.cell.walls.height()) / H0_;
      c.eps_v         = (sys_.cell.walls.width() * sys_.cell.walls.height() - A0_) / A0_;
      c.sxx = w.xx, c.syy = w.yy, c.s = 0.5 * (w.xx + w.yy), c.t = 0.5 * (w.yy - w.xx);
      c.sxx_lw = lw.xx, c.syy_lw = lw.yy;
      c.intact_fraction = res_.bonds_formed ? double(sys_.bonds.intact) / res_.bonds_formed : 0.0;
      c.coordination    = sys_.coordination_number();
      c.ufr             = sys_.unbalanced_force_ratio();
      res_.curve.push_back(c);
      if (spec_.hold_steps > 0 && c.t > peak_curve_t_)
        peak_state_ = sys_, peak_curve_t_ = c.t;
      if (res_.curve.size() > 1)
        {
          ufr_sum_ += c.ufr;
          res_.ufr_max              = std::max(res_.ufr_max, c.ufr);
          res_.sigma3_max_deviation = std::max(res_.sigma3_max_deviation, std::abs(c.sxx / sigma3_ - 1));
        }
      while (snapshot_ && next_snap_ < snaps_.size() && snaps_[next_snap_] <= c.eps_a + 1e-12)
        snapshot_(snaps_[next_snap_++], sys_);
    }

    // A pause: platens stopped, lateral servo on, until the unbalanced-force ratio
    // is below its tolerance (checked every relax_check_steps) or max_relax_steps.
    void Shear::pause(double v_after)
    {
      move(0);
      std::uint64_t k       = 0;
      bool          relaxed = false;
      while (k < spec_.max_relax_steps && !relaxed)
        {
          const std::uint64_t m = std::min(spec_.relax_check_steps, spec_.max_relax_steps - k);
          for (std::uint64_t j = 0; j < m; ++j)
            {
              servo_walls(sys_, true, sigma3_, spec_.servo_gain);
              sys_.step();
              feed();
            }
          k += m;
          relaxed = sys_.unbalanced_force_ratio() < spec_.relax_ufr_tolerance;
        }
      res_.relax_steps += k, ++res_.pauses;
      if (!relaxed)
        ++res_.unrelaxed_pauses;
      move(v_after);
    }

    void Shear::load()
    {
      record();
      fine_.emplace(res_.curve.front().eps_a, q_of(sys_.cell.walls.stress()), spec_.secant_strain, spec_.tangent_from,
                    spec_.tangent_to);
      const double        eps_step = v_ * sys_.dt / H0_; // axial strain of one loading step at the full rate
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
      std::uint64_t n = 0, next_record = every_, next_increment = incr_steps;
      move(v_);
      while (p < double(total_))
        {
          servo_walls(sys_, true, sigma3_, spec_.servo_gain);
          const std::size_t intact = sys_.bonds.intact;
          sys_.step();
          feed();
          ++n, p += f;
          const bool broke = sys_.bonds.intact != intact;
          if (adaptive && n % spec_.relax_check_steps == 0)
            {
              const double u = sys_.unbalanced_force_ratio();
              if (u > spec_.adaptive_ufr)
                f = std::max(f_min, 0.5 * f);
              else if (u < 0.5 * spec_.adaptive_ufr)
                f = std::min(1.0, 1.25 * f);
              move(f * v_);
            }
          const bool end = p >= double(total_);
          if (!end && spec_.pause_on_break && broke)
            pause(f * v_);
          if (incr_steps && p >= double(next_increment))
            {
              next_increment += incr_steps;
              if (!end)
                pause(f * v_);
            }
          if (p >= double(next_record) || end)
            {
              next_record += every_;
              record();
              if (progress_)
                progress_("shear", std::min(1.0, p / double(total_)), res_.curve.back().eps_a);
            }
        }
      res_.loading_steps    = n;
      res_.mean_strain_rate = res_.curve.back().eps_a / (double(n + res_.relax_steps) * sys_.dt);
      while (snapshot_ && next_snap_ < snaps_.size()) // strains beyond the end
        snapshot_(snaps_[next_snap_++], sys_);
    }

    void Shear::hold_at_peak()
    {
      if (spec_.hold_steps == 0 || !std::isfinite(peak_curve_t_))
        return;
      DemSystem   &h  = peak_state_;
      const double ek = h.kinetic_energy(), ee = stored_elastic_energy(h);
      res_.kinetic_energy_fraction_peak  = ee > 0 ? ek / ee : 0.0;
      const std::size_t intact0          = h.bonds.intact;
      h.cell.walls.vel[dem::wall_bottom] = 0, h.cell.walls.vel[dem::wall_top] = 0;
      for (std::uint64_t n = 0; n < spec_.hold_steps; ++n)
        {
          servo_walls(h, true, sigma3_, spec_.servo_gain);
          h.step();
        }
      const Stress w            = h.cell.walls.stress();
      res_.hold_t_drop          = peak_curve_t_ > 0 ? 1 - 0.5 * (w.yy - w.xx) / peak_curve_t_ : 0.0;
      res_.hold_broken_fraction = res_.bonds_formed ? double(intact0 - h.bonds.intact) / res_.bonds_formed : 0.0;
    }
  } // namespace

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
    Shear shear(spec_, sys, res, progress, snapshot);
    shear.load();

    res.particles                = sys.particles.size();
    res.bonds_intact_end         = sys.bonds.intact;
    res.intact_bond_fraction_end = res.bonds_formed ? double(sys.bonds.intact) / res.bonds_formed : 0.0;
    for (std::size_t k = 0; k < sys.bonds.size(); ++k)
      ++res.breaks_by_mode[static_cast<int>(sys.bonds.mode[k])];
    res.breaks_by_mode[0] = 0;
    res.breaks            = sys.bonds.breaks;
    res.ufr_mean          = res.curve.size() > 1 ? shear.ufr_sum() / (res.curve.size() - 1) : 0.0;
    res.inertial_number   = spec_.strain_rate * d50_ * std::sqrt(spec_.sample.density * spec_.density_scaling / sigma3);
    res.steps             = prep_steps_ + (sys.steps - steps0);
    res.contact_updates   = prep_updates_ + (sys.contact_updates - updates0);
    res.shear_rebuilds    = sys.rebuilds - rebuilds0;
    evaluate_curve(res);
    const StepResponse &fine      = shear.step_response();
    res.E50                       = fine.E50();
    res.E_secant                  = fine.secant();
    res.E_tangent                 = fine.tangent();
    res.E_tangent_spread          = fine.tangent_spread();
    res.peak_t_step               = 0.5 * fine.peak_q();
    res.axial_strain_at_peak_step = fine.strain_at_peak();
    res.step_record_max           = fine.max_stored();

    // Rate indicators at the curve's peak, on the copy of that state.
    shear.hold_at_peak();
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
