#include "macro/rve_parameters.h"

#include "fit/state_parameters.h"
#include "micro/input_error.h"

#include <cmath>

namespace mhbs::macro
{
  using fit::read_bonded_sample;
  using fit::read_state;
  using fit::rve_sample_keys;

  const char *tangent_refresh_name(macro::TangentRefresh t)
  {
    return t == macro::TangentRefresh::committed ? "committed"
           : t == macro::TangentRefresh::secant  ? "secant"
                                                 : "initial";
  }

  const char *newton_path_name(macro::NewtonPath p)
  {
    return p == macro::NewtonPath::continue_trial ? "continue" : "rollback";
  }

  void declare_rve_parameters(ParameterSet &prm)
  {
    const micro::RveSpec           d;
    const micro::BondedSampleSpec &b = d.base;
    const macro::DemRveSettings    p;
    prm.declare_choice("rve/formation", d.formation == micro::Formation::in_situ ? "in_situ" : "laboratory",
                       "in_situ|laboratory",
                       "how the hydrate bonds formed: in_situ, the host sand consolidated to the point's in-situ "
                       "effective stress and bonded there (natural hydrate); laboratory, the paper's test sequence "
                       "(bonded at rve/sigma_consolidation and sigma_w = 4 MPa, then consolidated to the point's "
                       "stress, which breaks most bonds)");
    prm.declare_integer("rve/particles", 400, 16, 1000000, "disks of one RVE");
    prm.declare_integer("rve/seed", 1, 0, 2147483647, "random seed of the RVE generation");
    prm.declare_choice("rve/realisations", "shared", "shared|independent",
                       "shared: one prepared RVE copied to every point of one in-situ stress; independent: a "
                       "realisation per Gauss point, seeded from its global cell id and quadrature index");
    prm.declare_choice("rve/tangent", tangent_refresh_name(p.tangent), "initial|committed|secant",
                       "the probed RVE tangent Newton uses: the prepared state's (stiff, positive definite: "
                       "robust), re-probed at every committed load step (kept only while positive definite), or "
                       "the prepared one corrected at every commit to the last step's secant (damped BFGS, no probes)");
    prm.declare_choice("rve/newton_path", newton_path_name(p.path), "continue|rollback",
                       "continue: each Newton update applies the correction to the last trial RVE (cheap); "
                       "rollback: it restarts from the committed RVE and applies the whole step increment");
    prm.declare_real("rve/max_strain_increment", p.max_increment, "-", RealRange{0.0, 0.2, false, true},
                     "an update with a larger in-plane strain increment fails and cuts the load step back");
    prm.declare_real("rve/porosity", b.sample.porosity, "-", RealRange::open(0.08, 0.5), "target porosity");
    prm.declare_real("rve/kn", b.contact.kn, "N/m^2",
                     RealRange::closed(micro::min_grain_stiffness, micro::max_grain_stiffness),
                     "grain normal stiffness (the range the engine resolves in a bounded number of steps)");
    prm.declare_real("rve/ks", b.contact.ks, "N/m^2", RealRange::non_negative(),
                     "grain tangential stiffness, at most rve/kn");
    prm.declare_real("rve/mu", b.contact.mu, "-", RealRange::non_negative(), "grain friction coefficient");
    prm.declare_real("rve/damping", b.damping, "-", RealRange{0.0, 1.0, true, false}, "PFC local damping");
    prm.declare_real("rve/sigma_consolidation", b.sigma_consolidation, "Pa", RealRange::positive(),
                     "effective pressure at bonding in the laboratory formation, 1e-6 ... 0.05 x rve/kn (mean grain "
                     "overlap under 5 %)");
    prm.declare_real("rve/bond_stiffness_factor", b.bond_stiffness_factor, "-", RealRange::positive(),
                     "multiplies the Eq 2 bond stiffness Kn, Ks, Kr, not the strength (as bond/stiffness_factor of "
                     "mhbs biaxial; 1: the paper as printed)");
    prm.declare_real("rve/strain_rate", d.strain_rate, "1/s", RealRange::positive(),
                     "cell strain rate of an increment");
    // The program's default is static (as accurate as the tight reference in the
    // elastic part at 1/9 of the explicit cost, the explicit answer where bonds
    // break: bench/results/2026-12-25-static-increment.md); RveSpec keeps the
    // explicit DEM, the reference method, for code that builds an RVE directly.
    prm.declare_choice("rve/increment_solver", "static", "explicit|static",
                       "how a strain increment (and a tangent probe) is solved: explicit, loading at rve/strain_rate "
                       "and damped relaxation; static, the equilibrium of the affinely deformed packing by Newton, "
                       "handing over to explicit from the start of the increment when a bond would break");
    prm.declare_choice("rve/relax_rule",
                       d.relax_rule == micro::RelaxRule::stress_change ? "stress_change" : "unbalanced_force",
                       "stress_change|unbalanced_force",
                       "when the relaxation after an increment stops (README: the RVE, accuracy against cost)");
    prm.declare_real("rve/stress_change_tolerance", d.stress_change_tolerance, "-", RealRange::open(0.0, 1.0),
                     "stress_change rule: stress still moving per check window over the increment's change");
    prm.declare_bool("rve/pause_on_break", d.pause_on_break,
                     "a bond break suspends the loading until the RVE has relaxed");
    prm.declare_real("rve/ufr_tolerance", d.ufr_tolerance, "-", RealRange::positive(),
                     "unbalanced_force rule: the unbalanced-force ratio that ends the relaxation");
    prm.declare_real("rve/stress_accuracy", d.stress_accuracy, "-", RealRange::open(0.0, 0.1),
                     "the RVE stress noise after relaxation, as a fraction of the stress: FE2 Newton stops "
                     "when |R| <= this |F_in-situ wall traction| (or at solver/newton_tolerance)");
    prm.declare_real("rve/probe_strain", d.probe_strain, "-", RealRange::open(0.0, 0.01),
                     "size of the three tangent probes (Mandel components)");
  }

  namespace
  {
    /// DEM steps above which one increment is no longer a run but a hang.
    constexpr double max_steps_per_increment = 1e8;

    /// The smallest rve/strain_rate for which an increment of
    /// rve/max_strain_increment can take at most max_steps_per_increment steps.
    /// It uses an upper bound of the time step, dt <= safety sqrt(m_max / kn)
    /// (the largest disk on one grain contact; bonds and more contacts only
    /// shorten it), so no rate it refuses could have run in fewer steps.
    double min_strain_rate(const micro::RveSpec &r, double max_increment)
    {
      const micro::BondedSampleSpec &b      = r.base;
      const double                   d_max  = b.sample.psd.diameters.back();
      const double                   m_max  = b.sample.density * b.density_scaling * M_PI * 0.25 * d_max * d_max;
      const double                   dt_max = b.dt_safety * std::sqrt(m_max / b.contact.kn);
      return max_increment / (max_steps_per_increment * dt_max);
    }
  } // namespace

  macro::DemRveSettings read_dem_rve_settings(const ParameterSet &prm)
  {
    macro::DemRveSettings s;
    const std::string     tangent = prm.string("rve/tangent");
    s.tangent                     = tangent == "committed" ? macro::TangentRefresh::committed
                                    : tangent == "secant"  ? macro::TangentRefresh::secant
                                                           : macro::TangentRefresh::initial;
    s.path =
        prm.string("rve/newton_path") == "continue" ? macro::NewtonPath::continue_trial : macro::NewtonPath::rollback;
    s.max_increment = prm.real("rve/max_strain_increment");
    return s;
  }

  void read_rve_parameters(const ParameterSet &prm, macro::MaterialSpec &m)
  {
    micro::RveSpec          &r = m.rve;
    micro::BondedSampleSpec &b = r.base;
    const fit::MacroState    s = read_state(prm, false);
    read_bonded_sample(prm, rve_sample_keys, b);
    b.S_MH           = s.S_MH;
    r.test_state     = s.hydrate;
    b.bond_state.rho = s.hydrate.rho;
    r.formation   = prm.string("rve/formation") == "in_situ" ? micro::Formation::in_situ : micro::Formation::laboratory;
    r.strain_rate = prm.real("rve/strain_rate");
    r.increment_solver = prm.string("rve/increment_solver") == "static" ? micro::IncrementSolver::static_equilibrium
                                                                        : micro::IncrementSolver::explicit_dem;
    r.ufr_tolerance    = prm.real("rve/ufr_tolerance");
    r.relax_rule       = prm.string("rve/relax_rule") == "stress_change" ? micro::RelaxRule::stress_change
                                                                         : micro::RelaxRule::unbalanced_force;
    r.stress_change_tolerance  = prm.real("rve/stress_change_tolerance");
    r.pause_on_break           = prm.boolean("rve/pause_on_break");
    r.probe_strain             = prm.real("rve/probe_strain");
    r.stress_accuracy          = prm.real("rve/stress_accuracy");
    m.independent_realisations = prm.string("rve/realisations") == "independent";
    m.dem_rve                  = read_dem_rve_settings(prm);
    micro::PeriodicRve check(r); // names the first bad field (rve/..., or the hydrate state)
    if (const double min_rate = min_strain_rate(r, m.dem_rve.max_increment); !(r.strain_rate >= min_rate))
      throw InputError(
          "rve/strain_rate", to_string_exact(r.strain_rate),
          "an increment of rve/max_strain_increment = " + to_string_exact(m.dem_rve.max_increment) +
              " would take more than 1e8 DEM steps; allowed: rve/strain_rate >= " + to_string_exact(min_rate) + " 1/s");
  }
} // namespace mhbs::macro
