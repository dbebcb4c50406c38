#include "micro/rve.h"

#include "micro/dem/sample.h"
#include "micro/hdf5_file.h"
#include "micro/input_error.h"

#include <algorithm>
#include <cmath>

namespace mhbs::micro
{
  using dem::PeriodicSystem;

  namespace
  {
    void set_L(PeriodicSystem &sys, double l00, double l01, double l10, double l11)
    {
      sys.cell.L[0][0] = l00, sys.cell.L[0][1] = l01, sys.cell.L[1][0] = l10, sys.cell.L[1][1] = l11;
    }

    Eigen::Vector3d mandel(const Matrix2 &s) { return {s(0, 0), s(1, 1), std::sqrt(2.0) * s(0, 1)}; }
  } // namespace

  Matrix2 stress_matrix(const PeriodicSystem &sys)
  {
    const dem::Stress s = sys.love_weber_stress();
    Matrix2           m;
    m << s.xx, s.xy, s.xy, s.yy;
    return m;
  }

  PeriodicRve::PeriodicRve(RveSpec s)
    : spec_(std::move(s))
  {
    check_bonded_sample_spec(spec_.base, 2, rve_names); // the shared fields: sample, contact, bonding state
    require(spec_.sigma > 0, "rve/sigma", spec_.sigma, "allowed: > 0");
    check_resolvable_stress(spec_.sigma, spec_.base.contact.kn, "rve/sigma", "rve/kn");
    require(spec_.strain_rate > 0, "rve/strain_rate", spec_.strain_rate, "allowed: > 0");
    require(spec_.servo_gain > 0 && spec_.servo_gain <= 1, "rve/servo_gain", spec_.servo_gain, "allowed: (0, 1]");
    require(spec_.ufr_tolerance > 0, "rve/ufr_tolerance", spec_.ufr_tolerance, "allowed: > 0");
    require(spec_.probe_strain > 0 && spec_.probe_strain < 0.01, "rve/probe_strain", spec_.probe_strain,
            "allowed: (0, 0.01)");
    require(spec_.stress_tolerance > 0 && spec_.stress_tolerance < 1, "rve/stress_tolerance", spec_.stress_tolerance,
            "allowed: (0, 1)");
    require(spec_.stress_change_tolerance > 0 && spec_.stress_change_tolerance < 1, "rve/stress_change_tolerance",
            spec_.stress_change_tolerance, "allowed: (0, 1)");
    require(spec_.relax_check_steps >= 1 && spec_.relax_check_steps <= 100000, "rve/relax_check_steps",
            double(spec_.relax_check_steps), "allowed: 1 ... 100000");
    require(spec_.max_relax_steps >= 1, "rve/max_relax_steps", double(spec_.max_relax_steps), "allowed: >= 1");
    require(spec_.prepare_ufr_tolerance > 0, "rve/prepare_ufr_tolerance", spec_.prepare_ufr_tolerance, "allowed: > 0");
    if (spec_.base.bonded)
      checked_hydrate_properties(spec_.test_state);
  }

  PeriodicRve::PeriodicRve(RveSpec spec, const PeriodicRve &prepared)
    : PeriodicRve(std::move(spec))
  {
    sys_  = prepared.sys_;
    beta_ = prepared.beta_, S_MH_ = prepared.S_MH_, d50_ = prepared.d50_;
    sys_.damping                     = spec_.base.damping;
    sys_.schedule.threads            = spec_.base.threads;
    sys_.schedule.parallel_min_items = spec_.base.parallel_min_items;
    if (spec_.base.dt_safety != prepared.spec_.base.dt_safety)
      sys_.dt = sys_.critical_time_step(spec_.base.dt_safety);
    commit();
  }

  void PeriodicRve::stage_failed(const char *stage, const std::string &target, const char *stress_name) const
  {
    throw InputError("rve preparation: stage '" + std::string(stage) + "' did not reach " + target + " Pa within " +
                     std::to_string(spec_.max_relax_steps) +
                     " DEM steps (rve/kn = " + to_string_exact(spec_.base.contact.kn) + " N/m^2, " + stress_name +
                     ", rve/porosity = " + to_string_exact(spec_.base.sample.porosity) +
                     "); allowed: a grain stiffness and stresses the RVE resolves (the defaults do)");
  }

  void PeriodicRve::prepare(const PreparationProgress &progress)
  {
    if (spec_.formation == Formation::in_situ)
      return prepare_in_situ(spec_.sigma * Matrix2::Identity(), progress);
    PeriodicSystem &sys        = sys_;
    sys                        = PeriodicSystem{};
    const std::uint64_t steps0 = sys.steps, updates0 = sys.contact_updates;
    // Each stage is bounded by rve/max_relax_steps; one that cannot reach its
    // stress ends the preparation with the parameters that made it impossible.
    auto consolidate_to = [&](double s, const char *stage) {
      const std::uint64_t n = consolidate_cell(sys, s, spec_.servo_gain, spec_.servo_max_rate, spec_.stress_tolerance,
                                               spec_.ufr_tolerance * 10, spec_.max_relax_steps, [&](double f) {
                                                 if (progress)
                                                   progress(stage, f);
                                               });
      if (n >= spec_.max_relax_steps)
        stage_failed(stage, to_string_exact(s),
                     ("rve/sigma_consolidation = " + to_string_exact(spec_.base.sigma_consolidation) + " Pa").c_str());
    };
    const PreparedSample r = prepare_bonded_sample(sys, spec_.base, consolidate_to, progress);
    d50_ = r.d50, beta_ = r.beta, S_MH_ = r.S_MH;
    if (spec_.base.bonded)
      {
        switch_bond_state(sys, beta_, spec_.test_state, spec_.base.bond_stiffness_factor);
        sys.dt = sys.critical_time_step(spec_.base.dt_safety);
      }
    consolidate_to(spec_.sigma, "consolidate");
    finish_preparation(steps0, updates0);
  }

  void PeriodicRve::prepare_in_situ(const Matrix2 &sigma, const PreparationProgress &progress)
  {
    require(sigma(0, 0) > 0 && sigma(1, 1) > 0, "rve: the in-situ formation stress (xx, yy)", sigma(0, 0),
            "allowed: compressive normal stresses (> 0, compression positive)");
    sys_                       = PeriodicSystem{};
    const std::uint64_t steps0 = sys_.steps, updates0 = sys_.contact_updates;
    // The formation's own bonding: at the in-situ mean stress (Eq 6's pore
    // space at that density) and the formation's hydrate state.
    BondedSampleSpec b       = spec_.base;
    b.sigma_consolidation    = 0.5 * (sigma(0, 0) + sigma(1, 1));
    b.bond_state             = spec_.test_state;
    const std::string target = "(" + to_string_exact(sigma(0, 0)) + ", " + to_string_exact(sigma(1, 1)) + ", " +
                               to_string_exact(sigma(0, 1)) + ") (xx, yy, xy)";
    // The settling under the low generation friction goes to the mean stress
    // (that packing carries little deviator); every later stage to the tensor.
    bool settled        = false;
    auto consolidate_to = [&](double mean, const char *stage) {
      const Matrix2       goal = settled ? sigma : Matrix2(mean * Matrix2::Identity());
      const std::uint64_t n =
          consolidate_cell(sys_, goal, spec_.servo_gain, spec_.servo_max_rate, spec_.stress_tolerance,
                           spec_.ufr_tolerance * 10, spec_.max_relax_steps, [&](double f) {
                             if (progress)
                               progress(stage, f);
                           });
      if (n >= spec_.max_relax_steps)
        stage_failed(stage, settled ? target : to_string_exact(mean), "rve/formation = in_situ");
      settled = true;
    };
    const PreparedSample r = prepare_bonded_sample(sys_, b, consolidate_to, progress);
    d50_ = r.d50, beta_ = r.beta, S_MH_ = r.S_MH;
    if (spec_.base.bonded)
      sys_.dt = sys_.critical_time_step(spec_.base.dt_safety); // the bonds stiffen the contacts
    consolidate_to(b.sigma_consolidation, "consolidate");
    finish_preparation(steps0, updates0);
  }

  void PeriodicRve::finish_preparation(std::uint64_t steps0, std::uint64_t updates0)
  {
    // A tightly relaxed start (a one-off cost): every increment, and every
    // accuracy setting compared in bench/rve_accuracy, starts from equilibrium.
    last_ = {};
    relax(RelaxRule::unbalanced_force, spec_.prepare_ufr_tolerance, last_.relax_steps, nullptr, stress());
    last_.loading_steps   = sys_.steps - steps0 - last_.relax_steps;
    last_.contact_updates = sys_.contact_updates - updates0;
    last_.ufr             = sys_.unbalanced_force_ratio();
    last_.converged       = last_.ufr < spec_.prepare_ufr_tolerance;
    commit();
  }

  /// The lateral and shear control of a mixed increment: L00 servos σxx to the
  /// target and L01 = L10 servo σxy to zero, with the affine stiffness of the
  /// start of the increment (it changes little within one; computing it every
  /// step would double the cost of a step).
  struct PeriodicRve::Servo
  {
    double        target_xx = 0, gain = 0, max_rate = 0, tol = 0;
    CellStiffness E;
    void          control(PeriodicSystem &sys) const
    {
      const dem::Stress s = sys.love_weber_stress();
      sys.cell.L[0][0]    = servo_rate(s.xx, target_xx, E.xx, gain, sys.dt, max_rate);
      const double rxy    = E.xy > 0 ? std::clamp(gain * s.xy / (E.xy * sys.dt), -max_rate, max_rate) : 0.0;
      sys.cell.L[0][1] = sys.cell.L[1][0] = rxy;
    }
    bool holds(const Matrix2 &s) const
    {
      return std::abs(s(0, 0) / target_xx - 1) < tol && std::abs(s(0, 1)) < tol * target_xx;
    }
  };

  bool PeriodicRve::relax(RelaxRule rule, double tol, std::uint64_t &steps, const Servo *servo, const Matrix2 &s_start)
  {
    set_L(sys_, 0, 0, 0, 0);
    const std::uint64_t max_steps = spec_.max_relax_steps, w = spec_.relax_check_steps;
    const double        p0   = std::abs(0.5 * (s_start(0, 0) + s_start(1, 1)));
    Matrix2             prev = stress();
    steps                    = 0;
    auto run                 = [&](std::uint64_t n) {
      for (std::uint64_t k = 0; k < n; ++k)
        {
          if (servo)
            servo->control(sys_);
          sys_.step();
        }
      steps += n;
    };
    auto met = [&]() {
      const Matrix2 s = stress();
      if (servo && !servo->holds(s))
        {
          prev = s;
          return false;
        }
      if (rule == RelaxRule::unbalanced_force)
        return sys_.unbalanced_force_ratio() < tol;
      // The stress still moves by less than tol of the increment's change (or of
      // 1 % of the mean stress, for increments that change nearly nothing).
      const double scale = std::max((s - s_start).norm(), 0.01 * p0);
      const bool   ok    = (s - prev).norm() <= tol * scale;
      prev               = s;
      return ok;
    };
    bool ok = rule == RelaxRule::unbalanced_force && !servo && met();
    while (!ok && steps < max_steps)
      {
        run(std::min(w, max_steps - steps));
        ok = met();
      }
    set_L(sys_, 0, 0, 0, 0);
    return ok;
  }

  std::uint64_t PeriodicRve::load(std::uint64_t n, const Servo *servo, const Matrix2 &s_start)
  {
    const double  L11 = sys_.cell.L[1][1], L00 = sys_.cell.L[0][0], L01 = sys_.cell.L[0][1], L10 = sys_.cell.L[1][0];
    std::uint64_t paused = 0;
    for (std::uint64_t k = 0; k < n; ++k)
      {
        if (servo)
          servo->control(sys_);
        const std::size_t intact = sys_.bonds.intact;
        sys_.step();
        if (spec_.pause_on_break && sys_.bonds.intact != intact && k + 1 < n)
          {
            std::uint64_t q = 0;
            relax(spec_.relax_rule, tol(), q, servo, s_start);
            paused += q;
            ++last_.pauses;
            set_L(sys_, L00, L01, L10, L11); // the servo overwrites its own components
          }
      }
    return paused;
  }

  Matrix2 PeriodicRve::stress() const { return stress_matrix(sys_); }

  Matrix2 PeriodicRve::increment(const Matrix2 &E, const Servo *servo)
  {
    static_tangent_.clear(); // bond breaks and sliding change the stiffness: a static increment refactorises
    const double        norm     = E.norm();
    const std::uint64_t updates0 = sys_.contact_updates, rebuilds0 = sys_.rebuilds;
    const std::size_t   breaks0 = sys_.bonds.breaks.size();
    const Matrix2       s0      = stress();
    last_                       = {};
    std::uint64_t paused        = 0;
    if (norm > 0)
      {
        const std::uint64_t n = std::max<std::uint64_t>(1, std::ceil(norm / (spec_.strain_rate * sys_.dt)));
        const double        T = n * sys_.dt;
        // Tension-positive velocity gradient of the compression-positive increment.
        set_L(sys_, -E(0, 0) / T, -E(0, 1) / T, -E(1, 0) / T, -E(1, 1) / T);
        const double p = std::max(0.5 * (s0(0, 0) + s0(1, 1)), 1e-3 * spec_.sigma);
        last_.inertial_number =
            (norm / T) * d50_ * std::sqrt(spec_.base.sample.density * spec_.base.density_scaling / p);
        paused              = load(n, servo, s0);
        last_.loading_steps = n;
      }
    std::uint64_t q       = 0;
    last_.converged       = relax(spec_.relax_rule, tol(), q, servo, s0);
    last_.relax_steps     = q + paused;
    last_.contact_updates = sys_.contact_updates - updates0;
    last_.rebuilds        = sys_.rebuilds - rebuilds0;
    last_.breaks          = sys_.bonds.breaks.size() - breaks0;
    last_.ufr             = sys_.unbalanced_force_ratio();
    return stress();
  }

  bool PeriodicRve::static_increment(const Matrix2 &E)
  {
    const std::uint64_t updates0 = sys_.contact_updates, rebuilds0 = sys_.rebuilds;
    StaticIncrement     solver(sys_, affine_map(E), static_tangent_);
    const StaticOutcome o = solver.solve();
    last_                 = {};
    if (o.fallback == StaticFallback::none)
      solver.apply();
    sys_.contact_updates += o.evaluations; // the cost of the attempt, answered or not
    last_.fallback          = o.fallback;
    last_.newton_iterations = o.iterations;
    last_.solved_static     = o.fallback == StaticFallback::none;
    last_.converged         = last_.solved_static;
    last_.contact_updates   = sys_.contact_updates - updates0;
    last_.rebuilds          = sys_.rebuilds - rebuilds0;
    last_.ufr               = o.residual;
    return last_.solved_static;
  }

  Matrix2 PeriodicRve::apply_strain_increment(const Matrix2 &d_eps)
  {
    const Matrix2 E = 0.5 * (d_eps + d_eps.transpose());
    if (spec_.increment_solver == IncrementSolver::static_equilibrium && static_increment(E))
      return stress();
    const RveIncrementStats attempt = last_;
    const Matrix2           s       = increment(E, nullptr);
    if (spec_.increment_solver == IncrementSolver::static_equilibrium) // the explicit answer after a hand-over
      {
        last_.fallback          = attempt.fallback;
        last_.newton_iterations = attempt.newton_iterations;
        last_.contact_updates += attempt.contact_updates;
      }
    return s;
  }

  Matrix2 PeriodicRve::apply_mixed_increment(double d_eps_yy, double sigma_xx)
  {
    require(sigma_xx > 0, "rve/lateral_stress", sigma_xx, "allowed: > 0 (compression positive)");
    Servo servo;
    servo.target_xx = sigma_xx, servo.gain = spec_.servo_gain, servo.max_rate = spec_.servo_max_rate;
    servo.tol = spec_.stress_tolerance;
    servo.E   = affine_cell_stiffness(sys_);
    Matrix2 E = Matrix2::Zero();
    E(1, 1)   = d_eps_yy;
    return increment(E, &servo);
  }

  Tangent3 PeriodicRve::tangent() const
  {
    const Eigen::Vector3d s0 = mandel(stress());
    const double          d  = spec_.probe_strain;
    Tangent3              C;
    for (int c = 0; c < 3; ++c)
      {
        Matrix2 e = Matrix2::Zero();
        if (c < 2)
          e(c, c) = d;
        else
          e(0, 1) = e(1, 0) = d / std::sqrt(2.0); // Mandel component √2 εxy = d
        PeriodicRve probe(*this);
        C.col(c) = (mandel(probe.apply_strain_increment(e)) - s0) / d;
      }
    return C;
  }

  // ---------------------------------------------------------------- state file

  namespace
  {
    // Indices, counts, modes and flags are stored as integers.
    template <class T>
    std::vector<std::int64_t> as_integers(const std::vector<T> &v)
    {
      return std::vector<std::int64_t>(v.begin(), v.end());
    }
    template <class T>
    void from_integers(const std::vector<std::int64_t> &d, std::vector<T> &v)
    {
      v.resize(d.size());
      for (std::size_t k = 0; k < d.size(); ++k)
        v[k] = static_cast<T>(d[k]);
    }
    template <class R = double, class Obj, class F>
    std::vector<R> field(const std::vector<Obj> &v, F f)
    {
      std::vector<R> d(v.size());
      for (std::size_t k = 0; k < v.size(); ++k)
        d[k] = f(v[k]);
      return d;
    }
    std::vector<double> matrix(const double (&m)[2][2]) { return {m[0][0], m[0][1], m[1][0], m[1][1]}; }
    void                matrix(const std::vector<double> &d, double (&m)[2][2])
    {
      if (d.size() != 4)
        throw InputError("state file: a 2x2 matrix needs 4 values");
      m[0][0] = d[0], m[0][1] = d[1], m[1][0] = d[2], m[1][1] = d[3];
    }

    // The per-particle, per-pair and per-bond arrays of plain doubles, by name.
    template <class Sys, class F>
    void for_each_array(Sys &s, F f)
    {
      auto &p = s.particles;
      f("particles_x", p.x), f("particles_y", p.y), f("particles_vx", p.vx), f("particles_vy", p.vy);
      f("particles_theta", p.theta), f("particles_omega", p.omega), f("particles_fx", p.fx);
      f("particles_fy", p.fy), f("particles_torque", p.torque), f("particles_r", p.r);
      f("particles_mass", p.mass), f("particles_inv_mass", p.inv_mass), f("particles_inv_inertia", p.inv_inertia);
      auto &q = s.pairs;
      f("pairs_fs", q.fs), f("pairs_fn", q.fn); // the force vectors follow from these (pair_force.h)
      auto &b = s.bonds;
      f("bonds_overlap", b.overlap), f("bonds_u0", b.u0), f("bonds_R_bar", b.R_bar), f("bonds_t0", b.t0);
      f("bonds_fx", b.fx), f("bonds_fy", b.fy), f("bonds_ti", b.ti), f("bonds_tj", b.tj);
    }
  } // namespace

  template <class Sink>
  void write_state(Sink &f, const PeriodicSystem &s)
  {
    for_each_array(s, [&](const char *name, const std::vector<double> &v) { f.write(name, v); });
    f.write_integers("pairs_i", as_integers(s.pairs.i)), f.write_integers("pairs_j", as_integers(s.pairs.j));
    const auto &b = s.bonds;
    f.write_integers("bonds_i", as_integers(b.i)), f.write_integers("bonds_j", as_integers(b.j));
    f.write("bonds_kn", field(b.params, [](auto &x) { return x.kn; }));
    f.write("bonds_ks", field(b.params, [](auto &x) { return x.ks; }));
    f.write("bonds_kr", field(b.params, [](auto &x) { return x.kr; }));
    f.write("bonds_R_tb", field(b.params, [](auto &x) { return x.R_tb; }));
    f.write("bonds_R_cb", field(b.params, [](auto &x) { return x.R_cb; }));
    f.write("bonds_width", field(b.params, [](auto &x) { return x.width; }));
    f.write("bonds_Fn", field(b.state, [](auto &x) { return x.Fn; }));
    f.write("bonds_Fs", field(b.state, [](auto &x) { return x.Fs; }));
    f.write("bonds_M", field(b.state, [](auto &x) { return x.M; }));
    f.write_integers("bonds_intact", field<std::int64_t>(b.state, [](auto &x) { return x.intact ? 1 : 0; }));
    f.write_integers("bonds_mode", field<std::int64_t>(b.mode, [](auto x) { return static_cast<int>(x); }));
    f.write_integers("bonds_fresh_break", as_integers(b.fresh_break));
    f.write_integers("breaks_step", field<std::int64_t>(b.breaks, [](auto &x) { return x.step; }));
    f.write("breaks_time", field(b.breaks, [](auto &x) { return x.time; }));
    f.write("breaks_x", field(b.breaks, [](auto &x) { return x.x; }));
    f.write("breaks_y", field(b.breaks, [](auto &x) { return x.y; }));
    f.write_integers("breaks_bond", field<std::int64_t>(b.breaks, [](auto &x) { return x.bond; }));
    f.write_integers("breaks_mode", field<std::int64_t>(b.breaks, [](auto &x) { return static_cast<int>(x.mode); }));
    f.write("cell_H", matrix(s.cell.H)), f.write("cell_L", matrix(s.cell.L));
    const auto ref = s.neighbour_reference();
    f.write("reference_x", ref.x), f.write("reference_y", ref.y);
    f.write("reference_H_inv", matrix(ref.boundary.H_inv));
    f.set_attribute("reference_reach", ref.reach);
    f.set_integer_attribute("bonds_intact", std::int64_t(b.intact));
    f.set_attribute("contact_kn", s.contact.kn), f.set_attribute("contact_ks", s.contact.ks);
    f.set_attribute("contact_mu", s.contact.mu), f.set_attribute("damping", s.damping);
    f.set_attribute("skin", s.skin), f.set_attribute("dt", s.dt), f.set_attribute("time", s.time);
    f.set_integer_attribute("steps", std::int64_t(s.steps));
    f.set_integer_attribute("contact_updates", std::int64_t(s.contact_updates));
    f.set_integer_attribute("rebuilds", std::int64_t(s.rebuilds));
  }

  template <class Source>
  void read_state(const Source &f, PeriodicSystem &out)
  {
    PeriodicSystem s;
    s.schedule = out.schedule; // run settings, not state
    for_each_array(s, [&](const char *name, std::vector<double> &v) { v = f.read(name); });
    from_integers(f.read_integers("pairs_i"), s.pairs.i), from_integers(f.read_integers("pairs_j"), s.pairs.j);
    auto &b = s.bonds;
    from_integers(f.read_integers("bonds_i"), b.i), from_integers(f.read_integers("bonds_j"), b.j);
    const std::size_t nb = b.i.size();
    b.params.resize(nb), b.state.resize(nb), b.mode.resize(nb);
    const auto kn = f.read("bonds_kn"), ks = f.read("bonds_ks"), kr = f.read("bonds_kr"), Rt = f.read("bonds_R_tb"),
               Rc = f.read("bonds_R_cb"), w = f.read("bonds_width"), Fn = f.read("bonds_Fn"), Fs = f.read("bonds_Fs"),
               M  = f.read("bonds_M");
    const auto in = f.read_integers("bonds_intact"), mode = f.read_integers("bonds_mode");
    for (std::size_t k = 0; k < nb; ++k)
      {
        b.params[k] = {kn[k], ks[k], kr[k], Rt[k], Rc[k], w[k]};
        b.state[k]  = {Fn[k], Fs[k], M[k], in[k] != 0};
        b.mode[k]   = static_cast<BreakMode>(static_cast<int>(mode[k]));
      }
    from_integers(f.read_integers("bonds_fresh_break"), b.fresh_break);
    const auto bt = f.read("breaks_time"), bx = f.read("breaks_x"), by = f.read("breaks_y");
    const auto bs = f.read_integers("breaks_step"), bb = f.read_integers("breaks_bond"),
               bm = f.read_integers("breaks_mode");
    for (std::size_t k = 0; k < bs.size(); ++k)
      b.breaks.push_back({static_cast<std::uint64_t>(bs[k]), bt[k], bx[k], by[k], static_cast<std::uint32_t>(bb[k]),
                          static_cast<BreakMode>(static_cast<int>(bm[k]))});
    b.intact = static_cast<std::size_t>(f.integer_attribute("bonds_intact"));
    double H[2][2];
    matrix(f.read("cell_H"), H);
    s.cell.set_cell(H[0][0], H[0][1], H[1][0], H[1][1]);
    matrix(f.read("cell_L"), s.cell.L);
    s.contact.kn = f.attribute("contact_kn"), s.contact.ks = f.attribute("contact_ks");
    s.contact.mu = f.attribute("contact_mu"), s.damping = f.attribute("damping");
    s.skin = f.attribute("skin"), s.dt = f.attribute("dt"), s.time = f.attribute("time");
    s.steps           = static_cast<std::uint64_t>(f.integer_attribute("steps"));
    s.contact_updates = static_cast<std::uint64_t>(f.integer_attribute("contact_updates"));
    s.rebuilds        = static_cast<std::uint64_t>(f.integer_attribute("rebuilds"));
    PeriodicSystem::NeighbourReference ref;
    ref.x = f.read("reference_x"), ref.y = f.read("reference_y");
    matrix(f.read("reference_H_inv"), ref.boundary.H_inv);
    ref.reach           = f.attribute("reference_reach");
    const std::size_t n = s.particles.size();
    if (s.particles.y.size() != n || s.particles.inv_inertia.size() != n || ref.x.size() != n ||
        s.pairs.j.size() != s.pairs.i.size() || s.pairs.fs.size() != s.pairs.i.size() || b.u0.size() != nb)
      throw InputError("RVE state file with inconsistent array sizes");
    s.set_neighbour_reference(ref);
    out = std::move(s);
  }

  template void write_state(Hdf5File &, const PeriodicSystem &);
  template void write_state(FlatState &, const PeriodicSystem &);
  template void read_state(const Hdf5File &, PeriodicSystem &);
  template void read_state(const FlatState &, PeriodicSystem &);

  void PeriodicRve::save(FlatState &f) const
  {
    write_state(f, sys_);
    f.set_attribute("beta", beta_), f.set_attribute("S_MH", S_MH_), f.set_attribute("d50", d50_);
  }

  void PeriodicRve::load(const FlatState &f)
  {
    static_tangent_.clear();
    read_state(f, sys_);
    beta_ = f.attribute("beta"), S_MH_ = f.attribute("S_MH"), d50_ = f.attribute("d50");
    committed_ = sys_;
  }

  void PeriodicRve::write(const std::string &path) const
  {
    Hdf5File f(path, Hdf5File::Mode::write);
    write_state(f, sys_);
    f.set_attribute("beta", beta_), f.set_attribute("S_MH", S_MH_), f.set_attribute("d50", d50_);
  }

  void PeriodicRve::read(const std::string &path)
  {
    static_tangent_.clear();
    const Hdf5File f(path, Hdf5File::Mode::read);
    read_state(f, sys_);
    beta_ = f.attribute("beta"), S_MH_ = f.attribute("S_MH"), d50_ = f.attribute("d50");
    committed_ = sys_;
  }
} // namespace mhbs::micro
