#include "micro/static_increment.h"

#include "micro/dem/pair_force.h"

#include <algorithm>
#include <cmath>

namespace mhbs::micro
{
  namespace
  {
    /// |(x, y)| as the engine computes it (std::hypot is a slow library call).
    inline double hypot2(double x, double y) { return std::sqrt(x * x + y * y); }
  } // namespace

  const char *to_string(StaticFallback f)
  {
    switch (f)
      {
        case StaticFallback::none:
          return "none";
        case StaticFallback::bond_break:
          return "bond_break";
        case StaticFallback::not_converged:
          return "not_converged";
      }
    return "?";
  }

  Eigen::Matrix2d affine_map(const Eigen::Matrix2d &d_eps)
  {
    // Ḣ = L H with constant L = −Δε/T over T: H¹ = exp(−Δε) H⁰. Δε is
    // symmetric, so exp(−Δε) = V diag(e^{−λ}) Vᵀ from its eigenpairs.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e(0.5 * (d_eps + d_eps.transpose()));
    const Eigen::Vector2d                                x = (-e.eigenvalues().array()).exp();
    return e.eigenvectors() * x.asDiagonal() * e.eigenvectors().transpose();
  }

  StaticIncrement::StaticIncrement(dem::PeriodicSystem &sys, const Eigen::Matrix2d &F)
    : sys_(sys)
    , F_(F)
  {
    if (sys_.particles.size() != sys_.neighbour_reference().x.size())
      sys_.refresh(); // a system without a neighbour list yet (as step() would)
    const dem::Particles &p = sys_.particles;
    // The contacts: every pair of the Verlet list (a pair that closes in the
    // increment is one of them while the disks move less than the skin).
    const auto        view = dem::detail::pair_force_view(sys_);
    const std::size_t np = sys_.pairs.size(), nb = sys_.bonds.size();
    links_.reserve(np + nb);
    for (std::size_t k = 0; k < np; ++k)
      {
        Link   c;
        double gx, gy;
        c.a = sys_.pairs.i[k], c.b = sys_.pairs.j[k], c.index = std::uint32_t(k);
        view(std::int64_t(k), gx, gy, c.l0x, c.l0y);
        c.ov0 = p.r[c.a] + p.r[c.b] - hypot2(c.l0x, c.l0y);
        c.fs0 = c.ov0 > 0 ? sys_.pairs.fs[k] : 0.0;
        links_.push_back(c);
      }
    for (std::size_t k = 0; k < nb; ++k)
      {
        if (!sys_.bonds.state[k].intact)
          continue;
        Link b;
        b.a = sys_.bonds.i[k], b.b = sys_.bonds.j[k], b.index = std::uint32_t(k), b.bond = true;
        b.l0x = p.x[b.b] - p.x[b.a], b.l0y = p.y[b.b] - p.y[b.a];
        sys_.cell.branch(b.l0x, b.l0y);
        const BondState &s = sys_.bonds.state[k];
        b.ov0 = sys_.bonds.overlap[k], b.fn0 = s.Fn, b.fs0 = s.Fs, b.m0 = s.M;
        links_.push_back(b);
      }
    state_.resize(links_.size());
    q_ = Eigen::VectorXd::Zero(3 * p.size());
    build_pattern();
  }

  namespace
  {
    /// The generalised coordinates of a link's ends: (u_a, φ_a, u_b, φ_b).
    void link_dofs(std::uint32_t a, std::uint32_t b, int (&idx)[6])
    {
      for (int c = 0; c < 3; ++c)
        idx[c] = int(3 * a + c), idx[3 + c] = int(3 * b + c);
    }
  } // namespace

  void StaticIncrement::build_pattern()
  {
    const int                           n = int(q_.size());
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(36 * links_.size() + n);
    for (int i = 0; i < n; ++i)
      t.emplace_back(i, i, 0.0);
    int idx[6];
    for (const Link &k : links_)
      {
        link_dofs(k.a, k.b, idx);
        for (int r = 0; r < 6; ++r)
          for (int c = 0; c < 6; ++c)
            if (idx[r] > 1 && idx[c] > 1) // disk 0's translation is fixed
              t.emplace_back(idx[r], idx[c], 0.0);
      }
    K_.resize(n, n);
    K_.setFromTriplets(t.begin(), t.end());
    K_.makeCompressed();
    auto slot = [&](int r, int c) {
      const int *in = K_.innerIndexPtr(), lo = K_.outerIndexPtr()[c], hi = K_.outerIndexPtr()[c + 1];
      return int(std::lower_bound(in + lo, in + hi, r) - in);
    };
    slots_.assign(36 * links_.size(), -1);
    for (std::size_t e = 0; e < links_.size(); ++e)
      {
        link_dofs(links_[e].a, links_[e].b, idx);
        for (int r = 0; r < 6; ++r)
          for (int c = 0; c < 6; ++c)
            if (idx[r] > 1 && idx[c] > 1)
              slots_[36 * e + 6 * r + c] = slot(idx[r], idx[c]);
      }
    ldlt_.analyzePattern(K_); // the fill-reducing ordering, once
    assembled_.assign(links_.size(), 0);
  }

  StaticIncrement::Local StaticIncrement::link_forces(const Link &k, LinkState &s, Block *J) const
  {
    const dem::Particles &p  = sys_.particles;
    const double          ra = p.r[k.a], rb = p.r[k.b];
    const auto            ua = q_.segment<3>(3 * k.a), ub = q_.segment<3>(3 * k.b);
    // Final branch l = F l⁰ + u_b − u_a; normal n, tangent t = (−n_y, n_x).
    const double lx = F_(0, 0) * k.l0x + F_(0, 1) * k.l0y + ub[0] - ua[0];
    const double ly = F_(1, 0) * k.l0x + F_(1, 1) * k.l0y + ub[1] - ua[1];
    const double d = hypot2(lx, ly), nx = lx / d, ny = ly / d, tx = -ny, ty = nx;
    // Δu_s by the midpoint rule: the tangent of the mid-configuration (l⁰ + l)/2.
    const double mx = 0.5 * (k.l0x + lx), my = 0.5 * (k.l0y + ly), m = hypot2(mx, my);
    const double dus = ((lx - k.l0x) * -my + (ly - k.l0y) * mx) / m - ra * ua[2] - rb * ub[2];
    s.ov             = ra + rb - d;
    Local f          = Local::Zero();
    if (!k.bond && !(s.ov > 0))
      {
        s.fn = s.fs = s.m = 0, s.touching = s.sliding = false;
        if (J)
          J->setZero();
        return f;
      }
    // Derivatives by (u_a, φ_a, u_b, φ_b) of |l|, of Δu_s (with t for t_m: the
    // difference is O(ε) and only slows Newton by that factor) and of φ_b − φ_a.
    Local dd, ds, dp;
    dd << -nx, -ny, 0, nx, ny, 0;
    ds << -tx, -ty, -ra, tx, ty, -rb;
    dp << 0, 0, -1, 0, 0, 1;
    Local dfn, dfs, dm = Local::Zero();
    s.touching = true, s.sliding = false;
    if (k.bond)
      {
        const BondParameters &b = sys_.bonds.params[k.index];
        s.fn = k.fn0 + b.kn * (s.ov - k.ov0), s.fs = k.fs0 - b.ks * dus, s.m = k.m0 + b.kr * (ub[2] - ua[2]);
        dfn = -b.kn * dd, dfs = -b.ks * ds, dm = b.kr * dp;
      }
    else
      {
        const dem::ContactLaw &c = sys_.contact;
        // A contact closing in the increment sheared over the part of a linear path it touched.
        const double share = k.ov0 > 0 ? 1.0 : s.ov / (s.ov - k.ov0);
        const double trial = k.fs0 - c.ks * share * dus, cap = c.mu * c.kn * s.ov;
        s.fn = c.kn * s.ov, dfn = -c.kn * dd;
        s.sliding = std::abs(trial) > cap;
        s.fs      = s.sliding ? std::copysign(cap, trial) : trial;
        // Sliding: ∂fs = ±μ ∂fn is not symmetric; the symmetric tangent leaves
        // it out (Newton then converges linearly at these links, the residual
        // is the exact one).
        dfs = s.sliding ? Local(Local::Zero()) : Local(-c.ks * share * ds);
        s.m = 0;
      }
    // Force on b, g = fn n + fs t; torques τ_a = −r_a fs + M, τ_b = −r_b fs − M.
    const double gx = s.fn * nx + s.fs * tx, gy = s.fn * ny + s.fs * ty;
    f << -gx, -gy, -ra * s.fs + s.m, gx, gy, -rb * s.fs - s.m;
    if (J)
      {
        // ∂g = n ∂fn + t ∂fs + (fn/|l|) t (t·∂l): the normal turns with l (the
        // term fs ∂t, O(fs/(kn |l|)) smaller, is left out).
        Local dt;
        dt << -tx, -ty, 0, tx, ty, 0;
        const Local gxq = nx * dfn + tx * dfs + (s.fn / d) * tx * dt;
        const Local gyq = ny * dfn + ty * dfs + (s.fn / d) * ty * dt;
        J->row(0) = -gxq.transpose(), J->row(1) = -gyq.transpose();
        J->row(2) = (-ra * dfs + dm).transpose();
        J->row(3) = gxq.transpose(), J->row(4) = gyq.transpose();
        J->row(5) = (-rb * dfs - dm).transpose();
      }
    return f;
  }

  std::size_t StaticIncrement::evaluate(Eigen::VectorXd &R, bool assemble)
  {
    R.setZero(q_.size());
    double *const v = K_.valuePtr();
    if (assemble)
      std::fill(v, v + K_.nonZeros(), 0.0);
    Block       J;
    double      fsum = 0;
    std::size_t nt = 0, changed = 0;
    int         idx[6];
    for (std::size_t e = 0; e < links_.size(); ++e)
      {
        const Link   &k   = links_[e];
        LinkState    &s   = state_[e];
        const Local   f   = link_forces(k, s, assemble ? &J : nullptr);
        const uint8_t set = std::uint8_t(s.touching | s.sliding << 1);
        if (assemble)
          assembled_[e] = set;
        changed += set != assembled_[e];
        if (!s.touching)
          continue;
        ++nt, fsum += hypot2(f[3], f[4]);
        link_dofs(k.a, k.b, idx);
        for (int r = 0; r < 6; ++r)
          R[idx[r]] += f[r];
        if (assemble)
          for (int r = 0; r < 36; ++r)
            if (slots_[36 * e + r] >= 0)
              v[slots_[36 * e + r]] -= J(r / 6, r % 6);
      }
    R[0] = R[1]  = 0; // disk 0's translation: its force is minus the others' sum
    force_scale_ = nt > 0 ? fsum / nt : 1.0;
    evaluations_ += nt;
    return changed;
  }

  double StaticIncrement::residual_ratio(const Eigen::VectorXd &R) const
  {
    // The explicit rule's unbalanced-force ratio, torques counted as forces at the rim.
    const dem::Particles &p = sys_.particles;
    double                s = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      s += hypot2(R[3 * i], R[3 * i + 1]) + std::abs(R[3 * i + 2]) / p.r[i];
    return s / p.size() / force_scale_;
  }

  bool StaticIncrement::factorize()
  {
    // Rattlers and disk 0's fixed translation: a diagonal of 1e-12 of the mean
    // (the fixed rows: the mean itself), which leaves the converged forces alone.
    const int    n    = int(q_.size());
    const double mean = K_.diagonal().sum() / n;
    for (int i = 0; i < n; ++i)
      K_.coeffRef(i, i) += i < 2 ? mean : 1e-12 * mean;
    ldlt_.factorize(K_);
    return ldlt_.info() == Eigen::Success;
  }

  StaticOutcome StaticIncrement::solve(const StaticSettings &settings)
  {
    // Newton with the tangent refactorised only where it pays: after an
    // active-set change, or when the residual fell by less than a factor 4
    // (else the last factorisation serves, a modified Newton step).
    StaticOutcome   o;
    Eigen::VectorXd R;
    evaluations_ = 0;
    evaluate(R, true);
    bool ok          = factorize();
    o.factorizations = 1;
    o.residual       = residual_ratio(R);
    while (ok && !(o.residual < settings.tolerance) && o.iterations < settings.max_iterations)
      {
        const Eigen::VectorXd dq = ldlt_.solve(R);
        if (!dq.allFinite())
          break;
        q_ += dq;
        ++o.iterations;
        const double      before  = o.residual;
        const std::size_t changed = evaluate(R, false);
        o.residual                = residual_ratio(R);
        if (!(o.residual < settings.tolerance) && (changed > 0 || o.residual > 0.25 * before))
          {
            evaluate(R, true);
            ok = factorize();
            ++o.factorizations;
          }
      }
    o.evaluations = evaluations_;
    count_active_set(o);
    if (!(o.residual < settings.tolerance))
      o.fallback = StaticFallback::not_converged;
    else if (o.broken > 0)
      o.fallback = StaticFallback::bond_break;
    return o;
  }

  void StaticIncrement::count_active_set(StaticOutcome &o) const
  {
    for (std::size_t e = 0; e < links_.size(); ++e)
      {
        const Link &k = links_[e];
        const auto &s = state_[e];
        if (k.bond)
          o.broken += breakage_test(sys_.bonds.params[k.index], s.fn, s.fs, s.m) != BreakMode::none;
        else
          {
            o.sliding += s.sliding;
            o.opened += k.ov0 > 0 && !s.touching;
            o.closed += !(k.ov0 > 0) && s.touching;
          }
      }
  }

  void StaticIncrement::apply() const
  {
    dem::Particles &p = sys_.particles;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const double x = p.x[i], y = p.y[i];
        p.x[i] = F_(0, 0) * x + F_(0, 1) * y + q_[3 * i];
        p.y[i] = F_(1, 0) * x + F_(1, 1) * y + q_[3 * i + 1];
        p.theta[i] += q_[3 * i + 2];
        p.vx[i] = p.vy[i] = p.omega[i] = 0; // at rest in the equilibrium
      }
    const auto &H = sys_.cell.H;
    sys_.cell.set_cell(F_(0, 0) * H[0][0] + F_(0, 1) * H[1][0], F_(0, 0) * H[0][1] + F_(0, 1) * H[1][1],
                       F_(1, 0) * H[0][0] + F_(1, 1) * H[1][0], F_(1, 0) * H[0][1] + F_(1, 1) * H[1][1]);
    for (auto &row : sys_.cell.L)
      row[0] = row[1] = 0;
    for (std::size_t e = 0; e < links_.size(); ++e)
      {
        const Link &k = links_[e];
        const auto &s = state_[e];
        if (k.bond)
          {
            BondState &b = sys_.bonds.state[k.index];
            b.Fn = s.fn, b.Fs = s.fs, b.M = s.m;
            sys_.bonds.overlap[k.index] = s.ov;
          }
        else
          sys_.pairs.fs[k.index] = s.fs, sys_.pairs.fn[k.index] = s.fn;
      }
    // The neighbour list of the new configuration (shear histories carried
    // over) and its forces without increments: the bonds' u_n − u_n⁰ is zero.
    sys_.refresh();
  }
} // namespace mhbs::micro
