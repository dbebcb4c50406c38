// The Verlet pair list: linked cells over the particles' bounding box (walls) or
// over the fractional coordinates of the periodic cell, the candidate pairs
// sorted by (i, j), the shear history of surviving pairs carried over by merging
// the two sorted lists, and the per-particle (CSR) pair, bond and wall lists of
// the gather.
#include "micro/dem/system.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "micro/dem/thread_team.h"

namespace mhbs::micro::dem
{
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

    using detail::LinkedCells;

    /// Particles sorted by cell (ascending index inside each cell): start/items.
    void sort_into_cells(const LinkedCells &grid, std::vector<std::uint32_t> &start, std::vector<std::uint32_t> &items)
    {
      const std::size_t n  = grid.cell.size();
      const long        nc = grid.nx * grid.ny;
      start.assign(nc + 1, 0);
      for (std::size_t k = 0; k < n; ++k)
        ++start[grid.cell[k] + 1];
      for (long c = 0; c < nc; ++c)
        start[c + 1] += start[c];
      items.resize(n);
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t k = 0; k < n; ++k) // ascending k inside each cell
        items[fill[grid.cell[k]]++] = static_cast<std::uint32_t>(k);
    }

    /// New candidate pairs (centres closer than r_a + r_b + skin) of the
    /// particles a in [lo, hi), sorted by (i, j): the ranges of a partition,
    /// concatenated in order, give the list of the whole range.
    template <class Cell>
    void find_candidates(const LinkedCells &grid, const std::vector<std::uint32_t> &cell_start,
                         const std::vector<std::uint32_t> &cell_items, const Particles &p, const Cell &cell,
                         double skin, std::size_t lo, std::size_t hi, std::vector<std::uint32_t> &out_i,
                         std::vector<std::uint32_t> &out_j)
    {
      // The lists grow in local vectors (the buffers moved in and out): the
      // threads' output vectors sit side by side in System::team_i_, and a
      // push_back into them would move their shared cache line between the
      // cores at every pair (the search ran 4× slower per disk on two threads).
      std::vector<std::uint32_t> new_i, new_j;
      new_i.swap(out_i), new_j.swap(out_j);
      const long nx = grid.nx, ny = grid.ny;
      new_i.clear(), new_j.clear();
      for (std::size_t a = lo; a < hi; ++a)
        {
          const long        c  = grid.cell[a];
          const long        cx = c % nx, cy = c / nx;
          const std::size_t first = new_j.size();
          long              ylo, yhi, xlo, xhi;
          grid.range(cy, ny, ylo, yhi), grid.range(cx, nx, xlo, xhi);
          for (long oy = ylo; oy <= yhi; ++oy)
            for (long ox = xlo; ox <= xhi; ++ox)
              {
                const long cc = grid.wrapped(oy, ny) * nx + grid.wrapped(ox, nx);
                for (std::uint32_t s = cell_start[cc]; s < cell_start[cc + 1]; ++s)
                  {
                    const std::uint32_t b = cell_items[s];
                    if (b <= a)
                      continue;
                    double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
                    cell.branch(dx, dy);
                    const double reach = p.r[a] + p.r[b] + skin;
                    if (dx * dx + dy * dy < reach * reach)
                      {
                        new_i.push_back(static_cast<std::uint32_t>(a));
                        new_j.push_back(b);
                      }
                  }
              }
          std::sort(new_j.begin() + first, new_j.end());
        }
      out_i.swap(new_i), out_j.swap(new_j);
    }

    /// Interleaves the bits of (cx, cy): the cell's position on the Morton curve.
    std::uint64_t morton(std::uint32_t cx, std::uint32_t cy)
    {
      auto spread = [](std::uint64_t v) {
        v = (v | v << 16) & 0x0000FFFF0000FFFFull;
        v = (v | v << 8) & 0x00FF00FF00FF00FFull;
        v = (v | v << 4) & 0x0F0F0F0F0F0F0F0Full;
        v = (v | v << 2) & 0x3333333333333333ull;
        v = (v | v << 1) & 0x5555555555555555ull;
        return v;
      };
      return spread(cx) | spread(cy) << 1;
    }

    /// The shear history of the pairs present in both lists (both sorted by (i, j)):
    /// the new pairs [0, count) against the old pairs [b, end); new_fs[0, count) is set.
    void carry_history(const Pairs &old, std::size_t b, std::size_t end, const std::uint32_t *new_i,
                       const std::uint32_t *new_j, std::size_t count, double *new_fs)
    {
      std::fill(new_fs, new_fs + count, 0.0);
      for (std::size_t a = 0; a < count && b < end;)
        {
          const std::uint64_t ka = (std::uint64_t(new_i[a]) << 32) | new_j[a];
          const std::uint64_t kb = (std::uint64_t(old.i[b]) << 32) | old.j[b];
          if (ka == kb)
            new_fs[a++] = old.fs[b++];
          else if (ka < kb)
            ++a;
          else
            ++b;
        }
    }
  } // namespace

  template <class Cell>
  void System<Cell>::build_bond_csr()
  {
    build_csr(particles.size(), bonds.i, bonds.j, team_.bond_start, team_.bond_ref);
    team_.bond_lists_size = bonds.size();
    // Bonds made from the sorted pair list come by their smaller end; a
    // renumbering (permute()) or bonds added by hand may not.
    bool by_row = true;
    for (std::size_t k = 1; k < bonds.size() && by_row; ++k)
      by_row = std::min(bonds.i[k - 1], bonds.j[k - 1]) <= std::min(bonds.i[k], bonds.j[k]);
    team_.bonds_by_row = by_row;
  }

  template <class Cell>
  void System<Cell>::rebuild_neighbours()
  {
    prepare_rebuild();
    find_candidates(grid_, cell_start_, cell_items_, particles, cell, skin, 0, particles.size(), new_i_, new_j_);
    finish_rebuild();
  }

  template <class Cell>
  void System<Cell>::rebuild_neighbours_in_team(std::exception_ptr &failure)
  {
    // The search, nine cells per disk, is almost all of a rebuild's time: each
    // thread searches a contiguous range of disks into its own lists, which,
    // concatenated in thread order, are the one-thread list (the same pairs in
    // the same order). Each thread then puts its pairs in place and carries
    // their histories; binning before and the lists after stay on one thread.
    const int nt = detail::team_size(), t = detail::thread_id();
    detail::team_single([&] {
      try
        {
          prepare_rebuild();
          if (team_i_.size() < static_cast<std::size_t>(nt))
            team_i_.resize(nt), team_j_.resize(nt);
        }
      catch (...)
        {
          failure = std::current_exception();
        }
    });
    if (failure) // the same for every thread (read after the single's barrier)
      return;
    // Each thread searches the disks of its force-pass range where that is
    // current (sized from the measured busy times, so a slower core gets fewer).
    std::size_t lo, hi;
    team_.team_range(t, nt, particles.size(), lo, hi);
    find_candidates(grid_, cell_start_, cell_items_, particles, cell, skin, lo, hi, team_i_[t], team_j_[t]);
    detail::team_barrier();
    detail::team_single([&] {
      team_offset_.assign(nt + 1, 0);
      for (int u = 0; u < nt; ++u)
        team_offset_[u + 1] = team_offset_[u] + team_i_[u].size();
      new_i_.resize(team_offset_[nt]), new_j_.resize(team_offset_[nt]), new_fs_.resize(team_offset_[nt]);
    });
    // Each thread puts its pairs in place and carries their histories from the
    // old pairs of the same disk range (keys of other ranges never match).
    const std::size_t off = team_offset_[t], count = team_i_[t].size();
    std::copy(team_i_[t].begin(), team_i_[t].end(), new_i_.begin() + off);
    std::copy(team_j_[t].begin(), team_j_[t].end(), new_j_.begin() + off);
    const auto first = [&](std::size_t q) {
      return static_cast<std::size_t>(std::lower_bound(pairs.i.begin(), pairs.i.end(), q) - pairs.i.begin());
    };
    carry_history(pairs, first(lo), first(hi), new_i_.data() + off, new_j_.data() + off, count, new_fs_.data() + off);
    detail::team_barrier();
    detail::team_single([&] {
      adopt_new_pairs();
      prepare_force_lists(nt);
    });
  }

  template <class Cell>
  void System<Cell>::prepare_rebuild()
  {
    Particles        &p = particles;
    const std::size_t n = p.size();
    ++rebuilds;
    if (skin <= 0)
      skin = 0.1 * *std::min_element(p.r.begin(), p.r.end());
    double rmax = 0;
    for (std::size_t k = 0; k < n; ++k)
      rmax = std::max(rmax, p.r[k]);
    const double h = 2 * rmax + skin;
    reach_         = h;

    cell.wrap(p);
    cell.check_reach(h);
    if (reorder_interval > 0 && rebuilds % static_cast<std::uint64_t>(reorder_interval) == 0)
      permute_arrays(spatial_order(h));
    grid_.bin(cell, p.x, p.y, h);
    cell.save_reference();
    x_ref_ = p.x, y_ref_ = p.y;
    sort_into_cells(grid_, cell_start_, cell_items_);
  }

  template <class Cell>
  void System<Cell>::finish_rebuild()
  {
    new_fs_.resize(new_i_.size());
    carry_history(pairs, 0, pairs.size(), new_i_.data(), new_j_.data(), new_i_.size(), new_fs_.data());
    adopt_new_pairs();
  }

  template <class Cell>
  void System<Cell>::adopt_new_pairs()
  {
    pairs.i.swap(new_i_), pairs.j.swap(new_j_), pairs.fs.swap(new_fs_);
    pairs.fn.assign(pairs.size(), 0.0);
    build_lists();
  }

  template <class Cell>
  std::vector<std::uint32_t> System<Cell>::spatial_order(double h) const
  {
    const Particles &p = particles;
    LinkedCells      grid;
    grid.bin(cell, p.x, p.y, h);
    std::vector<std::uint64_t> key(p.size());
    for (std::size_t k = 0; k < p.size(); ++k)
      key[k] = morton(static_cast<std::uint32_t>(grid.cell[k] % grid.nx),
                      static_cast<std::uint32_t>(grid.cell[k] / grid.nx));
    std::vector<std::uint32_t> order(p.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      order[k] = static_cast<std::uint32_t>(k);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    return order;
  }

  template <class Cell>
  void System<Cell>::permute(const std::vector<std::uint32_t> &order)
  {
    permute_arrays(order);
    if (x_ref_.size() == particles.size())
      build_lists();
  }

  template <class Cell>
  void System<Cell>::permute_arrays(const std::vector<std::uint32_t> &order)
  {
    const std::size_t n = particles.size();
    if (order.size() != n)
      throw std::invalid_argument("System::permute: the order must list every particle once");
    std::vector<std::uint32_t> where(n, std::numeric_limits<std::uint32_t>::max()); // old index -> new
    for (std::size_t k = 0; k < n; ++k)
      {
        if (order[k] >= n || where[order[k]] != std::numeric_limits<std::uint32_t>::max())
          throw std::invalid_argument("System::permute: the order must list every particle once");
        where[order[k]] = static_cast<std::uint32_t>(k);
      }
    particles.permute(order);
    if (x_ref_.size() == n)
      {
        std::vector<double> b(n);
        for (std::vector<double> *a : {&x_ref_, &y_ref_})
          {
            for (std::size_t k = 0; k < n; ++k)
              b[k] = (*a)[order[k]];
            a->swap(b);
          }
      }
    // Bonds: new ends, same order and orientation (the same kinematics, bit for bit).
    for (std::size_t k = 0; k < bonds.size(); ++k)
      bonds.i[k] = where[bonds.i[k]], bonds.j[k] = where[bonds.j[k]];
    // Pairs: new ends with i < j (fn and the shear history fs are frame-free: a
    // swapped pair's force vector, recomputed from the reversed branch vector, is
    // exactly minus the old one), sorted by (i, j) again.
    Pairs                     &q = pairs;
    const std::size_t          m = q.size();
    std::vector<std::uint64_t> key(m);
    for (std::size_t k = 0; k < m; ++k)
      {
        std::uint32_t a = where[q.i[k]], b = where[q.j[k]];
        if (a > b)
          std::swap(a, b);
        q.i[k] = a, q.j[k] = b;
        key[k] = (std::uint64_t(a) << 32) | b;
      }
    std::vector<std::uint32_t> by(m);
    for (std::size_t k = 0; k < m; ++k)
      by[k] = static_cast<std::uint32_t>(k);
    std::sort(by.begin(), by.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    std::vector<std::uint32_t> u(m);
    for (std::vector<std::uint32_t> *a : {&q.i, &q.j})
      {
        for (std::size_t k = 0; k < m; ++k)
          u[k] = (*a)[by[k]];
        a->swap(u);
      }
    std::vector<double> d(m);
    for (std::vector<double> *a : {&q.fs, &q.fn})
      if (a->size() == m)
        {
          for (std::size_t k = 0; k < m; ++k)
            d[k] = (*a)[by[k]];
          a->swap(d);
        }
  }

  template <class Cell>
  void System<Cell>::build_lists()
  {
    team_.part_threads = 0; // the thread partition follows the new pairs
    build_bond_csr();
    cell.build_boundary_lists(particles, x_ref_, y_ref_, skin);
    // The pairs' minimum images: constant until the next rebuild (the reach is
    // below half the cell widths; positions are wrapped only at rebuilds).
    using K              = decltype(cell.kernel());
    const K           cl = cell.kernel();
    const std::size_t m  = K::cached_images ? pairs.size() : 0;
    image0_.resize(m), image1_.resize(m);
    for (std::size_t k = 0; k < m; ++k)
      {
        const std::uint32_t a = pairs.i[k], b = pairs.j[k];
        cl.image(particles.x[b] - particles.x[a], particles.y[b] - particles.y[a], image0_[k], image1_[k]);
      }
  }

  template <class Cell>
  typename System<Cell>::NeighbourReference System<Cell>::neighbour_reference() const
  {
    NeighbourReference r;
    r.x = x_ref_, r.y = y_ref_, r.reach = reach_, r.boundary = cell.ref;
    return r;
  }

  template <class Cell>
  void System<Cell>::set_neighbour_reference(const NeighbourReference &r)
  {
    x_ref_ = r.x, y_ref_ = r.y, reach_ = r.reach, cell.ref = r.boundary;
    build_lists();
  }

#define MHBS_INSTANTIATE(Cell)                                                                                \
  template std::vector<std::uint32_t>       System<Cell>::spatial_order(double) const;                        \
  template void                             System<Cell>::permute(const std::vector<std::uint32_t> &);        \
  template void                             System<Cell>::permute_arrays(const std::vector<std::uint32_t> &); \
  template void                             System<Cell>::build_bond_csr();                                   \
  template void                             System<Cell>::rebuild_neighbours();                               \
  template void                             System<Cell>::rebuild_neighbours_in_team(std::exception_ptr &);   \
  template void                             System<Cell>::prepare_rebuild();                                  \
  template void                             System<Cell>::finish_rebuild();                                   \
  template void                             System<Cell>::adopt_new_pairs();                                  \
  template void                             System<Cell>::build_lists();                                      \
  template System<Cell>::NeighbourReference System<Cell>::neighbour_reference() const;                        \
  template void                             System<Cell>::set_neighbour_reference(const NeighbourReference &);
  MHBS_INSTANTIATE(WalledCell)
  MHBS_INSTANTIATE(PeriodicCell)
#undef MHBS_INSTANTIATE
} // namespace mhbs::micro::dem
