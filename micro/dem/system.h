// The bonded 2D DEM engine: disks (SoA), a Verlet pair list built by linked
// cells, grain contacts (contact_law.h) and hydrate bonds (micro/bond_law.h) in
// parallel, velocity-Verlet time stepping with PFC local non-viscous damping,
// Love–Weber stress. The boundary is the compile-time policy `Cell` (cell.h):
// DemSystem = System<WalledCell> has four axis-aligned rigid walls;
// PeriodicSystem = System<PeriodicCell> a periodic cell deforming with an
// imposed velocity gradient (velocities are fluctuations about the affine
// field, see PeriodicCell). Whatever depends on the boundary is a hook of the
// cell policy; System itself does not branch on it.
//
// Implementation by job: neighbour_list.cpp (linked cells, rebuild, shear
// history carry-over, per-particle lists), forces.cpp (pairs, bonds, gather,
// boundary), integrator.cpp (damped velocity Verlet), diagnostics.cpp (time
// step, stresses, ratios, energy), system.cpp (bonds by hand, refresh, run).
//
// Everything is plain vectors: copying a system copies the whole state
// (positions, velocities, contact and bond histories, walls or cell, clocks).
//
// Determinism: every particle adds its pairs' forces in pair order, then its
// bonds' in bond order, whatever the thread count: one thread adds straight from
// the pair and bond loops; several own contiguous particle ranges and add only
// into them (parallel_forces() in forces.cpp), so results are bitwise
// independent of the thread count. How the threads are scheduled (the knobs
// `schedule`, the partition and hand-offs) is thread_schedule.h.
#pragma once

#include "micro/bond_law.h"
#include "micro/dem/cell.h"
#include "micro/dem/contact_law.h"
#include "micro/dem/linked_cells.h"
#include "micro/dem/particles.h"
#include "micro/dem/thread_schedule.h"

#include <cstdint>
#include <exception>
#include <vector>

namespace mhbs::micro::dem
{
  /// Candidate neighbour pairs (i < j, sorted) with their contact history and the
  /// normal force of the current step. The force vector is not stored (the pair
  /// loop writes two doubles per pair instead of six): detail::pair_force_view()
  /// (pair_force.h) recomputes it, bit for bit, from fn, fs and the branch vector.
  struct Pairs
  {
    std::vector<std::uint32_t> i, j;
    std::vector<double>        fs; ///< tangential force (history; its value this step) [N/m]
    std::vector<double>        fn; ///< normal force of the step, 0 when not touching [N/m]
    std::size_t                size() const { return i.size(); }
  };

  /// One bond breakage (SPEC §5: time, position and mode of each break).
  struct BreakRecord
  {
    std::uint64_t step = 0;
    double        time = 0, x = 0, y = 0; ///< x, y: bond centre [m]
    std::uint32_t bond = 0;
    BreakMode     mode = BreakMode::none;
  };

  /// Hydrate bonds: fixed at bonding, never re-formed once broken.
  struct Bonds
  {
    std::vector<std::uint32_t>  i, j;
    std::vector<BondParameters> params;
    std::vector<BondState>      state;
    std::vector<double>         overlap; ///< overlap at the last update [m] (u0 at bonding)
    std::vector<double>         u0;      ///< overlap at bonding, negative for a gap [m]
    std::vector<double>         R_bar, t0;
    std::vector<BreakMode>      mode;        ///< how it broke (none while intact)
    std::vector<std::uint8_t>   fresh_break; ///< broke this step, not yet recorded
    std::vector<double>         fx, fy, ti, tj;
    std::vector<BreakRecord>    breaks;
    std::size_t                 intact = 0;
    std::size_t                 size() const { return i.size(); }
  };

  template <class Cell>
  class System
  {
  public:
    Particles  particles;
    Pairs      pairs;
    Bonds      bonds;
    ContactLaw contact;
    Cell       cell; ///< the boundary: walls (cell.walls) or the periodic cell

    double         damping = 0.7; ///< PFC local damping coefficient α [-]
    double         skin    = 0;   ///< Verlet skin [m]; 0: 0.1 × smallest radius
    double         dt      = 0;   ///< time step [s]
    ThreadSchedule schedule;      ///< threads and their load balance (thread_schedule.h)
    /// Every `reorder_interval`-th neighbour rebuild renumbers the disks along a
    /// Morton (Z-order) curve over the linked cells, so that disks close in space
    /// are close in memory (permute(); 0: never). The physics is the same; the
    /// sums of a disk's forces run in another pair order, so the last bits differ
    /// from an unordered run (still bitwise the same for any thread count).
    int reorder_interval = 0;

    double        time            = 0;
    std::uint64_t steps           = 0;
    std::uint64_t contact_updates = 0; ///< pair and bond law evaluations of interacting pairs
    std::uint64_t rebuilds        = 0;

    /// Advances one velocity-Verlet step (walls move with cell.walls.vel; a periodic
    /// cell deforms with cell.L, the particles drift with v' + L x).
    void step();
    /// Runs `n` steps.
    void run(std::uint64_t n);

    /// Rebuilds the Verlet list (keeping the shear history of surviving pairs)
    /// and computes the forces of the current configuration. Call after
    /// changing positions, radii or walls by hand.
    void refresh();

    /// safety × min over particles √(m_i / k_i), k_i the sum of the normal,
    /// tangential and rolling (Kr/r²) stiffnesses of its contacts, bonds and walls,
    /// at least four grain contacts. √(m/k) is the stability limit of the stiffest
    /// mode (coupled translation and rotation) for velocity Verlet.
    double critical_time_step(double safety) const;

    /// Love–Weber: σ = (1/A) [Σ_pairs f⊗l + Σ_walls f⊗(x_p − x_c)], A the wall box
    /// (periodic: the pair sum over the minimum-image branch vectors, A the cell).
    Stress love_weber_stress() const;
    /// Mean |resultant force| over particles / mean contact force.
    double unbalanced_force_ratio() const;
    /// 2 × (touching pairs + intact bonds across a gap) / particles.
    double coordination_number() const;
    /// Kinetic energy (translation + rotation) [J/m].
    double kinetic_energy() const;
    /// Touching pairs in the current configuration.
    std::size_t touching_pairs() const;

    /// The neighbour-search reference: positions, the boundary (cell inverse or
    /// wall positions) and the reach at the last rebuild. With the pair list it is
    /// all a state file needs to continue bitwise; set_neighbour_reference()
    /// rebuilds the per-particle lists.
    struct NeighbourReference
    {
      std::vector<double>      x, y;
      typename Cell::Reference boundary;
      double                   reach = 0;
    };
    NeighbourReference neighbour_reference() const;
    void               set_neighbour_reference(const NeighbourReference &ref);
    /// Each pair's minimum-image lattice vector (periodic cell), fixed from one
    /// rebuild to the next: the pair loop subtracts it instead of rounding the
    /// fractional difference every step (the same bits). Walls: empty.
    const std::int8_t *pair_images_0() const { return image0_.data(); }
    const std::int8_t *pair_images_1() const { return image1_.data(); }

    /// Renumbers the particles: new particle k is old particle order[k]. Carries
    /// every per-particle array (particles.id keeps the original numbers), the
    /// pair list with its shear histories and forces (a pair whose ends swap
    /// order keeps its history: fs is the same in the swapped frame; re-sorted by
    /// the new (i, j)), the bonds' ends (bond order, orientation and histories
    /// unchanged, so break records keep their bond numbers) and the neighbour
    /// reference. The configuration's forces are unchanged up to summation order.
    void permute(const std::vector<std::uint32_t> &order);
    /// The Morton order of the particles over linked cells of size `h` (ties in
    /// the current order), as permute() takes it.
    std::vector<std::uint32_t> spatial_order(double h) const;

    /// Adds a bond between i and j with the given parameters (u0 = current overlap).
    void add_bond(std::uint32_t i, std::uint32_t j, const BondParameters &p, double R_bar, double t0);
    /// Overlap (positive) or minus the gap between disks i and j [m].
    double overlap(std::uint32_t i, std::uint32_t j) const;

  private:
    std::vector<double> x_ref_, y_ref_; // positions at the last rebuild (the boundary's: cell.ref)
    double              reach_ = 0;     // 2 r_max + skin at the last rebuild
    // Scratch of the rebuild, kept to avoid allocations.
    detail::LinkedCells                     grid_;
    std::vector<std::uint32_t>              cell_start_, cell_items_, new_i_, new_j_;
    std::vector<std::vector<std::uint32_t>> team_i_, team_j_; // per-thread search results
    std::vector<double>                     new_fs_;
    std::vector<std::size_t>                team_offset_;     // where each thread's search results go in new_i_
    detail::TeamSchedule                    team_;            // the thread schedule's state (thread_schedule.h)
    std::vector<std::int8_t>                image0_, image1_; // see pair_images_0()

    // neighbour_list.cpp
    void rebuild_neighbours();
    /// rebuild_neighbours() by every thread of an enclosing parallel region: the
    /// candidate search split over the threads, the same list (a throw on the
    /// preparing thread is stored in `failure`, and every thread returns).
    void rebuild_neighbours_in_team(std::exception_ptr &failure);
    void prepare_rebuild();                                       // wrap, bin, sort into cells, reference positions
    void finish_rebuild();                                        // history carry-over of new_i_, new_j_, lists
    void adopt_new_pairs();                                       // new_i_, new_j_, new_fs_ become the pair list; lists
    void permute_arrays(const std::vector<std::uint32_t> &order); // permute() without the lists
    void build_lists(); // per-particle pair, bond and wall lists from the pairs and x_ref_
    void build_bond_csr();
    // forces.cpp
    /// Forces of the current configuration; `h` is the time over which the
    /// velocities give the tangential and rotational increments (dt, or 0).
    /// One thread: pair_forces(), bond_forces() add into the particles directly
    /// (plain loops, no OpenMP region); several: parallel_forces() (the same
    /// sums in the same order).
    void compute_forces(double h);
    void pair_forces(double h);
    void bond_forces(double h);
    void parallel_forces(double h);
    /// parallel_forces()'s work for the calling thread of an enclosing region;
    /// `lists_ready`: prepare_force_lists() was called for this team already.
    void force_pass(double h, std::uint64_t &touching, std::uint64_t &evals, std::uint64_t &broken, bool lists_ready);
    // force_pass()'s phases for thread t of nt: A + B (the pairs), C by rows or by shares (the bonds).
    void pair_phase(double h, int t, int nt, std::uint64_t &touching);
    void bond_phase_by_rows(double h, int t, int nt, std::uint64_t &evals, std::uint64_t &broken);
    void bond_phase_by_shares(double h, int t, std::uint64_t &evals, std::uint64_t &broken, double &busy,
                              double &start);
    void prepare_force_lists(int nt); // bond lists and thread partition, where stale
    void record_breaks();
    // integrator.cpp
    void kick(double half_dt);
    /// step() on several threads in one parallel region: kick and drift, the
    /// rebuild check on one thread (its search on all: rebuild_neighbours_in_team()),
    /// force_pass(), the boundary,
    /// the second half kick of each thread's own particles.
    void parallel_step();
  };

  using DemSystem      = System<WalledCell>;
  using PeriodicSystem = System<PeriodicCell>;
  // The members defined in the .cpp files are instantiated there for both cells
  // (their MHBS_INSTANTIATE lists); inline ones where they are used. No `extern
  // template class`: it kept the inline members from being instantiated at -O0
  // (Debug builds failed to link whenever one was added).
} // namespace mhbs::micro::dem
