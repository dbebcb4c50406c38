#include "micro/bonded_sample.h"

#include "micro/input_error.h"

#include <cmath>

namespace mhbs::micro
{
  void check_resolvable_stress(double sigma, double kn, const char *parameter, const char *kn_name)
  {
    require(sigma >= min_stress_per_kn * kn && sigma <= max_stress_per_kn * kn, parameter, sigma,
            "allowed: " + to_string_exact(min_stress_per_kn) + " ... " + to_string_exact(max_stress_per_kn) + " x " +
                kn_name + " = " + to_string_exact(min_stress_per_kn * kn) + " ... " +
                to_string_exact(max_stress_per_kn * kn) +
                " Pa (mean grain overlap up to 5 % of a diameter; below, the servo cannot settle the sample)");
  }

  void check_bonded_sample_spec(const BondedSampleSpec &s, int copies, const BondedSampleNames &names)
  {
    const auto &c = s.contact;
    require(s.sample.particles >= 4 && s.sample.particles <= 5000000, names.particles, double(s.sample.particles),
            "allowed: 4 ... 5e6");
    dem::check_sample_memory(s.sample.particles, copies, names.particles);
    require(c.kn >= min_grain_stiffness && c.kn <= max_grain_stiffness, names.kn, c.kn,
            "allowed: " + to_string_exact(min_grain_stiffness) + " ... " + to_string_exact(max_grain_stiffness) +
                " N/m^2 (what the engine resolves at a bounded number of steps)");
    require(c.ks >= 0 && c.ks <= c.kn, names.ks, c.ks,
            std::string("allowed: 0 ... ") + names.kn + " = " + to_string_exact(c.kn) + " N/m^2");
    check_resolvable_stress(s.sigma_consolidation, c.kn, names.sigma_consolidation, names.kn);
    require(c.mu >= 0, "contact/mu", c.mu, "allowed: >= 0");
    require(s.damping >= 0 && s.damping < 1, "contact/damping", s.damping, "allowed: [0, 1)");
    require(s.dt_safety > 0 && s.dt_safety <= 1, "test/dt_safety", s.dt_safety, "allowed: (0, 1]");
    require(s.sample.porosity > 0.08 && s.sample.porosity < 0.5, "sample/porosity", s.sample.porosity,
            "allowed: (0.08, 0.5)");
    if (s.bonded)
      {
        require(s.S_MH > s.S_MH0 && s.S_MH < 1, "state/S_MH", s.S_MH,
                ("allowed: S_MH0 = " + to_string_exact(s.S_MH0) + " < S_MH < 1").c_str());
        checked_hydrate_properties(s.bond_state, {"bond/sigma_w", "bond/T", "state/rho"});
        require(s.bond_stiffness_factor > 0 && std::isfinite(s.bond_stiffness_factor), "bond/stiffness_factor",
                s.bond_stiffness_factor, "allowed: > 0");
      }
  }

  namespace
  {
    void generate(dem::DemSystem &sys, const dem::SampleSpec &ss, const PreparationProgress &progress)
    {
      dem::generate_sample(sys, ss, 4000, [&](double f) {
        if (progress)
          progress("generate", f);
      });
    }
    void generate(dem::PeriodicSystem &sys, const dem::SampleSpec &ss, const PreparationProgress &progress)
    {
      dem::generate_periodic_sample(sys, ss, 4000, [&](double f) {
        if (progress)
          progress("generate", f);
      });
    }
  } // namespace

  template <class Sys>
  PreparedSample prepare_bonded_sample(Sys &sys, const BondedSampleSpec &b,
                                       const std::function<void(double, const char *)> &consolidate,
                                       const PreparationProgress                       &progress)
  {
    using namespace dem;
    PreparedSample r;
    sys.contact                     = b.contact;
    sys.contact.mu                  = b.mu_generation;
    sys.damping                     = b.damping;
    sys.schedule.threads            = b.threads;
    sys.schedule.parallel_min_items = b.parallel_min_items;
    SampleSpec ss                   = b.sample;
    ss.density *= b.density_scaling;
    sys.dt = 0;
    // dt from the contact stiffness (no bonds yet) and the boundary's (walls:
    // their kn), at the final masses: one disk of the smallest size.
    {
      Sys probe;
      probe.contact = sys.contact, probe.cell = sys.cell;
      probe.particles.add(0, 0, 0.5 * ss.psd.diameters.front(), ss.density);
      sys.dt = probe.critical_time_step(b.dt_safety);
    }
    generate(sys, ss, progress);
    r.d50           = size_statistics(sys.particles.r).d50;
    const double p0 = b.sigma_consolidation;
    consolidate(p0, "settle at the bonding stress");
    // Test friction, re-equilibrated at the bonding pressure.
    sys.contact.mu = b.contact.mu;
    consolidate(p0, "consolidate at the bonding stress");
    const double A = sys.cell.area(), As = solid_area(sys.particles);
    r.e_p = (A - As) / As;
    if (b.bonded)
      {
        if (progress)
          progress("bond", 0.0);
        const BondingResult br =
            bond_sample(sys, b.t0_ratio * r.d50, b.S_MH, b.S_MH0, A, r.e_p, b.bond_state, b.bond_stiffness_factor);
        r.beta = br.beta, r.S_MH = br.S_MH;
      }
    return r;
  }

  template PreparedSample prepare_bonded_sample(dem::DemSystem &, const BondedSampleSpec &,
                                                const std::function<void(double, const char *)> &,
                                                const PreparationProgress &);
  template PreparedSample prepare_bonded_sample(dem::PeriodicSystem &, const BondedSampleSpec &,
                                                const std::function<void(double, const char *)> &,
                                                const PreparationProgress &);
} // namespace mhbs::micro
