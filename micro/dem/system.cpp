#include "micro/dem/system.h"
#include "micro/interrupt.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mhbs::micro::dem
{
  namespace
  {
    /// PFC local damping: F − α|F| sign(v), written branch-free (vectorizes).
    inline double damped(double F, double v, double a)
    {
      const double d = std::copysign(a * std::abs(F), v);
      return F - (v != 0 ? d : 0.0);
    }

    /// Damped half kick of one particle, v += h F_damped / m (and ω likewise).
    struct HalfKick
    {
      double       *vx, *vy, *om;
      const double *fx, *fy, *tq, *im, *ii;
      double        a, h;
      explicit HalfKick(Particles &p, double damping, double half_dt)
        : vx(p.vx.data()), vy(p.vy.data()), om(p.omega.data()), fx(p.fx.data()), fy(p.fy.data()),
          tq(p.torque.data()), im(p.inv_mass.data()), ii(p.inv_inertia.data()), a(damping), h(half_dt)
      {}
      void operator()(std::size_t k) const
      {
        vx[k] += h * damped(fx[k], vx[k], a) * im[k];
        vy[k] += h * damped(fy[k], vy[k], a) * im[k];
        om[k] += h * damped(tq[k], om[k], a) * ii[k];
      }
    };
  } // namespace

  template <class Cell>
  double System<Cell>::overlap(std::uint32_t i, std::uint32_t j) const
  {
    const Particles &p  = particles;
    double           dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
    cell.branch(dx, dy);
    return p.r[i] + p.r[j] - std::sqrt(dx * dx + dy * dy);
  }

  template <class Cell>
  void System<Cell>::add_bond(std::uint32_t i, std::uint32_t j, const BondParameters &bp, double R_bar,
                           double t0)
  {
    Bonds &b = bonds;
    b.i.push_back(std::min(i, j));
    b.j.push_back(std::max(i, j));
    b.params.push_back(bp);
    b.state.push_back(BondState{});
    const double u = overlap(i, j);
    b.overlap.push_back(u);
    b.u0.push_back(u);
    b.R_bar.push_back(R_bar);
    b.t0.push_back(t0);
    b.mode.push_back(BreakMode::none);
    b.fresh_break.push_back(0);
    for (auto *v : {&b.fx, &b.fy, &b.ti, &b.tj})
      v->push_back(0.0);
    ++b.intact;
  }

  namespace
  {
    /// Per-particle lists of (pair index << 1 | side), pair indices ascending.
    void build_csr(std::size_t n, const std::vector<std::uint32_t> &I, const std::vector<std::uint32_t> &J,
                   std::vector<std::uint32_t> &start, std::vector<std::uint32_t> &ref)
    {
      start.assign(n + 1, 0);
      for (std::size_t k = 0; k < I.size(); ++k)
        ++start[I[k] + 1], ++start[J[k] + 1];
      for (std::size_t q = 0; q < n; ++q)
        start[q + 1] += start[q];
      ref.resize(2 * I.size());
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t k = 0; k < I.size(); ++k)
        {
          ref[fill[I[k]]++] = static_cast<std::uint32_t>(k << 1);
          ref[fill[J[k]]++] = static_cast<std::uint32_t>((k << 1) | 1u);
        }
    }

    /// Linked-cell grid of the neighbour search: cell index per particle, and
    /// the neighbouring rows/columns (clamped in a box, wrapped round periodically;
    /// a periodic grid of 1 or 2 columns visits each column once).
    struct LinkedCells
    {
      long              nx = 1, ny = 1;
      bool              wraps = false;
      std::vector<long> cell;

      void box(const std::vector<double> &x, const std::vector<double> &y, double h)
      {
        const std::size_t n = x.size();
        double xmin = std::numeric_limits<double>::max(), ymin = xmin, xmax = -xmin, ymax = -xmin;
        for (std::size_t k = 0; k < n; ++k)
          {
            xmin = std::min(xmin, x[k]), xmax = std::max(xmax, x[k]);
            ymin = std::min(ymin, y[k]), ymax = std::max(ymax, y[k]);
          }
        nx = std::max(1L, std::min(100000L, static_cast<long>((xmax - xmin) / h) + 1));
        ny = std::max(1L, std::min(100000L, static_cast<long>((ymax - ymin) / h) + 1));
        cell.resize(n);
        for (std::size_t k = 0; k < n; ++k)
          {
            const long cx = std::min(nx - 1, static_cast<long>((x[k] - xmin) / h));
            const long cy = std::min(ny - 1, static_cast<long>((y[k] - ymin) / h));
            cell[k]       = cy * nx + cx;
          }
      }

      /// w0, w1: the cell widths across the fractional directions s0, s1.
      void periodic(const PeriodicCell &c, const std::vector<double> &x, const std::vector<double> &y,
                    double h, double w0, double w1)
      {
        wraps = true;
        nx    = std::max(1L, std::min(100000L, static_cast<long>(w0 / h)));
        ny    = std::max(1L, std::min(100000L, static_cast<long>(w1 / h)));
        cell.resize(x.size());
        for (std::size_t k = 0; k < x.size(); ++k)
          {
            double s0, s1;
            c.fractional(x[k], y[k], s0, s1);
            const long cx = std::clamp(static_cast<long>(std::floor(s0 * nx)), 0L, nx - 1);
            const long cy = std::clamp(static_cast<long>(std::floor(s1 * ny)), 0L, ny - 1);
            cell[k]       = cy * nx + cx;
          }
      }

      void range(long c, long count, long &lo, long &hi) const
      {
        if (!wraps)
          lo = std::max(0L, c - 1), hi = std::min(count - 1, c + 1);
        else if (count >= 3)
          lo = c - 1, hi = c + 1;
        else
          lo = 0, hi = count - 1;
      }
      static long wrapped(long c, long count) { return c < 0 ? c + count : (c >= count ? c - count : c); }
    };
  } // namespace

  template <class Cell>
  void System<Cell>::build_bond_csr()
  {
    build_csr(particles.size(), bonds.i, bonds.j, bp_start_, bp_ref_);
    bond_csr_size_ = bonds.size();
  }

  template <class Cell>
  void System<Cell>::rebuild_neighbours()
  {
    const Particles  &p = particles;
    const std::size_t n = p.size();
    ++rebuilds;
    if (skin <= 0)
      skin = 0.1 * *std::min_element(p.r.begin(), p.r.end());
    double rmax = 0;
    for (std::size_t k = 0; k < n; ++k)
      rmax = std::max(rmax, p.r[k]);
    const double h = 2 * rmax + skin;
    reach_         = h;

    // Linked cells: over the particles' bounding box (walls), or over the
    // fractional coordinates of the periodic cell, wrapping round.
    LinkedCells grid;
    if constexpr (Cell::periodic)
      {
        for (std::size_t k = 0; k < n; ++k)
          cell.wrap(particles.x[k], particles.y[k]);
        const double w0 = cell.width_across(1), w1 = cell.width_across(0);
        if (!(2 * h < std::min(w0, w1)))
          throw std::runtime_error("periodic cell narrower than twice the interaction reach");
        grid.periodic(cell, p.x, p.y, h, w0, w1);
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b)
            H_ref_[a][b] = cell.Hinv[a][b];
      }
    else
      grid.box(p.x, p.y, h);
    x_ref_ = p.x, y_ref_ = p.y, wall_ref_ = walls.pos;
    const long nx = grid.nx, ny = grid.ny;
    auto cell_of = [&](std::size_t k) { return grid.cell[k]; };
    cell_start_.assign(nx * ny + 1, 0);
    for (std::size_t k = 0; k < n; ++k)
      ++cell_start_[cell_of(k) + 1];
    for (long c = 0; c < nx * ny; ++c)
      cell_start_[c + 1] += cell_start_[c];
    cell_items_.resize(n);
    {
      std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
      for (std::size_t k = 0; k < n; ++k) // ascending k inside each cell
        cell_items_[fill[cell_of(k)]++] = static_cast<std::uint32_t>(k);
    }

    // New candidate pairs, sorted by (i, j).
    new_i_.clear(), new_j_.clear();
    for (std::size_t a = 0; a < n; ++a)
      {
        const long        c  = cell_of(a);
        const long        cx = c % nx, cy = c / nx;
        const std::size_t first = new_j_.size();
        long              ylo, yhi, xlo, xhi;
        grid.range(cy, ny, ylo, yhi), grid.range(cx, nx, xlo, xhi);
        for (long oy = ylo; oy <= yhi; ++oy)
          for (long ox = xlo; ox <= xhi; ++ox)
            {
              const long cc = grid.wrapped(oy, ny) * nx + grid.wrapped(ox, nx);
              for (std::uint32_t s = cell_start_[cc]; s < cell_start_[cc + 1]; ++s)
                {
                  const std::uint32_t b = cell_items_[s];
                  if (b <= a)
                    continue;
                  double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
                  cell.branch(dx, dy);
                  const double reach = p.r[a] + p.r[b] + skin;
                  if (dx * dx + dy * dy < reach * reach)
                    {
                      new_i_.push_back(static_cast<std::uint32_t>(a));
                      new_j_.push_back(b);
                    }
                }
            }
        std::sort(new_j_.begin() + first, new_j_.end());
      }

    // Carry the shear history of pairs present in both lists (both sorted).
    new_fs_.assign(new_i_.size(), 0.0);
    for (std::size_t a = 0, b = 0; a < new_i_.size() && b < pairs.size();)
      {
        const std::uint64_t ka = (std::uint64_t(new_i_[a]) << 32) | new_j_[a];
        const std::uint64_t kb = (std::uint64_t(pairs.i[b]) << 32) | pairs.j[b];
        if (ka == kb)
          new_fs_[a++] = pairs.fs[b++];
        else if (ka < kb)
          ++a;
        else
          ++b;
      }
    pairs.i.swap(new_i_), pairs.j.swap(new_j_), pairs.fs.swap(new_fs_);
    const std::size_t m = pairs.size();
    for (auto *v : {&pairs.fn, &pairs.fx, &pairs.fy, &pairs.ti, &pairs.tj})
      v->assign(m, 0.0);

    build_lists();
  }

  template <class Cell>
  void System<Cell>::build_lists()
  {
    const Particles  &p = particles;
    const std::size_t n = p.size();
    build_csr(n, pairs.i, pairs.j, pp_start_, pp_ref_);
    build_bond_csr();

    // Particles that may touch a wall before the next rebuild.
    for (auto &l : near_wall_)
      l.clear();
    if constexpr (!Cell::periodic)
      for (std::size_t k = 0; k < n; ++k)
        {
          const double reach = p.r[k] + skin;
          const auto   u     = static_cast<std::uint32_t>(k);
          const double x = x_ref_[k], y = y_ref_[k];
          if (x - wall_ref_[wall_left] < reach)
            near_wall_[wall_left].push_back(u);
          if (wall_ref_[wall_right] - x < reach)
            near_wall_[wall_right].push_back(u);
          if (y - wall_ref_[wall_bottom] < reach)
            near_wall_[wall_bottom].push_back(u);
          if (wall_ref_[wall_top] - y < reach)
            near_wall_[wall_top].push_back(u);
        }
  }

  template <class Cell>
  typename System<Cell>::NeighbourReference System<Cell>::neighbour_reference() const
  {
    NeighbourReference r;
    r.x = x_ref_, r.y = y_ref_, r.reach = reach_, r.walls = wall_ref_;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        r.H_inv[a][b] = H_ref_[a][b];
    return r;
  }

  template <class Cell>
  void System<Cell>::set_neighbour_reference(const NeighbourReference &r)
  {
    x_ref_ = r.x, y_ref_ = r.y, reach_ = r.reach, wall_ref_ = r.walls;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        H_ref_[a][b] = r.H_inv[a][b];
    build_lists();
  }

  template <class Cell>
  void System<Cell>::compute_forces(double h)
  {
    Particles        &p  = particles;
    const std::size_t n  = p.size();
    const double *x = p.x.data(), *y = p.y.data(), *vx = p.vx.data(), *vy = p.vy.data(),
                 *om = p.omega.data(), *r = p.r.data();
    const ContactLaw   law          = contact;
    const std::int64_t parallel_min = parallel_min_items;
    const Cell         cl           = cell;
    // Tangential velocity of the contact: the mean spin of a periodic cell is
    // added to each disk's stored (fluctuating) spin.
    const double sp = cl.spin();
    auto         spun = [sp](double o) {
      if constexpr (Cell::periodic)
        return o + sp;
      else
        return (void)sp, o;
    };

    // Grain contacts.
    const std::int64_t m = static_cast<std::int64_t>(pairs.size());
    {
      const std::uint32_t *pi = pairs.i.data(), *pj = pairs.j.data();
      double *fs = pairs.fs.data(), *fn = pairs.fn.data(), *fx = pairs.fx.data(), *fy = pairs.fy.data(),
             *ti = pairs.ti.data(), *tj = pairs.tj.data();
      std::uint64_t touching = 0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(+ : touching) if (threads > 1 && m >= parallel_min)
      for (std::int64_t k = 0; k < m; ++k)
        {
          const std::uint32_t a = pi[k], b = pj[k];
          double              dx = x[b] - x[a], dy = y[b] - y[a];
          cl.branch(dx, dy);
          const double d2 = dx * dx + dy * dy, rs = r[a] + r[b];
          if (d2 >= rs * rs)
            {
              fs[k] = fn[k] = fx[k] = fy[k] = ti[k] = tj[k] = 0.0;
              continue;
            }
          ++touching;
          const double d = std::sqrt(d2), inv = 1.0 / d;
          const double nx = dx * inv, ny = dy * inv; // normal from a to b
          double       dvx = vx[b] - vx[a], dvy = vy[b] - vy[a];
          cl.image_velocity(dx, dy, dvx, dvy);
          const double vt = -dvx * ny + dvy * nx - spun(om[a]) * r[a] - spun(om[b]) * r[b];
          const double f  = contact_force(law, rs - d, vt * h, fs[k]);
          const double s  = fs[k];
          fn[k]           = f;
          fx[k]           = f * nx - s * ny;
          fy[k]           = f * ny + s * nx;
          ti[k]           = -r[a] * s;
          tj[k]           = -r[b] * s;
        }
      contact_updates += touching;
    }

    // Bonds, in parallel with the grain contacts.
    const std::int64_t nb = static_cast<std::int64_t>(bonds.size());
    if (bonds.intact > 0)
      {
        Bonds        &B      = bonds;
        std::uint64_t evals  = 0;
        std::uint64_t broken = 0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(+ : evals, broken) if (threads > 1 && nb >= parallel_min)
        for (std::int64_t k = 0; k < nb; ++k)
          {
            BondState &s = B.state[k];
            if (!s.intact)
              continue;
            ++evals;
            const std::uint32_t a = B.i[k], b = B.j[k];
            double              dx = x[b] - x[a], dy = y[b] - y[a];
            cl.branch(dx, dy);
            const double d = std::sqrt(dx * dx + dy * dy), inv = 1.0 / d;
            const double nx = dx * inv, ny = dy * inv;
            double       dvx = vx[b] - vx[a], dvy = vy[b] - vy[a];
            cl.image_velocity(dx, dy, dvx, dvy);
            const double vt = -dvx * ny + dvy * nx - spun(om[a]) * r[a] - spun(om[b]) * r[b];
            const double un = r[a] + r[b] - d;
            const BreakMode mode =
              update_bond(B.params[k], s, un - B.overlap[k], -vt * h, (om[b] - om[a]) * h);
            B.overlap[k] = un;
            if (mode != BreakMode::none)
              {
                B.mode[k]        = mode;
                B.fresh_break[k] = 1;
                ++broken;
              }
            B.fx[k] = s.Fn * nx - s.Fs * ny;
            B.fy[k] = s.Fn * ny + s.Fs * nx;
            B.ti[k] = -r[a] * s.Fs + s.M;
            B.tj[k] = -r[b] * s.Fs - s.M;
          }
        contact_updates += evals;
        if (broken > 0) // record in bond order: independent of the thread count
          for (std::int64_t k = 0; k < nb; ++k)
            if (B.fresh_break[k])
              {
                B.fresh_break[k]      = 0;
                const std::uint32_t a = B.i[k], b = B.j[k];
                double              cx = 0.5 * (x[a] + x[b]), cy = 0.5 * (y[a] + y[b]);
                if constexpr (Cell::periodic)
                  {
                    double dx = x[b] - x[a], dy = y[b] - y[a];
                    cl.branch(dx, dy);
                    cx = x[a] + 0.5 * dx, cy = y[a] + 0.5 * dy;
                  }
                B.breaks.push_back({steps, time, cx, cy, static_cast<std::uint32_t>(k), B.mode[k]});
                B.fx[k] = B.fy[k] = B.ti[k] = B.tj[k] = 0.0;
                --B.intact;
              }
      }

    // Gather: each particle sums its pairs in pair order, then its bonds in bond
    // order — the same additions in the same order whatever the thread count.
    if (bond_csr_size_ != bonds.size())
      build_bond_csr();
    double      *Fx = p.fx.data(), *Fy = p.fy.data(), *T = p.torque.data();
    const auto  *ps = pp_start_.data(), *pr = pp_ref_.data(), *bs = bp_start_.data(), *br = bp_ref_.data();
    const double *pfn = pairs.fn.data(), *pfs = pairs.fs.data(), *pfx = pairs.fx.data(), *pfy = pairs.fy.data(),
                 *pti = pairs.ti.data(), *ptj = pairs.tj.data();
    const double *bfx = bonds.fx.data(), *bfy = bonds.fy.data(), *bti = bonds.ti.data(), *btj = bonds.tj.data();
    const BondState *bst = bonds.state.data();
    const bool       any_bond = bonds.intact > 0;
    const std::int64_t np = static_cast<std::int64_t>(n);
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1 && np >= parallel_min)
    for (std::int64_t q = 0; q < np; ++q)
      {
        double gx = 0.0, gy = 0.0, gt = 0.0;
        for (std::uint32_t s = ps[q]; s < ps[q + 1]; ++s)
          {
            const std::uint32_t ref = pr[s], k = ref >> 1;
            if (pfn[k] == 0 && pfs[k] == 0)
              continue;
            if (ref & 1u)
              gx += pfx[k], gy += pfy[k], gt += ptj[k];
            else
              gx -= pfx[k], gy -= pfy[k], gt += pti[k];
          }
        if (any_bond)
          for (std::uint32_t s = bs[q]; s < bs[q + 1]; ++s)
            {
              const std::uint32_t ref = br[s], k = ref >> 1;
              if (!bst[k].intact)
                continue;
              if (ref & 1u)
                gx += bfx[k], gy += bfy[k], gt += btj[k];
              else
                gx -= bfx[k], gy -= bfy[k], gt += bti[k];
            }
        Fx[q] = gx, Fy[q] = gy, T[q] = gt;
      }

    // Walls: frictionless linear springs.
    if constexpr (!Cell::periodic)
    for (int w = 0; w < 4; ++w)
      {
        double       F  = 0;
        int          nc = 0;
        const double wp = walls.pos[w];
        for (const std::uint32_t k : near_wall_[w])
          {
            double ov;
            switch (w)
              {
                case wall_left: ov = r[k] - (x[k] - wp); break;
                case wall_right: ov = r[k] - (wp - x[k]); break;
                case wall_bottom: ov = r[k] - (y[k] - wp); break;
                default: ov = r[k] - (wp - y[k]); break;
              }
            if (ov <= 0)
              continue;
            const double f = walls.kn * ov;
            F += f, ++nc;
            switch (w)
              {
                case wall_left: Fx[k] += f; break;
                case wall_right: Fx[k] -= f; break;
                case wall_bottom: Fy[k] += f; break;
                default: Fy[k] -= f; break;
              }
          }
        walls.force[w]    = F;
        walls.contacts[w] = nc;
      }
    (void)n;
  }

  template <class Cell>
  void System<Cell>::kick(double half_dt)
  {
    const HalfKick     kick_k(particles, damping, half_dt);
    const std::int64_t parallel_min = parallel_min_items;
    const std::int64_t n = static_cast<std::int64_t>(particles.size());
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1 && n >= parallel_min)
    for (std::int64_t k = 0; k < n; ++k)
      kick_k(k);
  }

  template <class Cell>
  void System<Cell>::refresh()
  {
    rebuild_neighbours();
    compute_forces(0.0); // no velocity increments: refresh() leaves histories as they are
  }

  template <class Cell>
  void System<Cell>::step()
  {
    throw_if_interrupted(); // a consistent state: between two steps
    if (x_ref_.size() != particles.size())
      refresh();
    Particles        &p = particles;
    const std::size_t n = p.size();
    const HalfKick    kick_k(p, damping, 0.5 * dt);
    const std::int64_t parallel_min = parallel_min_items;
    double           *x = p.x.data(), *y = p.y.data(), *th = p.theta.data();
    const double     *vx = p.vx.data(), *vy = p.vy.data(), *om = p.omega.data();
    const double     *xr = x_ref_.data(), *yr = y_ref_.data();
    double            moved2 = 0;
    // First half kick (damped with the current velocity's sign) and drift, fused;
    // the largest displacement since the last rebuild comes out of the same pass.
    const std::int64_t nn = static_cast<std::int64_t>(n);
    if constexpr (Cell::periodic)
      {
        // Drift with v' + L x; the cell follows Ḣ = L H with the same map, so a
        // particle's displacement relative to the affine map M = H H_ref⁻¹ is
        // what moves it against its neighbours.
        const PeriodicCell &c = cell;
        const double        L00 = c.L[0][0], L01 = c.L[0][1], L10 = c.L[1][0], L11 = c.L[1][1];
        const double        sp  = c.spin();
        cell.advance(dt);
        double M[2][2];
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b)
            M[a][b] = cell.H[a][0] * H_ref_[0][b] + cell.H[a][1] * H_ref_[1][b];
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : moved2) if (threads > 1 && nn >= parallel_min)
        for (std::int64_t k = 0; k < nn; ++k)
          {
            kick_k(k);
            const double x0 = x[k], y0 = y[k];
            x[k] += dt * (vx[k] + L00 * x0 + L01 * y0);
            y[k] += dt * (vy[k] + L10 * x0 + L11 * y0);
            th[k] += dt * (om[k] + sp);
            const double dx = x[k] - (M[0][0] * xr[k] + M[0][1] * yr[k]);
            const double dy = y[k] - (M[1][0] * xr[k] + M[1][1] * yr[k]);
            moved2          = std::max(moved2, dx * dx + dy * dy);
          }
        // Two disks approach by at most 2 max|d| + |M − I| · reach before the next rebuild.
        const double strain = std::sqrt((M[0][0] - 1) * (M[0][0] - 1) + M[0][1] * M[0][1] +
                                        M[1][0] * M[1][0] + (M[1][1] - 1) * (M[1][1] - 1));
        time += dt;
        ++steps;
        if (2 * std::sqrt(moved2) + strain * reach_ > skin)
          rebuild_neighbours();
        compute_forces(dt);
        kick(0.5 * dt);
        return;
      }
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : moved2) if (threads > 1 && nn >= parallel_min)
    for (std::int64_t k = 0; k < nn; ++k)
      {
        kick_k(k);
        x[k] += dt * vx[k];
        y[k] += dt * vy[k];
        th[k] += dt * om[k];
        const double dx = x[k] - xr[k], dy = y[k] - yr[k];
        moved2          = std::max(moved2, dx * dx + dy * dy);
      }
    bool rebuild = moved2 > 0.25 * skin * skin;
    for (int w = 0; w < 4; ++w)
      {
        walls.pos[w] += dt * walls.vel[w];
        rebuild = rebuild || std::abs(walls.pos[w] - wall_ref_[w]) > 0.5 * skin;
      }
    time += dt;
    ++steps;
    if (rebuild)
      rebuild_neighbours();
    compute_forces(dt);
    kick(0.5 * dt);
  }

  template <class Cell>
  void System<Cell>::run(std::uint64_t n)
  {
    for (std::uint64_t k = 0; k < n; ++k)
      step();
  }

  template <class Cell>
  double System<Cell>::critical_time_step(double safety) const
  {
    const Particles  &p = particles;
    const std::size_t n = p.size();
    std::vector<double> k_sum(n, 0.0);
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (overlap(pairs.i[k], pairs.j[k]) > 0)
        {
          k_sum[pairs.i[k]] += contact.kn + contact.ks;
          k_sum[pairs.j[k]] += contact.kn + contact.ks;
        }
    for (std::size_t k = 0; k < bonds.size(); ++k)
      if (bonds.state[k].intact)
        {
          const BondParameters &b = bonds.params[k];
          const auto            a = bonds.i[k], c = bonds.j[k];
          k_sum[a] += b.kn + b.ks + b.kr / (p.r[a] * p.r[a]);
          k_sum[c] += b.kn + b.ks + b.kr / (p.r[c] * p.r[c]);
        }
    double dt_min = std::numeric_limits<double>::max();
    const double wall_k  = Cell::periodic ? 0.0 : 2 * walls.kn;
    const double floor_k = 4 * (contact.kn + contact.ks) + wall_k;
    for (std::size_t k = 0; k < n; ++k)
      dt_min = std::min(dt_min, std::sqrt(p.mass[k] / std::max(k_sum[k] + wall_k, floor_k)));
    return safety * dt_min;
  }

  template <class Cell>
  Stress System<Cell>::love_weber_stress() const
  {
    const Particles &p = particles;
    double           sxx = 0, syy = 0, sxy = 0, syx = 0;
    auto add = [&](std::uint32_t a, std::uint32_t b, double fx, double fy) {
      double lx = p.x[b] - p.x[a], ly = p.y[b] - p.y[a];
      cell.branch(lx, ly);
      sxx += fx * lx, syy += fy * ly, sxy += fx * ly, syx += fy * lx;
    };
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (pairs.fn[k] != 0 || pairs.fs[k] != 0)
        add(pairs.i[k], pairs.j[k], pairs.fx[k], pairs.fy[k]);
    for (std::size_t k = 0; k < bonds.size(); ++k)
      if (bonds.state[k].intact)
        add(bonds.i[k], bonds.j[k], bonds.fx[k], bonds.fy[k]);
    if constexpr (Cell::periodic)
      {
        const double A = cell.area();
        return {sxx / A, syy / A, 0.5 * (sxy + syx) / A};
      }
    // Wall contacts: force on the particle ⊗ (centre − contact point).
    for (std::size_t k = 0; k < p.size(); ++k)
      {
        const double ol = p.r[k] - (p.x[k] - walls.pos[wall_left]);
        const double orr = p.r[k] - (walls.pos[wall_right] - p.x[k]);
        const double ob = p.r[k] - (p.y[k] - walls.pos[wall_bottom]);
        const double ot = p.r[k] - (walls.pos[wall_top] - p.y[k]);
        if (ol > 0)
          sxx += walls.kn * ol * (p.r[k] - ol);
        if (orr > 0)
          sxx += walls.kn * orr * (p.r[k] - orr);
        if (ob > 0)
          syy += walls.kn * ob * (p.r[k] - ob);
        if (ot > 0)
          syy += walls.kn * ot * (p.r[k] - ot);
      }
    const double A = walls.width() * walls.height();
    return {sxx / A, syy / A, 0.5 * (sxy + syx) / A};
  }

  template <class Cell>
  Stress System<Cell>::wall_stress() const
  {
    return {(walls.force[wall_left] + walls.force[wall_right]) / (2 * walls.height()),
            (walls.force[wall_bottom] + walls.force[wall_top]) / (2 * walls.width()), 0.0};
  }

  template <class Cell>
  double System<Cell>::unbalanced_force_ratio() const
  {
    const Particles &p = particles;
    double           sum_f = 0, sum_c = 0;
    std::size_t      nc = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
      sum_f += std::hypot(p.fx[k], p.fy[k]);
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (pairs.fn[k] != 0)
        sum_c += std::hypot(pairs.fx[k], pairs.fy[k]), ++nc;
    for (std::size_t k = 0; k < bonds.size(); ++k)
      if (bonds.state[k].intact)
        sum_c += std::hypot(bonds.fx[k], bonds.fy[k]), ++nc;
    if (nc == 0 || sum_c == 0)
      return sum_f > 0 ? 1.0 : 0.0;
    return (sum_f / p.size()) / (sum_c / nc);
  }

  template <class Cell>
  std::size_t System<Cell>::touching_pairs() const
  {
    std::size_t c = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k)
      c += pairs.fn[k] > 0;
    return c;
  }

  template <class Cell>
  double System<Cell>::coordination_number() const
  {
    std::size_t c = touching_pairs();
    for (std::size_t k = 0; k < bonds.size(); ++k)
      c += bonds.state[k].intact && bonds.overlap[k] <= 0;
    return particles.size() ? 2.0 * c / particles.size() : 0.0;
  }

  template <class Cell>
  double System<Cell>::kinetic_energy() const
  {
    const Particles &p = particles;
    double           e = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
      e += 0.5 * p.mass[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) +
           0.5 * p.omega[k] * p.omega[k] / p.inv_inertia[k];
    return e;
  }

  template class System<WalledCell>;
  template class System<PeriodicCell>;
} // namespace mhbs::micro::dem
