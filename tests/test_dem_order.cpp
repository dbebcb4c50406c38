// Renumbering the disks (System::permute, the Morton reordering at neighbour
// rebuilds): every per-particle, per-pair and per-bond history is carried, so a
// permuted system is the same physical state and steps to the same state as the
// unpermuted one, compared disk by disk through the original numbers; outputs
// list the disks in their original order.
#include "micro/bond_geometry.h"
#include "micro/bond_law.h"
#include "micro/dem/pair_force.h"
#include "micro/dem/rng.h"
#include "micro/dem/sample.h"
#include "micro/dem/system.h"
#include "micro/dem/vtk.h"
#include "micro/hydrate_properties.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

using namespace mhbs::micro;
using namespace mhbs::micro::dem;

namespace
{
  /// Bonds every other near pair of the list (in pair order, so by the smaller
  /// end, as bonding does), strengths × `strength_factor`; `flip`: every other
  /// bond from the larger end to the smaller (still in the order of the smaller).
  template <class Sys>
  void bond_every_other_pair(Sys &s, double strength_factor, bool flip = false)
  {
    const auto h = hydrate_properties_eq5({10e6, 1.0, 900.0});
    for (std::size_t k = 0; k < s.pairs.size(); k += 2)
      {
        const std::uint32_t a = s.pairs.i[k], b = s.pairs.j[k];
        if (s.overlap(a, b) > -1e-4)
          {
            const double   ra = s.particles.r[a], rb = s.particles.r[b];
            BondParameters p = bond_parameters(bond_geometry(ra, rb, 0.8, 0.0), h);
            p.R_tb *= strength_factor, p.R_cb *= strength_factor;
            s.add_bond(a, b, p, equivalent_radius(ra, rb), 0.0);
            if (flip && s.bonds.size() % 2 == 0) // as permute() may leave a bond (add_bond() orders its ends)
              std::swap(s.bonds.i.back(), s.bonds.j.back());
          }
      }
  }

  /// A small walled sample, half its touching pairs bonded, sheared by the
  /// platens for a while so that shear histories and bond forces are loaded
  /// (bond strengths × `strength_factor`: at 1 nearly all break in the shear).
  DemSystem loaded_sample(double strength_factor = 1.0)
  {
    DemSystem s;
    s.contact.mu = 0.5;
    SampleSpec spec;
    spec.particles = 300;
    {
      DemSystem probe;
      probe.particles.add(0, 0, 3e-3, spec.density);
      s.dt = probe.critical_time_step(0.4);
    }
    generate_sample(s, spec, 1500);
    bond_every_other_pair(s, strength_factor);
    s.dt = s.critical_time_step(0.4);
    s.refresh();
    const double v                = 5.0 * s.cell.walls.height();
    s.cell.walls.vel[wall_bottom] = 0.5 * v, s.cell.walls.vel[wall_top] = -0.5 * v;
    s.run(300);
    return s;
  }

  /// A 200-disk periodic sample in simple shear (1e-5 per step) for `steps` steps.
  PeriodicSystem sheared_periodic_sample(std::uint64_t steps)
  {
    PeriodicSystem s;
    SampleSpec     spec;
    spec.particles = 200;
    spec.aspect    = 1.0;
    {
      PeriodicSystem probe;
      probe.particles.add(0, 0, 3e-3, spec.density);
      s.dt = probe.critical_time_step(0.4);
    }
    generate_periodic_sample(s, spec, 1000);
    s.cell.L[0][1] = 1e-5 / s.dt;
    s.run(steps);
    return s;
  }

  std::vector<std::uint32_t> random_order(std::size_t n, std::uint64_t seed)
  {
    std::vector<std::uint32_t> o(n);
    for (std::size_t k = 0; k < n; ++k)
      o[k] = static_cast<std::uint32_t>(k);
    Rng rng(seed);
    for (std::size_t k = n; k > 1; --k)
      std::swap(o[k - 1], o[rng.below(k)]);
    return o;
  }

  /// Pair shear histories by the original numbers of their disks.
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> histories(const DemSystem &s)
  {
    std::map<std::pair<std::uint32_t, std::uint32_t>, double> h;
    for (std::size_t k = 0; k < s.pairs.size(); ++k)
      {
        std::uint32_t a = s.particles.original_id(s.pairs.i[k]), b = s.particles.original_id(s.pairs.j[k]);
        h[{std::min(a, b), std::max(a, b)}] = s.pairs.fs[k];
      }
    return h;
  }

  /// Largest difference of the disks' positions and of their force/torque sums,
  /// disk by disk through the original numbers, relative to the largest force.
  void compare(const DemSystem &a, const DemSystem &b, double &dx, double &df)
  {
    const auto wa = a.particles.current_index(), wb = b.particles.current_index();
    double     fmax = 0;
    dx = df = 0;
    for (std::size_t q = 0; q < wa.size(); ++q)
      {
        const auto &p = a.particles, &r = b.particles;
        const auto  i = wa[q], j = wb[q];
        dx   = std::max({dx, std::abs(p.x[i] - r.x[j]), std::abs(p.y[i] - r.y[j])});
        df   = std::max({df, std::abs(p.fx[i] - r.fx[j]), std::abs(p.fy[i] - r.fy[j])});
        fmax = std::max({fmax, std::abs(p.fx[i]), std::abs(p.fy[i])});
      }
    df /= fmax;
  }
} // namespace

TEST(DemOrder, PermuteCarriesEveryHistoryExactly)
{
  const DemSystem a = loaded_sample();
  ASSERT_GT(a.bonds.size(), 50u);
  DemSystem b = a;
  b.permute(random_order(a.particles.size(), 7));
  // The same disks, the same histories, by original number.
  const auto wb = b.particles.current_index();
  for (std::size_t q = 0; q < a.particles.size(); ++q)
    {
      const auto k = wb[q];
      EXPECT_EQ(b.particles.original_id(k), q);
      EXPECT_EQ(a.particles.x[q], b.particles.x[k]);
      EXPECT_EQ(a.particles.vy[q], b.particles.vy[k]);
      EXPECT_EQ(a.particles.omega[q], b.particles.omega[k]);
      EXPECT_EQ(a.particles.r[q], b.particles.r[k]);
    }
  const auto ha = histories(a), hb = histories(b);
  EXPECT_EQ(ha, hb);
  std::size_t loaded = 0;
  for (const auto &h : ha)
    loaded += h.second != 0;
  EXPECT_GT(loaded, 100u) << "the comparison must see shear histories";
  // Pairs stay sorted by (i, j) in the new numbering.
  for (std::size_t k = 0; k < b.pairs.size(); ++k)
    {
      EXPECT_LT(b.pairs.i[k], b.pairs.j[k]);
      if (k > 0)
        {
          EXPECT_TRUE(b.pairs.i[k - 1] < b.pairs.i[k] ||
                      (b.pairs.i[k - 1] == b.pairs.i[k] && b.pairs.j[k - 1] < b.pairs.j[k]));
        }
    }
  // Bonds: same order, same ends by original number, same state.
  ASSERT_EQ(a.bonds.size(), b.bonds.size());
  for (std::size_t k = 0; k < a.bonds.size(); ++k)
    {
      EXPECT_EQ(b.particles.original_id(b.bonds.i[k]), a.bonds.i[k]);
      EXPECT_EQ(b.particles.original_id(b.bonds.j[k]), a.bonds.j[k]);
      EXPECT_EQ(a.bonds.state[k].Fs, b.bonds.state[k].Fs);
      EXPECT_EQ(a.bonds.state[k].M, b.bonds.state[k].M);
    }
  // Outputs list the disks in their original order: the same files.
  EXPECT_EQ(particles_vtp(a), particles_vtp(b));
  EXPECT_EQ(bonds_vtp(a), bonds_vtp(b));
  // The stress of the configuration is the same up to summation order.
  const Stress sa = a.love_weber_stress(), sb = b.love_weber_stress();
  EXPECT_NEAR(sa.yy, sb.yy, 1e-12 * std::abs(sa.yy));
  EXPECT_NEAR(sa.xy, sb.xy, 1e-12 * std::abs(sa.yy));
}

TEST(DemOrder, PermutedAndReorderedSystemStepsToTheSameState)
{
  DemSystem a = loaded_sample();
  DemSystem b = a;
  b.permute(random_order(a.particles.size(), 11));
  b.reorder_interval     = 1; // and the Morton order at every rebuild from here
  const std::uint64_t r0 = b.rebuilds;
  a.run(400), b.run(400);
  ASSERT_GT(b.rebuilds, r0) << "the run must cross rebuilds (reorderings)";
  double dx, df;
  compare(a, b, dx, df);
  EXPECT_LT(dx, 1e-12) << "positions [m]";
  EXPECT_LT(df, 1e-8) << "forces relative to the largest";
  EXPECT_EQ(histories(a).size(), histories(b).size());
  EXPECT_EQ(a.bonds.intact, b.bonds.intact);
  EXPECT_EQ(a.contact_updates, b.contact_updates);
  const Stress sa = a.love_weber_stress(), sb = b.love_weber_stress();
  EXPECT_NEAR(sa.yy, sb.yy, 1e-8 * std::abs(sa.yy));
}

TEST(DemOrder, ReorderedRunIsBitwiseIndependentOfTheThreadCount)
{
  DemSystem base                   = loaded_sample();
  base.reorder_interval            = 1;
  const double v                   = 50.0 * base.cell.walls.height(); // fast enough to break bonds
  base.cell.walls.vel[wall_bottom] = 0.5 * v, base.cell.walls.vel[wall_top] = -0.5 * v;
  for (const int threads : {2, 3})
    {
      DemSystem one = base, many = base;
      many.schedule.threads            = threads,
      many.schedule.parallel_min_items = 0; // parallel_forces() even on this small sample
      one.run(300), many.run(300);
      EXPECT_EQ(one.particles.x, many.particles.x) << threads << " threads";
      EXPECT_EQ(one.particles.id, many.particles.id);
      EXPECT_EQ(one.pairs.fs, many.pairs.fs);
      EXPECT_EQ(one.particles.fx, many.particles.fx);
      EXPECT_EQ(one.particles.torque, many.particles.torque);
      EXPECT_EQ(one.bonds.breaks.size(), many.bonds.breaks.size());
      EXPECT_GT(one.bonds.breaks.size(), 0u) << "the run must break bonds";
      EXPECT_EQ(one.contact_updates, many.contact_updates);
    }
}

// The split of the disks and bonds over the threads (measured load balance,
// thread_shares) never reaches the bits: threads 2 and 3 re-partitioning at
// every step from the timings, and 2 with a fixed lopsided split, against one
// thread, with bonds intact throughout (a bond skipped or counted twice fails).
TEST(DemOrder, LoadBalancedSplitIsBitwiseIndependentOfTheShares)
{
  DemSystem base = loaded_sample(100.0);
  struct Split
  {
    int                 threads, interval;
    std::vector<double> shares;
  };
  for (const Split &split : {Split{2, 1, {}}, Split{3, 1, {}}, Split{2, 0, {0.1, 0.9}}})
    {
      DemSystem one = base, many = base;
      many.schedule.threads = split.threads, many.schedule.parallel_min_items = 0;
      many.schedule.balance_interval = split.interval, many.schedule.balance_threads = split.interval > 0;
      many.schedule.thread_shares = split.shares;
      one.run(300), many.run(300);
      if (!split.shares.empty())
        {
          EXPECT_EQ(many.schedule.thread_shares, split.shares) << "a fixed split stays";
        }
      EXPECT_EQ(one.bonds.intact, base.bonds.size()) << "the bonds must carry load throughout";
      EXPECT_EQ(one.particles.x, many.particles.x) << split.threads << " threads";
      EXPECT_EQ(one.particles.omega, many.particles.omega);
      EXPECT_EQ(one.particles.fx, many.particles.fx);
      EXPECT_EQ(one.particles.torque, many.particles.torque);
      EXPECT_EQ(one.bonds.fx, many.bonds.fx);
      EXPECT_EQ(one.cell.walls.force, many.cell.walls.force);
      EXPECT_EQ(one.contact_updates, many.contact_updates);
    }
}

// Bonds that come by their smaller end (as bonding makes them) are split over
// the threads like the pairs: a bond joining two threads' disks is evaluated
// by the owner of its larger end, and the earlier thread adds it from storage
// once marked. In a periodic cell the wrapped bonds join the first disks to
// the last, so the first thread needs the last one's at once. Every other bond
// points from its larger end to its smaller. With breaks, against one thread,
// on 2 and 3 threads.
TEST(DemOrder, BondsSplitLikeThePairsAreBitwiseIndependentOfTheThreadCount)
{
  PeriodicSystem base = sheared_periodic_sample(0);
  bond_every_other_pair(base, 10.0, true);
  base.refresh();
  const std::size_t n = base.particles.size(), nb = base.bonds.size();
  std::size_t       wrapped = 0, flipped = 0;
  const auto        row = [&](std::size_t k) { return std::min(base.bonds.i[k], base.bonds.j[k]); };
  for (std::size_t k = 0; k < nb; ++k)
    {
      const std::uint32_t a = row(k), b = std::max(base.bonds.i[k], base.bonds.j[k]);
      ASSERT_TRUE(k == 0 || row(k - 1) <= a) << "bonds by their smaller end";
      wrapped += a < n / 3 && b >= 2 * n / 3;
      flipped += base.bonds.i[k] > base.bonds.j[k];
    }
  ASSERT_GT(wrapped, 0u) << "the cell must have bonds across its periodic boundary";
  ASSERT_GT(flipped, nb / 3);
  base.cell.L[0][1] = 1e-4 / base.dt; // fast enough to break bonds
  for (const int threads : {2, 3})
    {
      PeriodicSystem one = base, many = base;
      many.schedule.threads = threads, many.schedule.parallel_min_items = 0;
      one.run(300), many.run(300);
      EXPECT_GT(one.bonds.breaks.size(), 0u) << "the run must break bonds";
      EXPECT_LT(one.bonds.breaks.size(), nb / 2) << "and keep most";
      EXPECT_EQ(one.bonds.breaks.size(), many.bonds.breaks.size()) << threads << " threads";
      EXPECT_EQ(one.particles.x, many.particles.x) << threads << " threads";
      EXPECT_EQ(one.particles.omega, many.particles.omega);
      EXPECT_EQ(one.particles.fx, many.particles.fx);
      EXPECT_EQ(one.particles.torque, many.particles.torque);
      EXPECT_EQ(one.bonds.fx, many.bonds.fx);
      EXPECT_EQ(one.bonds.tj, many.bonds.tj);
      EXPECT_EQ(one.contact_updates, many.contact_updates);
    }
}

TEST(DemOrder, PeriodicPermuteKeepsTheState)
{
  PeriodicSystem s = sheared_periodic_sample(200);
  PeriodicSystem b = s;
  b.permute(random_order(s.particles.size(), 3));
  b.reorder_interval = 1;
  s.run(300), b.run(300);
  const auto wa = s.particles.current_index(), wb = b.particles.current_index();
  double     dx = 0;
  for (std::size_t q = 0; q < wa.size(); ++q)
    {
      // Wrapped positions may differ by a lattice vector only if a disk sits on the cell edge.
      double ex = s.particles.x[wa[q]] - b.particles.x[wb[q]], ey = s.particles.y[wa[q]] - b.particles.y[wb[q]];
      s.cell.branch(ex, ey);
      dx = std::max({dx, std::abs(ex), std::abs(ey)});
    }
  EXPECT_LT(dx, 1e-12);
  const Stress sa = s.love_weber_stress(), sb = b.love_weber_stress();
  EXPECT_NEAR(sa.xy, sb.xy, 1e-8 * std::abs(sa.xx));
}

namespace
{
  /// The disks' force sums rebuilt from what the system stores — each pair's
  /// vector from pair_force_view() (the pair list keeps fn and fs only), the
  /// intact bonds' stored forces, then the boundary — in the step's order.
  template <class Sys>
  void rebuilt_forces(Sys s, std::vector<double> &Fx, std::vector<double> &Fy, std::vector<double> &T)
  {
    const std::size_t n = s.particles.size();
    Fx.assign(n, 0.0), Fy.assign(n, 0.0), T.assign(n, 0.0);
    const auto  view = mhbs::micro::dem::detail::pair_force_view(s);
    const auto &r    = s.particles.r;
    for (std::size_t k = 0; k < s.pairs.size(); ++k)
      {
        double gx, gy, lx, ly;
        if (!view(static_cast<std::int64_t>(k), gx, gy, lx, ly))
          continue;
        const auto   a = s.pairs.i[k], b = s.pairs.j[k];
        const double fs = s.pairs.fs[k];
        Fx[a] -= gx, Fy[a] -= gy, T[a] += -r[a] * fs;
        Fx[b] += gx, Fy[b] += gy, T[b] += -r[b] * fs;
      }
    const auto &B = s.bonds;
    for (std::size_t k = 0; k < B.size(); ++k)
      if (B.state[k].intact)
        {
          Fx[B.i[k]] -= B.fx[k], Fy[B.i[k]] -= B.fy[k], T[B.i[k]] += B.ti[k];
          Fx[B.j[k]] += B.fx[k], Fy[B.j[k]] += B.fy[k], T[B.j[k]] += B.tj[k];
        }
    s.cell.boundary_forces(s.particles, Fx.data(), Fy.data());
  }
} // namespace

// A pair stores fn and fs only; pair_force_view() (stress, unbalanced force,
// the parallel loop's cross pairs) recomputes its force vector. Re-adding those
// vectors in the step's order must give the disks' force sums bit for bit, for
// walls (bonded, sheared) and for the periodic cell (cached minimum images):
// any difference between the view and the pair loop's arithmetic shows here.
TEST(DemOrder, PairForceViewGivesTheStepsForcesBitwise)
{
  std::vector<double> Fx, Fy, T;
  DemSystem           w = loaded_sample();
  ASSERT_GT(w.touching_pairs(), 100u);
  rebuilt_forces(w, Fx, Fy, T);
  EXPECT_EQ(Fx, w.particles.fx);
  EXPECT_EQ(Fy, w.particles.fy);
  EXPECT_EQ(T, w.particles.torque);

  const PeriodicSystem p = sheared_periodic_sample(300); // pairs across the moving images
  ASSERT_GT(p.touching_pairs(), 100u);
  rebuilt_forces(p, Fx, Fy, T);
  EXPECT_EQ(Fx, p.particles.fx);
  EXPECT_EQ(Fy, p.particles.fy);
  EXPECT_EQ(T, p.particles.torque);
}

TEST(DemOrder, PermuteRefusesAnOrderThatIsNoPermutation)
{
  DemSystem s;
  for (int k = 0; k < 3; ++k)
    s.particles.add(0.01 * k, 0, 4e-3, 2650);
  EXPECT_THROW(s.permute({0, 1}), std::invalid_argument);
  EXPECT_THROW(s.permute({0, 1, 1}), std::invalid_argument);
  s.permute({2, 0, 1});
  EXPECT_EQ(s.particles.id, (std::vector<std::uint32_t>{2, 0, 1}));
}

// The walls' Verlet criterion measures displacements against the box's affine
// map (walled_cell.h). The disks are made kinematic and given the walls' affine
// velocity field (biaxial, 8 % in 1000 steps): the displacement against the map
// stays at round-off, and only the strain term |S − I| · reach of
// WalledCell::needs_rebuild() can trigger a rebuild. The forces must be those,
// bit for bit, of a skin so small that the list is rebuilt at every step
// (candidate pairs that do not touch add nothing; the touching ones are summed
// in the same (i, j) order): a missed contact changes them. Without the strain
// term this test fails (no rebuild, missed contacts; checked).
TEST(DemOrder, AffineRebuildCriterionMissesNoContactUnderAffineStrain)
{
  DemSystem    base   = loaded_sample();
  const double v      = 130.0 * base.cell.walls.height(); // strain rate 130 /s
  base.cell.walls.vel = {-0.25 * v, 0.25 * v, 0.5 * v, -0.5 * v};
  Particles   &p      = base.particles;
  const Walls &w      = base.cell.walls;
  for (std::size_t k = 0; k < p.size(); ++k)
    {
      p.inv_mass[k] = p.inv_inertia[k] = 0.0, p.omega[k] = 0.0;
      p.vx[k] = w.vel[wall_left] + (p.x[k] - w.pos[wall_left]) / w.width() * (w.vel[wall_right] - w.vel[wall_left]);
      p.vy[k] =
          w.vel[wall_bottom] + (p.y[k] - w.pos[wall_bottom]) / w.height() * (w.vel[wall_top] - w.vel[wall_bottom]);
    }
  DemSystem a = base, b = base;
  b.skin                 = 1e-9 * *std::min_element(b.particles.r.begin(), b.particles.r.end());
  const std::uint64_t ra = a.rebuilds, rb = b.rebuilds;
  a.run(1000), b.run(1000);
  const double strain = 1 - a.cell.walls.height() / base.cell.walls.height();
  ASSERT_GT(strain, 0.075) << "the strain must exceed skin / reach (3.5 %) twice over";
  EXPECT_GT(b.rebuilds - rb, 990u); // the reference rebuilds at (almost) every step
  EXPECT_GE(a.rebuilds - ra, 2u);   // the strain term acts …
  EXPECT_LT(a.rebuilds - ra, 10u);  // … about once per skin / reach of strain
  EXPECT_EQ(a.particles.fx, b.particles.fx);
  EXPECT_EQ(a.particles.fy, b.particles.fy);
  EXPECT_EQ(a.particles.torque, b.particles.torque);
  EXPECT_EQ(a.cell.walls.force, b.cell.walls.force);
  EXPECT_EQ(a.contact_updates, b.contact_updates);
  EXPECT_EQ(a.bonds.intact, b.bonds.intact);
}
