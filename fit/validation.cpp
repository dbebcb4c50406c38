#include "fit/validation.h"

#include "micro/biaxial_series.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace mhbs::fit
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    /// A walled curve point in the RVE's measures: logarithmic strains from the
    /// engineering ones (H/H0 = 1 − ε_a, A/A0 = 1 + ε_v, W/W0 = (A/A0)/(H/H0)).
    PathPoint path_point(const micro::CurvePoint &c)
    {
      PathPoint    p;
      const double h = 1 - c.eps_a, a = 1 + c.eps_v;
      p.eps_a = -std::log(h), p.eps_lat = -std::log(a / h), p.eps_v = std::log(a);
      p.sigma1 = c.syy, p.sigma3 = c.sxx, p.intact_fraction = c.intact_fraction;
      return p;
    }

    void run_walled(const ValidationSpec &spec, ValidationRun &run)
    {
      micro::BiaxialSpec b = spec.biaxial;
      b.sample.particles = run.particles, b.sample.seed = std::uint64_t(run.seed);
      b.snapshot_strains.clear();
      const micro::BiaxialSeries series = micro::run_biaxial_series(b, spec.state, {spec.state.sigma_w}, {spec.sigma3});
      const micro::BiaxialResult &r     = series.runs.front().result;
      for (const micro::CurvePoint &c : r.curve)
        run.curve.push_back(path_point(c));
      measure_curve(run, spec.sigma3);
      run.values[Measure::E50] = r.E50; // step level
      run.contact_updates = series.contact_updates, run.wall_time_s = series.wall_time_s;
    }

    void run_periodic(const ValidationSpec &spec, ValidationRun &run)
    {
      const auto         t0 = std::chrono::steady_clock::now();
      micro::PeriodicRve rve(validation_rve_spec(spec, run.particles, run.seed));
      rve.prepare();
      CalibrationPath path;
      // The whole path to max_strain: a drop after the peak never ends it.
      const PathSettings set{spec.biaxial.max_strain, spec.increment, 1.0, 1.0, spec.biaxial.secant_strain};
      follow_biaxial_path(rve, spec.sigma3, set, path);
      run.curve = path.curve;
      measure_curve(run, spec.sigma3);
      run.contact_updates = rve.system().contact_updates;
      run.wall_time_s     = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    const char *kind_name(bool periodic) { return periodic ? "rve" : "walled"; }

    const std::array<const char *, measure_count> &measure_units()
    {
      static const std::array<const char *, measure_count> units{"Pa", "-", "Pa", "deg", "Pa", "-"};
      return units;
    }

    std::string number(double x)
    {
      std::ostringstream o;
      o.precision(10);
      o << x;
      return o.str();
    }

    std::string verdict(const Agreement &a) { return !a.defined ? "n/a" : a.agrees ? "yes" : "no"; }
  } // namespace

  const std::array<const char *, measure_count> &measure_names()
  {
    static const std::array<const char *, measure_count> names{
        "peak_t", "axial_strain_at_peak", "E50", "dilatancy_angle", "residual_t", "intact_bond_fraction_at_peak"};
    return names;
  }

  std::vector<ValidationRun> plan_validation(std::size_t walled_particles, const std::vector<std::size_t> &sizes,
                                             const std::vector<long> &seeds)
  {
    std::vector<ValidationRun> plan;
    const auto                 add = [&](bool periodic, std::size_t n) {
      for (long seed : seeds)
        {
          ValidationRun r;
          r.periodic = periodic, r.particles = n, r.seed = seed;
          r.name = periodic ? "rve_" + std::to_string(n) + "_seed_" + std::to_string(seed)
                                            : "walled_seed_" + std::to_string(seed);
          plan.push_back(r);
        }
    };
    add(false, walled_particles);
    for (std::size_t n : sizes)
      add(true, n);
    return plan;
  }

  micro::RveSpec validation_rve_spec(const ValidationSpec &spec, std::size_t particles, long seed)
  {
    micro::RveSpec r;
    r.formation             = micro::Formation::laboratory; // the walled test's own procedure, the paper's
    r.base                  = spec.biaxial; // the shared bonded sample: grains, contact, damping, bonding
    r.base.sample.particles = particles, r.base.sample.seed = std::uint64_t(seed), r.base.sample.aspect = 1;
    r.test_state     = spec.state;
    r.sigma          = spec.sigma3;
    r.strain_rate    = spec.biaxial.strain_rate;
    r.pause_on_break = spec.biaxial.pause_on_break;
    return r;
  }

  ValidationRun run_validation(const ValidationSpec &spec, const ValidationRun &planned)
  {
    ValidationRun run = planned;
    run.curve.clear();
    if (run.periodic)
      run_periodic(spec, run);
    else
      run_walled(spec, run);
    run.done = true;
    return run;
  }

  void measure_curve(ValidationRun &run, double sigma3)
  {
    const PathSummary p                       = summarise_path(run.curve);
    run.values[Measure::peak_t]               = p.peak_t;
    run.values[Measure::axial_strain_at_peak] = p.strain_at_peak;
    run.values[Measure::E50]                  = p.E50;
    run.values[Measure::dilatancy_angle]      = p.psi_deg;
    run.values[Measure::intact_at_peak]       = p.intact_at_peak;
    const double e_end                        = run.curve.empty() ? 0.0 : run.curve.back().eps_a;
    double       sum = 0, n = 0;
    run.sigma3_mean = run.sigma3_max_deviation = 0;
    for (const PathPoint &c : run.curve)
      {
        if (c.eps_a >= 0.9 * e_end)
          sum += c.t(), ++n;
        run.sigma3_mean += c.sigma3 / double(run.curve.size());
        run.sigma3_max_deviation = std::max(run.sigma3_max_deviation, std::abs(c.sigma3 / sigma3 - 1));
      }
    run.values[Measure::residual_t] = n > 0 ? sum / n : nan;
  }

  Estimate estimate(const std::vector<double> &x)
  {
    Estimate e;
    e.scatter        = scatter(x);
    e.standard_error = e.scatter.n >= 2 ? e.scatter.sd / std::sqrt(double(e.scatter.n)) : nan;
    return e;
  }

  Agreement agreement(const Estimate &rve, const Estimate &walled)
  {
    Agreement a;
    a.difference     = rve.scatter.mean - walled.scatter.mean;
    a.standard_error = std::hypot(rve.standard_error, walled.standard_error);
    a.defined        = std::isfinite(a.difference) && std::isfinite(a.standard_error);
    a.agrees         = a.defined && std::abs(a.difference) <= 2 * a.standard_error;
    return a;
  }

  std::vector<ValidationGroup> validation_groups(const std::vector<ValidationRun> &runs)
  {
    std::vector<ValidationGroup> groups;
    using Values = std::array<std::vector<double>, measure_count>;
    std::vector<Values> values;
    for (const ValidationRun &r : runs)
      {
        if (!r.done)
          continue;
        auto it = std::find_if(groups.begin(), groups.end(),
                               [&](const auto &g) { return g.periodic == r.periodic && g.particles == r.particles; });
        if (it == groups.end())
          {
            ValidationGroup g;
            g.periodic = r.periodic, g.particles = r.particles;
            // The walled group first: every RVE group is compared with it.
            it = r.periodic ? groups.insert(groups.end(), g) : groups.insert(groups.begin(), g);
            values.insert(values.begin() + (it - groups.begin()), Values{});
          }
        const std::size_t k = std::size_t(it - groups.begin());
        ++it->n;
        it->contact_updates_mean += double(r.contact_updates), it->wall_time_mean_s += r.wall_time_s;
        for (int m = 0; m < measure_count; ++m)
          values[k][m].push_back(r.values[m]);
      }
    for (std::size_t k = 0; k < groups.size(); ++k)
      {
        ValidationGroup &g = groups[k];
        g.contact_updates_mean /= double(g.n), g.wall_time_mean_s /= double(g.n);
        for (int m = 0; m < measure_count; ++m)
          g.measures[m] = estimate(values[k][m]);
      }
    if (!groups.empty() && !groups.front().periodic)
      for (ValidationGroup &g : groups)
        for (int m = 0; g.periodic && m < measure_count; ++m)
          g.against_walled[m] = agreement(g.measures[m], groups.front().measures[m]);
    return groups;
  }

  std::string validation_csv(const std::vector<ValidationGroup> &groups)
  {
    std::ostringstream csv;
    csv << "# mhbs validate: per sample kind and size, each measure over the seeds: mean, sample standard "
           "deviation, standard error sd/sqrt(n); RVE rows: difference to the walled test, its standard error "
           "sqrt(se_rve^2 + se_walled^2), agrees = |difference| <= 2 standard errors\n"
        << "sample,particles [-],seeds [-],quantity,unit,mean,sd,standard_error,difference,"
           "difference_standard_error,agrees\n";
    for (const ValidationGroup &g : groups)
      for (int m = 0; m < measure_count; ++m)
        {
          const Estimate  &e = g.measures[m];
          const Agreement &a = g.against_walled[m];
          csv << kind_name(g.periodic) << ',' << g.particles << ',' << g.n << ',' << measure_names()[m] << ','
              << measure_units()[m] << ',' << number(e.scatter.mean) << ',' << number(e.scatter.sd) << ','
              << number(e.standard_error) << ',' << number(g.periodic ? a.difference : nan) << ','
              << number(g.periodic ? a.standard_error : nan) << ',' << (g.periodic ? verdict(a) : "n/a") << '\n';
        }
    return csv.str();
  }

  std::string runs_csv(const std::vector<ValidationRun> &runs)
  {
    std::ostringstream csv;
    csv << "# mhbs validate: one row per run; sigma3_mean, sigma3_max_deviation: the lateral stress over the "
           "curve (walls or cell servo) and max |sigma3/sigma3' - 1|; cost with the preparation\n"
        << "sample,particles [-],seed [-]";
    for (int m = 0; m < measure_count; ++m)
      csv << ',' << measure_names()[m] << " [" << measure_units()[m] << ']';
    csv << ",sigma3_mean [Pa],sigma3_max_deviation [-],contact_updates [-],wall_time [s]\n";
    for (const ValidationRun &r : runs)
      if (r.done)
        {
          csv << kind_name(r.periodic) << ',' << r.particles << ',' << r.seed;
          for (double v : r.values)
            csv << ',' << number(v);
          csv << ',' << number(r.sigma3_mean) << ',' << number(r.sigma3_max_deviation) << ',' << r.contact_updates
              << ',' << number(r.wall_time_s) << '\n';
        }
    return csv.str();
  }

  std::string curves_csv(const std::vector<ValidationRun> &runs)
  {
    std::ostringstream csv;
    csv << "# mhbs validate: every curve point of every run; logarithmic strains since the start of the shear "
           "(compression positive, volumetric strain dilation positive), stresses compression positive\n"
        << "sample,particles [-],seed [-],axial_strain [-],lateral_strain [-],volumetric_strain [-],sigma1 [Pa],"
           "sigma3 [Pa],s [Pa],t [Pa],intact_bond_fraction [-]\n";
    for (const ValidationRun &r : runs)
      for (const PathPoint &c : r.curve)
        csv << kind_name(r.periodic) << ',' << r.particles << ',' << r.seed << ',' << number(c.eps_a) << ','
            << number(c.eps_lat) << ',' << number(c.eps_v) << ',' << number(c.sigma1) << ',' << number(c.sigma3) << ','
            << number(c.s()) << ',' << number(c.t()) << ',' << number(c.intact_fraction) << '\n';
    return csv.str();
  }
} // namespace mhbs::fit
