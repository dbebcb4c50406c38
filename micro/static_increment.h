// A quasi-static RVE increment that is not a dynamic simulation (issue 35 §1):
// the equilibrium of the bonded periodic packing after an affine increment of
// its cell, found by Newton's method on the disks' fluctuation displacements
// and rotations instead of by damped explicit dynamics.
//
// Unknowns: per disk the fluctuation u_i (2) and the rotation φ_i, the final
// position x_i = F x_i⁰ + u_i with F the affine map of the cell (H¹ = F H⁰).
// A link (a grain contact of the pair list or an intact bond) between a and b
// with start branch vector l⁰ (its minimum image) has the final branch
// l = F l⁰ + u_b − u_a: the image shift moves with the cell, so no image
// bookkeeping is needed. Its forces are the engine's laws integrated over the
// increment:
//   normal   contact fn = kn (r_a + r_b − |l|) while positive; bond
//            Fn = Fn⁰ + Kn (u_n − u_n⁰) (Eq 1a, path independent);
//   shear    F_s = F_s⁰ − k_s Δu_s with Δu_s = ∫ v_t dt, the tangential relative
//            displacement minus the contact points' rotation r_a φ_a + r_b φ_b.
//            The explicit engine integrates it with the current normal; over one
//            increment the normal turns by O(ε), so Δu_s = Δl·t_m − r_a φ_a − r_b φ_b
//            with t_m the normal of the mid-configuration (l⁰ + l)/2 (the midpoint
//            rule, second order: an error O(ε²) relative, 1e-8 at ε = 1e-4);
//            contact: Coulomb cap |fs| ≤ μ fn (sliding: fs = ±μ fn, which is also
//            where the explicit slider ends under a monotone increment); a
//            contact that closes during the increment carries the shear of the
//            part of the path it touched, fraction ov/(ov − ov⁰) on a linear path;
//   moment   M = M⁰ + Kr (φ_b − φ_a) (bond).
// Equilibrium R(u, φ) = 0 (force and torque on every disk) is solved by a
// modified Newton method with the links' symmetric tangent (normal, shear and
// rotational stiffness plus the geometric term fn/|l| of the turning normal;
// a sliding contact's ∂fs = ±μ ∂fn, which is not symmetric, is left out), the
// active set (stick / slide / open per contact) re-evaluated at every iterate
// from the exact residual. The tangent is factorised (sparse LDLᵀ, Eigen's
// SimplicialLDLT, the disks in an AMD order) only when the iterations slow
// down (the residual falls by less than 4× per iteration) and is otherwise
// reused, also by the next increment (StaticTangent): the stiffness of an
// elastic increment changes by O(ε), so one factorisation serves many. One
// disk's translation is fixed (the periodic packing's rigid translation);
// a disk without links (a rattler) is held by a regularisation of 1e-12 of
// the mean diagonal, which changes no converged force.
//
// Hand-over: the increment is refused (the caller runs the explicit DEM from
// the start of the increment, so the answer stays the explicit one) when a
// bond's forces at the equilibrium lie outside its strength envelope (Eqs 3–4:
// the envelope is convex — its shape S = x ln(K/x)^0.59 is concave — so a
// monotone, nearly linear force path inside at both ends stays inside), when
// Newton or its active set do not settle within the iteration limit, or when
// the disks moved beyond the Verlet skin (a pair outside the list could touch).
#pragma once

#include "micro/dem/system.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <cstdint>
#include <vector>

namespace mhbs::micro
{
  /// Why a static increment handed over to the explicit DEM.
  enum class StaticFallback : std::uint8_t
  {
    none          = 0,
    bond_break    = 1, ///< a bond's forces at the equilibrium break it (Eqs 3–4)
    not_converged = 2, ///< Newton or its active set did not settle
    beyond_skin   = 3  ///< the disks moved beyond the neighbour list's skin (a contact may be missing)
  };
  const char *to_string(StaticFallback f);

  struct StaticSettings
  {
    /// Equilibrium: mean |resultant| (forces, and torques over the radius) over
    /// the mean link force, the explicit reference's unbalanced-force ratio [-].
    /// 1e-9, 100 × below bench/rve_accuracy's reference (ufr 1e-7): from 1e-7
    /// to 1e-10 the elastic path's distance to the reference stays 5e-8 (the
    /// reference's own), each decade costs about one more iteration.
    double tolerance      = 1e-9;
    int    max_iterations = 30;
  };

  /// What a static increment did.
  struct StaticOutcome
  {
    StaticFallback fallback       = StaticFallback::none;
    int            iterations     = 0;                  ///< Newton iterations (linear solves)
    int            factorizations = 0;                  ///< of the tangent
    std::uint64_t  evaluations    = 0;                  ///< link-law evaluations (the engine's contact updates)
    double         residual       = 0;                  ///< the residual ratio at the end
    std::size_t    sliding = 0, opened = 0, closed = 0; ///< contacts at the solution: sliding, opened, new
    std::size_t    broken = 0;                          ///< bonds outside their envelope (bond_break)
  };

  /// The affine map F = exp(−Δε) of a compression-positive symmetric strain
  /// increment: the limit of the explicit cell's Ḣ = L H at constant L = −Δε/T.
  Eigen::Matrix2d affine_map(const Eigen::Matrix2d &d_eps);

  /// The factorised tangent a static increment leaves for the next ones (a
  /// modified Newton across increments: the stiffness changes by O(ε) from one
  /// increment to the next, so the last factorisation preconditions the next
  /// increment's iterations until they slow down, when it is refactorised).
  /// The disks' fill-reducing order is kept with it. It is a cache, not state:
  /// a copy starts empty, and PeriodicRve empties it at commit(), rollback(),
  /// restore(), load() and after an explicit increment, so that a restart from
  /// a committed (saved) state repeats the uninterrupted run's operations
  /// and continues bitwise.
  class StaticTangent
  {
  public:
    StaticTangent() = default;
    StaticTangent(const StaticTangent &) {}
    StaticTangent &operator=(const StaticTangent &)
    {
      clear();
      return *this;
    }
    void clear()
    {
      place.clear();
      factorized = false;
    }

    /// 64-bit indices: Eigen's LDLT takes the natural order without copying
    /// the matrix only for NaturalOrdering<Eigen::Index> (and the upper part).
    using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, Eigen::Index>;
    using Ldlt   = Eigen::SimplicialLDLT<Matrix, Eigen::Upper, Eigen::NaturalOrdering<Eigen::Index>>;
    std::vector<std::uint32_t> place; ///< disk i's dofs are 3 place[i] + 0, 1, 2 (empty: none yet)
    Ldlt                       ldlt;
    bool                       factorized = false;
  };

  class StaticIncrement
  {
  public:
    /// The start state `sys`, the cell's affine map F and the tangent left by
    /// earlier increments (or an empty one); solve() only reads `sys`.
    StaticIncrement(dem::PeriodicSystem &sys, const Eigen::Matrix2d &F, StaticTangent &tangent);
    /// Newton to equilibrium; on fallback != none nothing may be applied.
    StaticOutcome solve(const StaticSettings &settings = {});
    /// Writes the equilibrium into the system: positions,
    /// rotations, zero fluctuating velocities, the cell, the contacts' shear
    /// histories and the bonds' forces, then refresh() (neighbour list, forces),
    /// so that explicit increments continue from it.
    void apply() const;

  private:
    /// A contact of the pair list or an intact bond, with its start state.
    struct Link
    {
      std::uint32_t a = 0, b = 0, index = 0; ///< disks, pair or bond index
      bool          bond = false;
      double        l0x = 0, l0y = 0; ///< start branch vector (minimum image), a to b
      double        ov0 = 0;          ///< start overlap (bond: u_n⁰)
      double        fn0 = 0, fs0 = 0, m0 = 0;
    };
    /// A link's forces and tangent at the current iterate.
    struct LinkState
    {
      double fn = 0, fs = 0, m = 0, ov = 0;
      bool   touching = false, sliding = false;
    };
    using Block = Eigen::Matrix<double, 6, 6>;
    using Local = Eigen::Matrix<double, 6, 1>;

    dem::PeriodicSystem   &sys_;
    Eigen::Matrix2d        F_;
    std::vector<Link>      links_;
    std::vector<LinkState> state_;
    Eigen::VectorXd        q_; ///< 3 per disk: u_x, u_y, φ
    double                 force_scale_ = 0;
    std::uint64_t          evaluations_ = 0;

    /// The stiffness −∂R/∂q of this increment's links in the tangent's disk
    /// order (every link's 6 × 6 block and the diagonal), built when first
    /// needed; slots_ are the positions of each link's 36 entries in K_'s values.
    StaticTangent        &tangent_;
    StaticTangent::Matrix K_;
    std::vector<int>      slots_;

    /// The fill-reducing disk order (AMD on the disk graph) into tangent_.place.
    void order_disks();
    void build_pattern();
    /// K_ at the current iterate, factorised into tangent_ (false: breakdown).
    bool refactorize(Eigen::VectorXd &R);
    /// Evaluates every link at q_ into state_ and the residual (net force and
    /// torque per disk); with `assemble`, the stiffness into K_.
    void evaluate(Eigen::VectorXd &R, bool assemble);
    /// One link's generalised forces (−g, τa, g, τb) and, with `J`, their
    /// derivative by (u_a, φ_a, u_b, φ_b).
    Local  link_forces(const Link &k, LinkState &s, Block *J) const;
    double residual_ratio(const Eigen::VectorXd &R) const;
    void   count_active_set(StaticOutcome &o) const;
    /// The engine's rebuild criterion at the solution: every pair that may touch
    /// is in the pair list (the links) while 2 max|x − M x_ref| + |M − I| reach
    /// stays below the skin (M = H H_ref⁻¹, x_ref the last rebuild's positions).
    bool within_skin() const;
    /// Intact bonds whose forces × scale at the current iterate break them (Eqs 3–4).
    std::size_t broken_bonds(double scale) const;
  };
} // namespace mhbs::micro
