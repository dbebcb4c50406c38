// `mhbs biaxial`: parameters, progress on stderr, curve.csv / breaks.csv / VTP
// snapshots / summary.json. The tests are micro/biaxial_series.
#include "apps/command_biaxial.h"

#include "fit/state_parameters.h"
#include "micro/biaxial_series.h"
#include "micro/dem/vtk.h"
#include "micro/input_error.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace mhbs::app
{
  namespace
  {
    std::string mpa(double pa)
    {
      std::ostringstream o;
      o << pa / 1e6 << "MPa";
      return o.str();
    }

    /// Throttled one-line progress on stderr: stage, strain, % done, ETA.
    class Progress
    {
    public:
      void label(std::string l) { label_ = std::move(l); }
      void operator()(const std::string &stage, double fraction, double strain)
      {
        const auto now = std::chrono::steady_clock::now();
        if (stage != stage_)
          stage_ = stage, stage_start_ = now;
        const double since_print = std::chrono::duration<double>(now - last_).count();
        if (since_print < 1.0 && fraction < 1.0)
          return;
        last_              = now;
        const double spent = std::chrono::duration<double>(now - stage_start_).count();
        char         buf[256];
        if (stage == "shear")
          std::snprintf(buf, sizeof buf, "mhbs biaxial: %s shear: axial strain %.2f %%, %3.0f %% done, ETA %.0f s",
                        label_.c_str(), 100 * strain, 100 * fraction,
                        fraction > 0 ? spent * (1 - fraction) / fraction : 0.0);
        else if (stage == "generate") // the radius expansion: minutes for large samples
          std::snprintf(buf, sizeof buf, "mhbs biaxial: %s generate: %3.0f %% done, ETA %.0f s", label_.c_str(),
                        100 * fraction, fraction > 0 ? spent * (1 - fraction) / fraction : 0.0);
        else
          std::snprintf(buf, sizeof buf, "mhbs biaxial: %s %s (%.0f s)", label_.c_str(), stage.c_str(), spent);
        std::cerr << buf << std::endl;
      }

    private:
      std::string                           label_, stage_;
      std::chrono::steady_clock::time_point stage_start_{}, last_{};
    };


    nlohmann::json run_json(const micro::BiaxialSeriesRun &run, bool bonded)
    {
      const micro::BiaxialResult &r      = run.result;
      const std::size_t           breaks = r.breaks_by_mode[1] + r.breaks_by_mode[2] + r.breaks_by_mode[3];
      nlohmann::json              j      = {{"sigma_w", r.test_state.sigma_w},
                                            {"sigma3", r.sigma3},
                                            {"beta", r.beta},
                                            {"S_MH", r.S_MH},
                                            {"e_p", r.e_p},
                                            {"peak_t", r.peak_t},
                                            {"axial_strain_at_peak", r.axial_strain_at_peak},
                                            {"peak_s", run.peak_s},
                                            {"E50", r.E50},
                                            {"E50_curve", r.E50_curve},
                                            {"E_secant", r.E_secant},
                                            {"E_tangent", r.E_tangent},
                                            {"E_tangent_spread", r.E_tangent_spread},
                                            {"peak_t_step", r.peak_t_step},
                                            {"axial_strain_at_peak_step", r.axial_strain_at_peak_step},
                                            {"step_record_max", r.step_record_max},
                                            {"consolidation_broken_fraction", r.consolidation_broken_fraction},
                                            {"kinetic_energy_fraction_peak", r.kinetic_energy_fraction_peak},
                                            {"hold_t_drop", r.hold_t_drop},
                                            {"hold_broken_fraction", r.hold_broken_fraction},
                                            {"loading_steps", r.loading_steps},
                                            {"relax_steps", r.relax_steps},
                                            {"pauses", r.pauses},
                                            {"unrelaxed_pauses", r.unrelaxed_pauses},
                                            {"mean_strain_rate", r.mean_strain_rate},
                                            {"residual_t", r.residual_t},
                                            {"max_dilation", r.max_dilation},
                                            {"max_dilation_rate", r.max_dilation_rate},
                                            {"bonds_formed", r.bonds_formed},
                                            {"bonds_intact_end", r.bonds_intact_end},
                                            {"intact_bond_fraction_end", r.intact_bond_fraction_end},
                                            {"breaks",
                                             {{"total", breaks},
                                              {"tension", r.breaks_by_mode[1]},
                                              {"compression", r.breaks_by_mode[2]},
                                              {"shear", r.breaks_by_mode[3]}}},
                                            {"particles", r.particles},
                                            {"steps", r.steps},
                                            {"contact_updates", r.contact_updates},
                                            {"shear_rebuilds", r.shear_rebuilds},
                                            {"wall_time_s", r.wall_time_s},
                                            {"contact_updates_per_s", r.wall_time_s > 0 ? r.contact_updates / r.wall_time_s : 0.0},
                                            {"dt", r.dt},
                                            {"inertial_number", r.inertial_number},
                                            {"unbalanced_force_ratio_mean", r.ufr_mean},
                                            {"unbalanced_force_ratio_max", r.ufr_max},
                                            {"sigma3_max_deviation", r.sigma3_max_deviation}};
      if (run.peak_s > 0)
        j["phi_secant"] = run.phi_secant;
      if (!bonded)
        j["sigma_w"] = nullptr;
      return j;
    }

    /// The σw and σ3' of the tests, every one checked before the (long) preparation.
    std::pair<std::vector<double>, std::vector<double>> test_states(const ParameterSet &prm, bool bonded,
                                                                    const micro::HydrateState &state)
    {
      std::vector<double> sigma_ws = prm.real_list("test/sigma_w_values", RealRange::positive());
      // A value the user gave must not be ignored without a word: the lists win over
      // the single values only when those were left at their defaults.
      for (const auto &[single, list] :
           {std::pair{"state/sigma_w", "test/sigma_w_values"}, std::pair{"state/sigma3", "test/sigma3_values"}})
        if (prm.given(single) && !prm.string(list).empty())
          throw InputError(single, prm.string(single),
                           std::string("would be ignored: ") + list + " = '" + prm.string(list) +
                               "' is set; allowed: one of them (" + list + "= to use " + single + ")");
      const std::string sigma_w_name = sigma_ws.empty() ? "state/sigma_w" : "test/sigma_w_values";
      if (sigma_ws.empty())
        sigma_ws.push_back(state.sigma_w);
      std::vector<double> sigma3s = prm.real_list("test/sigma3_values", RealRange::positive());
      if (sigma3s.empty())
        sigma3s.push_back(prm.real("state/sigma3"));
      if (bonded)
        for (double sw : sigma_ws)
          micro::checked_hydrate_properties({sw, state.T, state.rho}, {sigma_w_name, "state/T", "state/rho"});
      for (double s3 : sigma3s)
        if (!(s3 > 0))
          throw InputError("state/sigma3", to_string_exact(s3), "allowed: > 0 for a biaxial test");
      return {sigma_ws, sigma3s};
    }

    /// The stderr note of a run whose initial tangent is not one.
    void note_tangent_spread(const micro::BiaxialSeriesRun &run, bool bonded)
    {
      // A tangent whose window halves differ this much is not the initial
      // elastic slope (measured: 0–10 % at the default rate, 35 % to > 100 %
      // inside the platen start-up transient at 1/s): say so.
      if (!(run.result.E_tangent_spread > 0.2))
        return;
      std::cerr << "mhbs biaxial: note: " << (bonded ? "sigma_w=" + mpa(run.sigma_w) + " " : std::string())
                << "sigma3'=" << mpa(run.sigma3) << ": E_tangent differs by "
                << std::lround(100 * run.result.E_tangent_spread)
                << " % between the halves of test/tangent_from ... test/tangent_to, so q is not linear there "
                   "(the platen start-up transient of a fast or soft run); lower test/strain_rate or move the "
                   "window later\n";
    }

    /// The VTP snapshots of a run: particles_<tag>_e<strain>.vtp and bonds_...
    void write_snapshot(OutputDirectory &output, bool bonded, double sw, double s3, double e,
                        const micro::dem::DemSystem &sys)
    {
      const std::string tag = (bonded ? "sw" + mpa(sw) + "_" : std::string()) + "s3" + mpa(s3);
      char              name[64];
      std::snprintf(name, sizeof name, "_e%.3f.vtp", e);
      write_file_atomically(output.file("particles_" + tag + name), micro::dem::particles_vtp(sys));
      if (sys.bonds.size())
        write_file_atomically(output.file("bonds_" + tag + name), micro::dem::bonds_vtp(sys));
    }

    std::string curve_csv(const micro::BiaxialSeries &series)
    {
      std::ostringstream curve;
      curve << "# mhbs biaxial: strain compression positive, volumetric strain dilation positive, stress "
               "compression positive; s = (sigma_y + sigma_x)/2, t = (sigma_y - sigma_x)/2; wall stresses "
               "and Love-Weber (lw)\n"
            << "sigma_w [Pa],sigma3 [Pa],axial_strain [-],volumetric_strain [-],sigma_x [Pa],sigma_y [Pa],"
               "s [Pa],t [Pa],sigma_x_lw [Pa],sigma_y_lw [Pa],intact_bond_fraction [-],"
               "coordination_number [-],unbalanced_force_ratio [-]\n";
      curve.precision(9);
      for (const auto &run : series.runs)
        for (const auto &c : run.result.curve)
          curve << run.sigma_w << ',' << run.sigma3 << ',' << c.eps_a << ',' << c.eps_v << ',' << c.sxx << ',' << c.syy
                << ',' << c.s << ',' << c.t << ',' << c.sxx_lw << ',' << c.syy_lw << ',' << c.intact_fraction << ','
                << c.coordination << ',' << c.ufr << '\n';
      return curve.str();
    }

    std::string breaks_csv(const micro::BiaxialSeries &series)
    {
      std::ostringstream breaks;
      breaks << "# bond breaks during consolidation to sigma3' and shear; time [s], x y [m] of the bond centre\n"
             << "sigma_w [Pa],sigma3 [Pa],step [-],time [s],x [m],y [m],mode\n";
      breaks.precision(9);
      for (const auto &run : series.runs)
        for (const auto &b : run.result.breaks)
          breaks << run.sigma_w << ',' << run.sigma3 << ',' << b.step << ',' << b.time << ',' << b.x << ',' << b.y
                 << ',' << micro::to_string(b.mode) << '\n';
      return breaks.str();
    }

    /// summary.json: the first run's fields, every run, the sample, the peak lines.
    nlohmann::json series_summary(const micro::BiaxialSeries &series, bool bonded)
    {
      nlohmann::json runs = nlohmann::json::array();
      for (const auto &run : series.runs)
        runs.push_back(run_json(run, bonded));
      nlohmann::json summary           = runs[0];
      summary["runs"]                  = runs;
      summary["steps"]                 = series.steps;
      summary["contact_updates"]       = series.contact_updates;
      summary["wall_time_s"]           = series.wall_time_s;
      summary["contact_updates_per_s"] = series.wall_time_s > 0 ? series.contact_updates / series.wall_time_s : 0.0;
      summary["sample"]                = {{"d10", series.psd.d10}, {"d50", series.psd.d50}, {"d60", series.psd.d60},
                                          {"Cu", series.psd.Cu},   {"width", series.width}, {"height", series.height},
                                          {"e_p", series.e_p}};
      summary["bonded"]                = bonded;
      if (!series.lines.empty())
        {
          nlohmann::json fits = nlohmann::json::array();
          for (const auto &l : series.lines)
            fits.push_back({{"sigma_w", bonded ? nlohmann::json(l.sigma_w) : nlohmann::json(nullptr)},
                            {"phi", l.line.phi_deg},
                            {"c", l.line.c},
                            {"phi_secant", l.phi_secant}});
          summary["peak_fits"]  = fits;
          summary["phi"]        = fits[0]["phi"];
          summary["c"]          = fits[0]["c"];
          summary["phi_secant"] = fits[0]["phi_secant"];
        }
      summary["units"] = {{"stress", "Pa"},
                          {"E50", "Pa"},
                          {"strain", "- (compression positive)"},
                          {"max_dilation", "- (dilation positive)"},
                          {"phi", "deg"},
                          {"dt", "s"}};
      return summary;
    }

    /// scripts/plot.py on curve.csv (output/plot).
    void plot_curve(const RunContext &ctx)
    {
      const std::string script = std::string(MHBS_SOURCE_DIR) + "/scripts/plot.py";
      const std::string cmd    = "python3 '" + script + "' '" + ctx.output->file("curve.csv") + "' >&2";
      if (std::filesystem::exists(script) && std::system(cmd.c_str()) != 0)
        std::cerr << "mhbs biaxial: plotting skipped (scripts/plot.py failed)\n";
    }
    /// test/ and output/: the loading, its relaxation, the numerics, the runs.
    void declare_test_parameters(ParameterSet &prm, const micro::BiaxialSpec &d)
    {
      prm.declare_real("test/sigma_consolidation", d.sigma_consolidation, "Pa", RealRange::positive(),
                       "isotropic effective pressure of bonding, 1e-6 ... 0.05 x contact/kn");
      prm.declare_real("test/strain_rate", d.strain_rate, "1/s", RealRange::positive(),
                       "axial strain rate of the platens (the default with test/pause_on_break is rate-converged "
                       "within ~2 %: README, rate convergence; 1 with pause_on_break=false is 4-23 % too strong)");
      prm.declare_real("test/max_strain", d.max_strain, "-", RealRange::open(0, 0.5), "final axial strain");
      prm.declare_integer("test/curve_points", d.curve_points, 10, 100000, "points of curve.csv per run");
      prm.declare_real("test/secant_strain", d.secant_strain, "-", RealRange::open(0, 0.5),
                       "axial strain of the secant modulus E_secant (step level)");
      prm.declare_real("test/tangent_from", d.tangent_from, "-", RealRange{0.0, 0.5, true, false},
                       "initial tangent E_tangent: least-squares slope of sigma_y - sigma_x from this axial strain "
                       "(after the platen start-up transient) ...");
      prm.declare_real("test/tangent_to", d.tangent_to, "-", RealRange::open(0, 0.5), "... to this one");
      prm.declare_integer("test/hold_steps", static_cast<long>(d.hold_steps), 0, 100000000,
                          "rate indicator: steps of a hold at the peak with the platens stopped, on a copy of the "
                          "state (0: none); hold_t_drop is the relative drop of t");
      prm.declare_bool("test/pause_on_break", d.pause_on_break,
                       "a bond break during the shear stops the platens until the sample has relaxed "
                       "(test/relax_ufr_tolerance): break cascades run at fixed strain (README: rate convergence)");
      prm.declare_real("test/relax_increment", d.relax_increment, "-", RealRange{0.0, 0.5, true, false},
                       "pause as after a break after every such axial strain increment (0: never)");
      prm.declare_real("test/relax_ufr_tolerance", d.relax_ufr_tolerance, "-", RealRange::positive(),
                       "a pause ends when the unbalanced-force ratio is below this");
      prm.declare_integer("test/relax_check_steps", static_cast<long>(d.relax_check_steps), 1, 100000000,
                          "steps between two checks of the unbalanced-force ratio in a pause");
      prm.declare_integer("test/max_relax_steps", static_cast<long>(d.max_relax_steps), 1, 100000000,
                          "step limit of one pause (counted in unrelaxed_pauses when reached)");
      prm.declare_real("test/adaptive_ufr", d.adaptive_ufr, "-", RealRange::non_negative(),
                       "adaptive rate: the platen rate is halved when the unbalanced-force ratio (checked every "
                       "test/relax_check_steps) exceeds this and raised by 1/4 below half of it, between "
                       "test/min_strain_rate and test/strain_rate (0: constant test/strain_rate)");
      prm.declare_real("test/min_strain_rate", d.min_strain_rate, "1/s", RealRange::positive(),
                       "lowest rate of the adaptive rate");
      prm.declare_real("test/servo_gain", d.servo_gain, "-", RealRange{0.0, 2.0, false, true},
                       "wall stress error removed per step, relative to the wall-contact stiffness");
      prm.declare_real("test/dt_safety", d.dt_safety, "-", RealRange{0.0, 1.0, false, true},
                       "time step = dt_safety x min sqrt(m/k)");
      prm.declare_real("test/stress_tolerance", d.stress_tolerance, "-", RealRange::positive(),
                       "equilibrium of a consolidation stage: |sigma/target - 1|");
      prm.declare_real("test/ufr_tolerance", d.ufr_tolerance, "-", RealRange::positive(),
                       "equilibrium of a consolidation stage: unbalanced-force ratio");
      prm.declare_integer("test/max_equilibrium_steps", static_cast<long>(d.max_equilibrium_steps), 1, 100000000,
                          "step limit of a consolidation stage");
      prm.declare_integer("test/threads", 1, 1, 256, "OpenMP threads (results do not depend on it)");
      prm.declare_string("test/sigma_w_values", "",
                         "list of backpressures [Pa] run on the same bonded sample (empty: state/sigma_w)");
      prm.declare_string("test/sigma3_values", "",
                         "list of sigma3' [Pa] (empty: state/sigma3); >= 2 values give phi and c from peak t-s");
      prm.declare_string("output/snapshot_strains", "0, 0.02, 0.15",
                         "axial strains of the VTP snapshots of particles and bonds (empty: none)");
      prm.declare_bool("output/plot", false, "run scripts/plot.py on curve.csv (needs python3-matplotlib)");
    }
  } // namespace

  micro::BiaxialSpec read_biaxial_spec(const ParameterSet &prm, const micro::HydrateState &state)
  {
    micro::BiaxialSpec spec;
    fit::read_bonded_sample(prm, fit::biaxial_sample_keys, spec);
    spec.sample.aspect         = prm.real("sample/aspect");
    spec.sample.density        = prm.real("sample/density");
    spec.mu_generation         = prm.real("sample/mu_generation");
    spec.density_scaling       = prm.real("sample/density_scaling");
    spec.wall_kn               = prm.real("contact/wall_kn");
    spec.bonded                = prm.boolean("bond/enabled");
    spec.bond_state            = {prm.real("bond/sigma_w"), prm.real("bond/T"), state.rho};
    spec.S_MH                  = prm.real("state/S_MH");
    spec.S_MH0                 = prm.real("bond/S_MH0");
    spec.t0_ratio              = prm.real("bond/t0_ratio");
    spec.strain_rate           = prm.real("test/strain_rate");
    spec.max_strain            = prm.real("test/max_strain");
    spec.curve_points          = static_cast<int>(prm.integer("test/curve_points"));
    spec.secant_strain         = prm.real("test/secant_strain");
    spec.tangent_from          = prm.real("test/tangent_from");
    spec.tangent_to            = prm.real("test/tangent_to");
    spec.hold_steps            = static_cast<std::uint64_t>(prm.integer("test/hold_steps"));
    spec.pause_on_break        = prm.boolean("test/pause_on_break");
    spec.relax_increment       = prm.real("test/relax_increment");
    spec.relax_ufr_tolerance   = prm.real("test/relax_ufr_tolerance");
    spec.relax_check_steps     = static_cast<std::uint64_t>(prm.integer("test/relax_check_steps"));
    spec.max_relax_steps       = static_cast<std::uint64_t>(prm.integer("test/max_relax_steps"));
    spec.adaptive_ufr          = prm.real("test/adaptive_ufr");
    spec.min_strain_rate       = prm.real("test/min_strain_rate");
    spec.servo_gain            = prm.real("test/servo_gain");
    spec.dt_safety             = prm.real("test/dt_safety");
    spec.stress_tolerance      = prm.real("test/stress_tolerance");
    spec.ufr_tolerance         = prm.real("test/ufr_tolerance");
    spec.max_equilibrium_steps = static_cast<std::uint64_t>(prm.integer("test/max_equilibrium_steps"));
    spec.threads               = static_cast<int>(prm.integer("test/threads"));
    spec.snapshot_strains      = prm.real_list("output/snapshot_strains", RealRange::closed(0, 0.5));
    return spec;
  }

  void declare_biaxial(ParameterSet &prm)
  {
    fit::declare_state_parameters(prm);
    const micro::BiaxialSpec d;
    prm.declare_integer("sample/particles", 800, 4, 5000000, "number of disks");
    prm.declare_integer("sample/seed", 1, 0, 2147483647, "random seed of the generation");
    prm.declare_real("sample/aspect", d.sample.aspect, "-", RealRange::closed(0.25, 8), "height / width");
    prm.declare_real("sample/density", d.sample.density, "kg/m^3", RealRange::positive(), "grain density");
    prm.declare_real("sample/porosity", d.sample.porosity, "-", RealRange::open(0.08, 0.5),
                     "target porosity of the radius expansion (final density: after consolidation)");
    prm.declare_real("sample/mu_generation", d.mu_generation, "-", RealRange::non_negative(),
                     "friction coefficient during generation (lower: denser)");
    prm.declare_real("sample/density_scaling", d.density_scaling, "-", RealRange::positive(),
                     "mass scaling factor for quasi-static runs (see inertial_number)");

    prm.declare_real("contact/kn", d.contact.kn, "N/m^2",
                     RealRange::closed(micro::min_grain_stiffness, micro::max_grain_stiffness),
                     "grain normal stiffness (the range the engine resolves in a bounded number of steps)");
    prm.declare_real("contact/ks", d.contact.ks, "N/m^2", RealRange::non_negative(),
                     "grain tangential stiffness, at most contact/kn");
    prm.declare_real("contact/mu", d.contact.mu, "-", RealRange::non_negative(), "grain friction coefficient");
    prm.declare_real("contact/damping", d.damping, "-", RealRange{0.0, 1.0, true, false},
                     "PFC local non-viscous damping coefficient");
    prm.declare_real("contact/wall_kn", 0.0, "N/m^2", RealRange::non_negative(),
                     "wall normal stiffness (0: contact/kn)");

    prm.declare_bool("bond/enabled", true, "bond the sample (false: host sand)");
    prm.declare_real("bond/sigma_w", d.bond_state.sigma_w, "Pa", RealRange::positive(),
                     "backpressure at bonding (the paper: 4 MPa)");
    prm.declare_real("bond/T", d.bond_state.T, "degC", RealRange::open(-273.15, 100.0), "temperature at bonding");
    prm.declare_real("bond/S_MH0", d.S_MH0, "-", RealRange::closed(0, 1), "Eq 6 threshold saturation");
    prm.declare_real("bond/t0_ratio", d.t0_ratio, "-", RealRange::non_negative(), "bonding gap threshold t0_th / d50");
    prm.declare_real("bond/stiffness_factor", d.bond_stiffness_factor, "-", RealRange::positive(),
                     "multiplies the Eq 2 bond stiffness Kn, Ks, Kr, not the strength (1: the paper as printed; "
                     "README: calibration against the paper)");

    declare_test_parameters(prm, d);
  }

  BiaxialTests run_biaxial_tests(const ParameterSet &prm, RunContext &ctx)
  {
    const micro::HydrateState state     = fit::read_hydrate_state(prm);
    const micro::BiaxialSpec  spec      = read_biaxial_spec(prm, state);
    const auto [sigma_ws, sigma3s]      = test_states(prm, spec.bonded, state);
    const bool                    rank0 = ctx.mpi_rank == 0;
    Progress                      progress;
    micro::BiaxialSeriesCallbacks cb;
    cb.progress = [&](const std::string &st, double f, double e) {
      if (rank0)
        progress(st, f, e);
    };
    cb.run_started = [&](std::size_t index, std::size_t count, double sw, double s3) {
      progress.label("run " + std::to_string(index) + "/" + std::to_string(count) +
                     (spec.bonded ? " sigma_w=" + mpa(sw) : std::string(" host sand")) + " sigma3'=" + mpa(s3));
    };
    cb.snapshot = [&](double sw, double s3, double e, const micro::dem::DemSystem &sys) {
      if (rank0)
        write_snapshot(*ctx.output, spec.bonded, sw, s3, e, sys);
    };
    cb.run_finished = [&](const micro::BiaxialSeriesRun &run) {
      if (rank0)
        note_tangent_spread(run, spec.bonded);
    };
    progress.label("prepare");
    BiaxialTests out;
    out.series  = micro::run_biaxial_series(spec, state, sigma_ws, sigma3s, cb);
    out.summary = series_summary(out.series, spec.bonded);
    if (rank0)
      {
        write_file_atomically(ctx.output->file("curve.csv"), curve_csv(out.series));
        write_file_atomically(ctx.output->file("breaks.csv"), breaks_csv(out.series));
        if (prm.boolean("output/plot"))
          plot_curve(ctx);
      }
    return out;
  }

  nlohmann::json run_biaxial(const ParameterSet &prm, RunContext &ctx) { return run_biaxial_tests(prm, ctx).summary; }
} // namespace mhbs::app
