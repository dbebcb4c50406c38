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
        case StaticFallback::beyond_skin:
          return "beyond_skin";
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

  StaticIncrement::StaticIncrement(dem::PeriodicSystem &sys, const Eigen::Matrix2d &F, StaticTangent &tangent)
    : sys_(sys)
    , F_(F)
    , tangent_(tangent)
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
    if (tangent_.place.size() != p.size())
      order_disks();
  }

  namespace
  {
    /// Each disk's linked disks and itself, in CSR (unsorted, repeats kept).
    struct DiskGraph
    {
      std::vector<std::uint32_t> start, end;
      std::vector<int>           adj;
    };

    template <class Links>
    DiskGraph disk_graph(const Links &links, std::size_t nd)
    {
      DiskGraph g;
      g.start.assign(nd + 1, 0), g.end.resize(nd);
      for (const auto &k : links)
        ++g.start[k.a + 1], ++g.start[k.b + 1];
      for (std::size_t i = 0; i < nd; ++i)
        g.start[i + 1] += g.start[i] + 1;
      g.adj.resize(g.start[nd]);
      std::copy(g.start.begin(), g.start.end() - 1, g.end.begin());
      for (std::size_t i = 0; i < nd; ++i)
        g.adj[g.end[i]++] = int(i);
      for (const auto &k : links)
        g.adj[g.end[k.a]++] = int(k.b), g.adj[g.end[k.b]++] = int(k.a);
      return g;
    }
  } // namespace

  void StaticIncrement::order_disks()
  {
    // A fill-reducing order of the disks: AMD on the disk graph (1/9 of the
    // dof graph's entries), each disk's three dofs one block.
    const std::size_t                   nd = sys_.particles.size();
    const DiskGraph                     g  = disk_graph(links_, nd);
    Eigen::SparseMatrix<double>         G(static_cast<int>(nd), static_cast<int>(nd));
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(g.adj.size());
    for (std::size_t i = 0; i < nd; ++i)
      for (std::uint32_t s = g.start[i]; s < g.end[i]; ++s)
        t.emplace_back(g.adj[s], int(i), 1.0);
    G.setFromTriplets(t.begin(), t.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order; // order[new] = old
    Eigen::AMDOrdering<int>()(G, order);
    tangent_.place.resize(nd);
    for (std::size_t k = 0; k < nd; ++k)
      tangent_.place[order.indices()[k]] = std::uint32_t(k);
    tangent_.factorized = false;
  }

  void StaticIncrement::build_pattern()
  {
    // K_: 3 × 3 blocks column by column in the tangent's disk order (a disk's
    // three columns hold the same rows: its neighbours' dofs in order).
    const std::size_t                 nd    = sys_.particles.size();
    const DiskGraph                   g     = disk_graph(links_, nd);
    const std::vector<std::uint32_t> &place = tangent_.place;
    std::vector<std::uint32_t>        old(nd);
    for (std::size_t i = 0; i < nd; ++i)
      old[place[i]] = std::uint32_t(i);
    std::vector<Eigen::Index> col(3 * nd + 1, 0), row;
    std::vector<int>          nbr(nd), first(nd), n;
    row.reserve(9 * g.adj.size());
    for (std::size_t k = 0; k < nd; ++k)
      {
        const std::uint32_t o = old[k];
        first[k]              = int(row.size());
        n.clear();
        for (std::uint32_t s = g.start[o]; s < g.end[o]; ++s)
          n.push_back(int(place[g.adj[s]]));
        std::sort(n.begin(), n.end());
        n.erase(std::unique(n.begin(), n.end()), n.end());
        nbr[k] = int(n.size());
        for (int c = 0; c < 3; ++c)
          {
            for (int j : n)
              for (int r = 0; r < 3; ++r)
                row.push_back(3 * j + r);
            col[3 * k + c + 1] = Eigen::Index(row.size());
          }
      }
    K_.resize(Eigen::Index(3 * nd), Eigen::Index(3 * nd));
    K_.resizeNonZeros(Eigen::Index(row.size()));
    std::copy(col.begin(), col.end(), K_.outerIndexPtr());
    std::copy(row.begin(), row.end(), K_.innerIndexPtr());
    // Entry (3 r + i, 3 c + j) of blocks r, c: column 3c + j starts j × 3 nbr[c]
    // after column 3c, and block r sits where r is among c's sorted neighbours.
    slots_.resize(36 * links_.size());
    for (std::size_t e = 0; e < links_.size(); ++e)
      {
        const int d[2] = {int(place[links_[e].a]), int(place[links_[e].b])};
        for (int br = 0; br < 2; ++br)
          for (int bc = 0; bc < 2; ++bc)
            {
              const int           c  = d[bc];
              const Eigen::Index *lo = row.data() + first[c];
              const int           at = first[c] + int(std::lower_bound(lo, lo + 3 * nbr[c], 3 * d[br]) - lo);
              int *const          s  = slots_.data() + 36 * e;
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                  s[6 * (3 * br + i) + 3 * bc + j] = at + j * 3 * nbr[c] + i;
            }
      }
  }

  StaticIncrement::Local StaticIncrement::link_forces(const Link &k, LinkState &s, Block *J) const
  {
    const dem::Particles &p  = sys_.particles;
    const double          ra = p.r[k.a], rb = p.r[k.b];
    const auto            ua = q_.segment<3>(3 * tangent_.place[k.a]), ub = q_.segment<3>(3 * tangent_.place[k.b]);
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

  void StaticIncrement::evaluate(Eigen::VectorXd &R, bool assemble)
  {
    R.setZero(q_.size());
    if (assemble && K_.nonZeros() == 0)
      build_pattern();
    double *const v = K_.valuePtr();
    if (assemble)
      std::fill(v, v + K_.nonZeros(), 0.0);
    Block       J;
    double      fsum = 0;
    std::size_t nt   = 0;
    for (std::size_t e = 0; e < links_.size(); ++e)
      {
        const Link &k = links_[e];
        LinkState  &s = state_[e];
        const Local f = link_forces(k, s, assemble ? &J : nullptr);
        if (!s.touching)
          continue;
        ++nt, fsum += hypot2(f[3], f[4]);
        R.segment<3>(3 * tangent_.place[k.a]) += f.head<3>();
        R.segment<3>(3 * tangent_.place[k.b]) += f.tail<3>();
        if (assemble)
          for (int r = 0; r < 36; ++r)
            v[slots_[36 * e + r]] -= J(r / 6, r % 6);
      }
    force_scale_ = nt > 0 ? fsum / nt : 1.0;
    evaluations_ += nt;
  }

  double StaticIncrement::residual_ratio(const Eigen::VectorXd &R) const
  {
    // The explicit rule's unbalanced-force ratio, torques counted as forces at the rim.
    const dem::Particles &p = sys_.particles;
    double                s = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const auto f = R.segment<3>(3 * tangent_.place[i]);
        s += hypot2(f[0], f[1]) + std::abs(f[2]) / p.r[i];
      }
    return s / p.size() / force_scale_;
  }

  bool StaticIncrement::refactorize(Eigen::VectorXd &R)
  {
    const bool first = K_.nonZeros() == 0;
    evaluate(R, true);
    // Disk 0's translation is held by a spring of the mean diagonal: the
    // packing's rigid translation is K's null space and R sums to zero, so the
    // solution is the one with disk 0 fixed. Rattlers: 1e-12 of the mean, which
    // leaves the converged forces alone.
    const int    n = int(q_.size()), fixed = int(3 * tangent_.place[0]);
    const double mean = K_.diagonal().sum() / n;
    for (int i = 0; i < n; ++i)
      K_.coeffRef(i, i) += i == fixed || i == fixed + 1 ? mean : 1e-12 * mean;
    if (first)
      tangent_.ldlt.analyzePattern(K_); // this increment's elimination tree
    tangent_.ldlt.factorize(K_);
    tangent_.factorized = tangent_.ldlt.info() == Eigen::Success;
    return tangent_.factorized;
  }

  StaticOutcome StaticIncrement::solve(const StaticSettings &settings)
  {
    // Modified Newton: the factorised tangent serves (the last increment's,
    // else this start's) until the residual falls by less than a factor 4 per
    // iteration; then this iterate's tangent is factorised.
    StaticOutcome   o;
    Eigen::VectorXd R;
    evaluations_ = 0;
    bool ok      = true;
    if (tangent_.factorized)
      evaluate(R, false);
    else
      ok = refactorize(R), ++o.factorizations;
    o.residual    = residual_ratio(R);
    bool breaking = false;
    while (ok && !breaking && !(o.residual < settings.tolerance) && o.iterations < settings.max_iterations)
      {
        const Eigen::VectorXd dq = tangent_.ldlt.solve(R);
        if (!dq.allFinite())
          break;
        q_ += dq;
        ++o.iterations;
        const double before = o.residual;
        evaluate(R, false);
        o.residual = residual_ratio(R);
        // Near equilibrium (forces within ~1e-4 of the mean force of their
        // end values) a bond 1 % beyond its envelope breaks at the end too:
        // hand over now instead of converging first.
        breaking = o.residual < 1e-4 && broken_bonds(0.99) > 0;
        if (!breaking && !(o.residual < settings.tolerance) && o.residual > 0.25 * before)
          ok = refactorize(R), ++o.factorizations;
      }
    o.evaluations = evaluations_;
    count_active_set(o);
    o.broken = broken_bonds(1.0);
    if (breaking || o.broken > 0)
      o.fallback = StaticFallback::bond_break;
    else if (!(o.residual < settings.tolerance))
      o.fallback = StaticFallback::not_converged;
    else if (!within_skin())
      o.fallback = StaticFallback::beyond_skin;
    if (!ok)
      tangent_.factorized = false;
    return o;
  }

  bool StaticIncrement::within_skin() const
  {
    const auto            ref = sys_.neighbour_reference();
    const dem::Particles &p   = sys_.particles;
    const auto           &H = sys_.cell.H, &Hr = ref.boundary.H_inv;
    Eigen::Matrix2d       H0, Hinv;
    H0 << H[0][0], H[0][1], H[1][0], H[1][1];
    Hinv << Hr[0][0], Hr[0][1], Hr[1][0], Hr[1][1];
    const Eigen::Matrix2d M      = F_ * H0 * Hinv; // the final cell over the rebuild's
    double                moved2 = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const auto            u = q_.segment<3>(3 * tangent_.place[i]);
        const Eigen::Vector2d x = F_ * Eigen::Vector2d(p.x[i], p.y[i]) + u.head<2>();
        moved2                  = std::max(moved2, (x - M * Eigen::Vector2d(ref.x[i], ref.y[i])).squaredNorm());
      }
    return 2 * std::sqrt(moved2) + (M - Eigen::Matrix2d::Identity()).norm() * ref.reach < sys_.skin;
  }

  std::size_t StaticIncrement::broken_bonds(double scale) const
  {
    std::size_t n = 0;
    for (std::size_t e = 0; e < links_.size(); ++e)
      if (links_[e].bond)
        {
          const LinkState &s = state_[e];
          n += breakage_test(sys_.bonds.params[links_[e].index], scale * s.fn, scale * s.fs, scale * s.m) !=
               BreakMode::none;
        }
    return n;
  }

  void StaticIncrement::count_active_set(StaticOutcome &o) const
  {
    for (std::size_t e = 0; e < links_.size(); ++e)
      {
        const Link &k = links_[e];
        const auto &s = state_[e];
        if (!k.bond)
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
        const auto   u = q_.segment<3>(3 * tangent_.place[i]);
        p.x[i]         = F_(0, 0) * x + F_(0, 1) * y + u[0];
        p.y[i]         = F_(1, 0) * x + F_(1, 1) * y + u[1];
        p.theta[i] += u[2];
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
