// `mhbs calibrate`: parameters, the biaxial paths on the FE² RVE (in parallel
// over σ3'), the fits, calibration.csv / curves.csv / surrogate.prm / summary.json.
#include "apps/command_calibrate.h"

#include "apps/command_wellbore.h"
#include "apps/rve_parameters.h"
#include "fit/rve_calibration.h"
#include "macro/dem_rve_point.h"
#include "micro/input_error.h"
#include "micro/interrupt.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace mhbs::app
{
  namespace
  {
    using clock = std::chrono::steady_clock;
    double seconds_since(clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); }

    /// The settings of one run of biaxial paths.
    struct PathSettings
    {
      double max_strain = 0, increment = 0, stop_after_peak = 0, stop_window = 0, secant_strain = 1e-3;
    };

    /// One biaxial path on a freshly prepared RVE, and what it cost.
    struct Path
    {
      double                      sigma3 = 0;
      std::vector<fit::PathPoint> curve; ///< curve[0]: the prepared state
      std::vector<std::uint64_t>  steps; ///< DEM steps of each increment (0 for the start)
      fit::PathSummary            summary;
      fit::ElasticConstants       elastic;
      micro::Tangent3             tangent;
      double                      beta = 0, S_MH = 0, prepare_s = 0, tangent_s = 0, wall_s = 0;
      double                      lateral_max_deviation = 0; ///< max |σxx/σ3' − 1| after an increment
      std::uint64_t               contact_updates = 0, unrelaxed_increments = 0;
      bool                        stopped_after_peak = false;
    };

    fit::PathPoint measure(const micro::PeriodicRve &rve, const Eigen::Matrix2d &H0_inv)
    {
      const auto     &cell = rve.system().cell;
      Eigen::Matrix2d H;
      H << cell.H[0][0], cell.H[0][1], cell.H[1][0], cell.H[1][1];
      const Eigen::Matrix2d F = H * H0_inv; // deformation gradient since the prepared state
      const micro::Matrix2  s = rve.stress();
      const auto           &b = rve.system().bonds;
      fit::PathPoint        p;
      p.eps_a = -std::log(F(1, 1)), p.eps_lat = -std::log(F(0, 0)), p.eps_v = std::log(F.determinant());
      p.sigma1 = s(1, 1), p.sigma3 = s(0, 0);
      p.intact_fraction = b.size() ? double(b.intact) / double(b.size()) : 1.0;
      return p;
    }

    /// prepare_rve_at the isotropic σ3' (tension-positive Mandel σ0 = −σ3' in
    /// xx and yy), the probed tangent there, then mixed increments Δεyy with σxx
    /// held at σ3' until max_strain or the drop after the peak.
    Path run_path(const micro::RveSpec &spec, double sigma3, double nu_zz, const PathSettings &set)
    {
      Path           path;
      const auto     t0     = clock::now();
      macro::Mandel6 sigma0 = macro::Mandel6::Zero();
      sigma0[0] = sigma0[1] = -sigma3, sigma0[2] = -2 * nu_zz * sigma3;
      micro::PeriodicRve rve = macro::prepare_rve_at(spec, sigma0);
      path.sigma3 = sigma3, path.beta = rve.beta(), path.S_MH = rve.S_MH();
      path.prepare_s       = seconds_since(t0);
      const auto t1        = clock::now();
      path.tangent         = rve.tangent();
      path.elastic         = fit::plane_strain_isotropic(path.tangent);
      path.tangent_s       = seconds_since(t1);
      const auto     &cell = rve.system().cell;
      Eigen::Matrix2d H0;
      H0 << cell.H[0][0], cell.H[0][1], cell.H[1][0], cell.H[1][1];
      const Eigen::Matrix2d H0_inv   = H0.inverse();
      const std::uint64_t   updates0 = rve.system().contact_updates;
      path.curve.push_back(measure(rve, H0_inv));
      path.steps.push_back(0);
      const long n    = std::lround(std::ceil(set.max_strain / set.increment - 1e-9));
      double     peak = path.curve[0].t(), peak_strain = 0;
      for (long k = 1; k <= n; ++k)
        {
          throw_if_interrupted();
          rve.apply_mixed_increment(set.increment, sigma3);
          const auto &inc = rve.last_increment();
          path.curve.push_back(measure(rve, H0_inv));
          path.steps.push_back(inc.loading_steps + inc.relax_steps);
          path.unrelaxed_increments += inc.converged ? 0 : 1;
          path.lateral_max_deviation =
              std::max(path.lateral_max_deviation, std::abs(path.curve.back().sigma3 / sigma3 - 1));
          const double t = path.curve.back().t();
          if (t > peak)
            peak = t, peak_strain = path.curve.back().eps_a;
          // A bond-break cascade of a small RVE drops t for a few increments: only
          // a drop that persists stop_window past the peak ends the path.
          if (t < (1 - set.stop_after_peak) * peak && path.curve.back().eps_a >= peak_strain + set.stop_window)
            {
              path.stopped_after_peak = true;
              break;
            }
        }
      path.contact_updates = rve.system().contact_updates - updates0;
      path.summary         = fit::summarise_path(path.curve, set.secant_strain);
      path.wall_s          = seconds_since(t0);
      return path;
    }

    /// Refuses, before any DEM work, a σ3' the RVE cannot carry. A 2D disk pack
    /// under σ has contact overlaps of about σ/kn diameters (force per length
    /// σ d on springs kn): 0.05 kn keeps them under ~5 % of a diameter, where the
    /// linear contact law still describes grains and the periodic cell stays
    /// wider than the interaction reach (higher σ3' shrinks it into an internal
    /// error, or into paths without a peak).
    void check_confinement(const std::vector<double> &s3, double kn, const std::string &source, const ParameterSet &prm)
    {
      const double max_sigma3 = 0.05 * kn;
      for (const double s : s3)
        if (!(s <= max_sigma3))
          {
            const std::string allowed = "sigma3' = " + to_string_exact(s) + " Pa is beyond what the RVE carries; " +
                                        "allowed: 0 < sigma3' <= 0.05 rve/kn = " + to_string_exact(max_sigma3) +
                                        " Pa (mean overlap under 5 % of a diameter)";
            if (source == "calibrate/sigma3")
              throw InputError("calibrate/sigma3", "'" + prm.string("calibrate/sigma3") + "'", allowed);
            throw InputError("calibrate/sigma3 (default: from in_situ/sigma_H, in_situ/sigma_h, "
                             "loading/mud_pressure and state/sigma_w)",
                             "''", allowed);
          }
    }

    /// σ3' of the paths: calibrate/sigma3, or the wellbore's effective mud
    /// pressure, in-situ minor effective stress and their mean.
    std::vector<double> confining_stresses(const ParameterSet &prm, std::string &source)
    {
      const double sw = prm.real("state/sigma_w");
      for (const char *key : {"in_situ/sigma_H", "in_situ/sigma_h"})
        if (!(prm.real(key) > sw))
          throw InputError(key, to_string_exact(prm.real(key)),
                           "allowed: a total stress above the pore pressure state/sigma_w = " + to_string_exact(sw) +
                               " Pa");
      std::vector<double> s3 = prm.real_list("calibrate/sigma3", RealRange::positive());
      if (!s3.empty())
        {
          source                     = "calibrate/sigma3";
          std::vector<double> sorted = s3;
          std::sort(sorted.begin(), sorted.end());
          const bool repeated = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
          if (s3.size() < 2 || repeated)
            throw InputError("calibrate/sigma3", "'" + prm.string("calibrate/sigma3") + "'",
                             "allowed: at least two distinct confining stresses (c and phi come from the peak t-s "
                             "line)");
          return s3;
        }
      source              = "wellbore: effective mud pressure, in-situ minor effective stress, their mean";
      const double insitu = std::min(prm.real("in_situ/sigma_H"), prm.real("in_situ/sigma_h")) - sw;
      const double mud    = prm.real("loading/mud_pressure") - sw;
      if (!(mud > 0) || mud == insitu)
        throw InputError("loading/mud_pressure", to_string_exact(prm.real("loading/mud_pressure")),
                         "the default calibrate/sigma3 needs an effective mud pressure above 0 and different from "
                         "the in-situ " +
                             to_string_exact(insitu) + " Pa; allowed: a mud pressure above state/sigma_w = " +
                             to_string_exact(sw) + " Pa, or an explicit calibrate/sigma3 list (>= 2 values)");
      return {std::min(mud, insitu), 0.5 * (mud + insitu), std::max(mud, insitu)};
    }

    double mean(const std::vector<double> &v)
    {
      double m = 0;
      for (double x : v)
        m += x / double(v.size());
      return m;
    }

    std::string sig(double v, int digits = 4)
    {
      std::ostringstream o;
      o << std::setprecision(digits) << v;
      return o.str();
    }

    /// The parameters that define the calibration and were given, as --set options.
    std::string given_settings(const ParameterSet &prm)
    {
      std::string out;
      for (const auto &[path, value] : prm.values())
        {
          const bool relevant = path.rfind("state/", 0) == 0 || path.rfind("rve/", 0) == 0 ||
                                path.rfind("calibrate/", 0) == 0 || path.rfind("in_situ/", 0) == 0 ||
                                path == "loading/mud_pressure";
          if (relevant && prm.given(path) && path != "calibrate/threads")
            out += " --set " + path + "=" + value;
        }
      return out;
    }
  } // namespace

  void declare_calibrate(ParameterSet &prm)
  {
    // The wellbore's parameters too: an FE² .prm file is read unchanged, its rve/
    // and state/ sections give the RVE, its in_situ/ and loading/ the default σ3'.
    declare_wellbore(prm);
    prm.declare_string("calibrate/sigma3", "",
                       "confining effective stresses sigma3' [Pa] of the biaxial paths, >= 2 distinct (empty: the "
                       "effective mud pressure loading/mud_pressure - state/sigma_w, the in-situ min(sigma_H, "
                       "sigma_h) - state/sigma_w and their mean)");
    prm.declare_real("calibrate/max_strain", 0.04, "-", RealRange{0.0, 0.2, false, true},
                     "axial strain at which a path ends (compression positive)");
    prm.declare_real("calibrate/strain_increment", 2.5e-4, "-", RealRange{0.0, 0.01, false, true},
                     "axial strain of one mixed increment (sigma_xx held at sigma3')");
    prm.declare_real("calibrate/stop_after_peak", 0.1, "-", RealRange{0.0, 1.0, false, true},
                     "a path ends once t is this fraction below its peak so far, calibrate/stop_window past the "
                     "peak (1: at max_strain only)");
    prm.declare_real("calibrate/stop_window", 0.005, "-", RealRange::non_negative(),
                     "axial strain past the peak before a drop ends the path (a bond-break cascade of a small RVE "
                     "drops t for a few increments and recovers)");
    prm.declare_choice("calibrate/modulus", "E50", "E50|initial|secant",
                       "the surrogate's E: from E50, the plane-strain secant to half the peak, from M, the "
                       "axial modulus of the probed initial tangent with sigma_xx held, or from the secant to "
                       "calibrate/secant_strain; E = (mean over the paths) x (1 - nu^2), so that the surrogate's own "
                       "plane-strain biaxial modulus is that value");
    prm.declare_real("calibrate/secant_strain", 1e-3, "-", RealRange{0.0, 0.1, false, true},
                     "axial strain of the secant modulus (modulus = secant: the strain level of the scene, e.g. "
                     "the wellbore's wall strain)");
    prm.declare_choice("calibrate/poisson_ratio", "material", "material|tangent",
                       "the surrogate's nu: material/poisson_ratio (the nu_zz of the FE2 model), or the mean nu "
                       "of the paths' isotropic tangent fits (must lie in [0, 0.5))");
    prm.declare_choice("calibrate/dilatancy", "fitted", "fitted|zero",
                       "the surrogate's dilatancy angle: the paths' mean post-peak psi clipped to [0, phi], or 0");
    prm.declare_integer("calibrate/threads", 1, 1, 256,
                        "OpenMP threads over the sigma3' paths (results do not depend on it)");
  }

  nlohmann::json run_calibrate(const ParameterSet &prm, RunContext &ctx)
  {
    const auto                t0 = clock::now();
    std::string               sigma3_source;
    const std::vector<double> sigma3s = confining_stresses(prm, sigma3_source);
    PathSettings              set;
    set.max_strain = prm.real("calibrate/max_strain"), set.increment = prm.real("calibrate/strain_increment");
    set.stop_after_peak = prm.real("calibrate/stop_after_peak"), set.stop_window = prm.real("calibrate/stop_window");
    set.secant_strain = prm.real("calibrate/secant_strain");
    if (!(set.increment < set.max_strain))
      throw InputError("calibrate/strain_increment", to_string_exact(set.increment),
                       "allowed: < calibrate/max_strain = " + to_string_exact(set.max_strain));
    macro::MaterialSpec m;
    read_rve_parameters(prm, m); // checks the RVE specification, names the bad key
    check_confinement(sigma3s, m.rve.base.contact.kn, sigma3_source, prm);
    const double nu_zz   = prm.real("material/poisson_ratio");
    const int    threads = static_cast<int>(prm.integer("calibrate/threads"));
    const bool   rank0   = ctx.mpi_rank == 0;

    // Independent paths: one thread each, every RVE serial, so the results do
    // not depend on the thread count.
    const long                      n = long(sigma3s.size());
    std::vector<Path>               paths(sigma3s.size());
    std::vector<std::exception_ptr> errors(sigma3s.size());
    if (rank0)
      std::cerr << "mhbs calibrate: " << n << " biaxial paths on a " << m.rve.base.sample.particles << "-disk RVE, "
                << threads << " thread(s)" << std::endl;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
#endif
    for (long i = 0; i < n; ++i)
      try
        {
          paths[i] = run_path(m.rve, sigma3s[i], nu_zz, set);
          if (rank0)
            {
              char line[200];
              std::snprintf(line, sizeof line,
                            "mhbs calibrate: sigma3' = %g MPa: %zu increments, peak t %.4g MPa at %.3g %%, %.1f s",
                            sigma3s[i] / 1e6, paths[i].curve.size() - 1, paths[i].summary.peak_t / 1e6,
                            100 * paths[i].summary.strain_at_peak, paths[i].wall_s);
#ifdef _OPENMP
#pragma omp critical(mhbs_calibrate_progress)
#endif
              std::cerr << line << std::endl;
            }
        }
      catch (...)
        {
          errors[i] = std::current_exception();
        }
    for (const auto &e : errors)
      if (e)
        std::rethrow_exception(e);

    std::vector<double> s, t, E50s, Ms, nus, psis, secants;
    for (const Path &p : paths)
      {
        s.push_back(p.summary.peak_s), t.push_back(p.summary.peak_t);
        E50s.push_back(p.summary.E50), Ms.push_back(p.elastic.M), nus.push_back(p.elastic.nu);
        secants.push_back(p.summary.E_secant);
        if (std::isfinite(p.summary.psi_deg))
          psis.push_back(p.summary.psi_deg);
        if (!std::isfinite(p.summary.E50) || !(p.summary.E50 > 0))
          throw InputError("calibrate/max_strain", to_string_exact(set.max_strain),
                           "the path at sigma3' = " + to_string_exact(p.sigma3) +
                               " Pa has no rise to half its peak (E50 undefined); allowed: a longer path or a "
                               "smaller calibrate/strain_increment");
      }
    const std::string nu_source = prm.string("calibrate/poisson_ratio");
    const double      nu        = nu_source == "material" ? nu_zz : mean(nus);
    if (!(nu >= 0 && nu < 0.5))
      throw InputError("calibrate/poisson_ratio", nu_source,
                       "the paths' tangents give a mean nu = " + to_string_exact(nu) +
                           ", outside [0, 0.5) (an RVE whose probes break bonds); allowed: material (the value of "
                           "material/poisson_ratio)");
    const double           young = 1 - nu * nu; // plane-strain biaxial modulus -> Young's modulus
    const fit::StrengthFit line  = fit::fit_peak_line(s, t);
    if (!(line.phi_deg > 0 && line.phi_deg < 90) || !(line.c >= 0))
      throw InputError("calibrate/sigma3", "'" + prm.string("calibrate/sigma3") + "'",
                       "the peak t-s line gives c = " + to_string_exact(line.c) +
                           " Pa, phi = " + to_string_exact(line.phi_deg) +
                           " deg, not a Mohr-Coulomb material (c >= 0, 0 < phi < 90); allowed: more or more widely "
                           "spaced confining stresses, or a larger rve/particles");
    const std::string modulus = prm.string("calibrate/modulus");
    const double      E = young * (modulus == "E50" ? mean(E50s) : modulus == "initial" ? mean(Ms) : mean(secants));
    if (!(E > 0) || !std::isfinite(E))
      throw InputError("calibrate/modulus", modulus,
                       "gives E = " + to_string_exact(E) +
                           " Pa (a path shorter than calibrate/secant_strain, or a softening start); allowed: E50, "
                           "or a secant_strain inside every path");
    const bool   fitted_psi = prm.string("calibrate/dilatancy") == "fitted";
    const double psi        = fitted_psi && !psis.empty() ? std::clamp(mean(psis), 0.0, line.phi_deg) : 0.0;
    const double wall       = seconds_since(t0);

    // ---- outputs
    std::ostringstream table, curves, prmfile;
    table.precision(10), curves.precision(10);
    table << "# mhbs calibrate: per sigma3' path at the peak of t; compression positive; E50: secant of "
             "sigma1 - sigma3 to half its peak (plane strain); E_initial, nu: "
             "isotropic plane-strain fit of the probed tangent of the prepared RVE; M_initial: its axial modulus with "
             "sigma_xx held; E50_young = E50 (1 - nu_s^2) with the surrogate's nu_s; psi: post-peak dilation angle\n"
          << "sigma3 [Pa],peak_t [Pa],peak_s [Pa],axial_strain_at_peak [-],E50 [Pa],E50_young [Pa],"
             "E_initial [Pa],nu [-],M_initial [Pa],G_shear [Pa],intact_bond_fraction_at_peak [-],psi [deg],increments "
             "[-],"
             "wall_time [s]\n";
    curves << "# mhbs calibrate: every increment of every path; logarithmic strains of the cell since the prepared "
              "state, compression positive, volumetric strain dilation positive; stresses compression positive\n"
           << "sigma3 [Pa],increment [-],axial_strain [-],lateral_strain [-],volumetric_strain [-],sigma1 [Pa],"
              "sigma3_measured [Pa],s [Pa],t [Pa],intact_bond_fraction [-],steps [-]\n";
    nlohmann::json runs         = nlohmann::json::array();
    double         total_path_s = 0;
    std::uint64_t  updates      = 0;
    for (const Path &p : paths)
      {
        const auto &r = p.summary;
        table << p.sigma3 << ',' << r.peak_t << ',' << r.peak_s << ',' << r.strain_at_peak << ',' << r.E50 << ','
              << young * r.E50 << ',' << p.elastic.E << ',' << p.elastic.nu << ',' << p.elastic.M << ','
              << p.elastic.G_shear << ',' << r.intact_at_peak << ',' << r.psi_deg << ',' << p.curve.size() - 1 << ','
              << p.wall_s << '\n';
        for (std::size_t k = 0; k < p.curve.size(); ++k)
          {
            const auto &c = p.curve[k];
            curves << p.sigma3 << ',' << k << ',' << c.eps_a << ',' << c.eps_lat << ',' << c.eps_v << ',' << c.sigma1
                   << ',' << c.sigma3 << ',' << c.s() << ',' << c.t() << ',' << c.intact_fraction << ',' << p.steps[k]
                   << '\n';
          }
        nlohmann::json C = nlohmann::json::array();
        for (int a = 0; a < 3; ++a)
          C.push_back({p.tangent(a, 0), p.tangent(a, 1), p.tangent(a, 2)});
        runs.push_back({{"sigma3", p.sigma3},
                        {"peak_t", r.peak_t},
                        {"peak_s", r.peak_s},
                        {"axial_strain_at_peak", r.strain_at_peak},
                        {"E50", r.E50},
                        {"E50_young", young * r.E50},
                        {"E_secant", r.E_secant},
                        {"E_initial", p.elastic.E},
                        {"nu", p.elastic.nu},
                        {"M_initial", p.elastic.M},
                        {"G", p.elastic.G},
                        {"G_shear", p.elastic.G_shear},
                        {"initial_tangent", C},
                        {"intact_bond_fraction_at_peak", r.intact_at_peak},
                        {"psi", r.psi_deg},
                        {"increments", p.curve.size() - 1},
                        {"stopped_after_peak", p.stopped_after_peak},
                        {"final_axial_strain", p.curve.back().eps_a},
                        {"unrelaxed_increments", p.unrelaxed_increments},
                        {"lateral_stress_max_deviation", p.lateral_max_deviation},
                        {"beta", p.beta},
                        {"S_MH", p.S_MH},
                        {"contact_updates", p.contact_updates},
                        {"prepare_s", p.prepare_s},
                        {"tangent_s", p.tangent_s},
                        {"wall_time_s", p.wall_s}});
        total_path_s += p.wall_s;
        updates += p.contact_updates;
      }

    const auto &b = m.rve.base;
    std::string list;
    for (double x : sigma3s)
      list += (list.empty() ? "" : ", ") + to_string_exact(x);
    const auto se = [](double v, double scale) { return std::isfinite(v) ? sig(v * scale) : std::string("n/a"); };
    prmfile << "# Mohr-Coulomb surrogate fitted to the periodic bonded DEM RVE by mhbs calibrate.\n"
            << "# command: mhbs calibrate" << given_settings(prm) << "\n"
            << "# RVE: " << b.sample.particles << " disks, seed " << b.sample.seed << ", S_MH = " << b.S_MH << " (beta "
            << sig(paths[0].beta) << "), sigma_w = " << m.rve.test_state.sigma_w << " Pa, T = " << m.rve.test_state.T
            << " degC, rho = " << m.rve.test_state.rho << " kg/m^3\n"
            << "# biaxial paths (plane strain, sigma_xx held): sigma3' = " << list << " Pa (" << sigma3_source
            << "), increments " << set.increment << " to " << set.max_strain << " or a drop of " << set.stop_after_peak
            << " below the peak " << set.stop_window << " past it\n"
            << "# peak t-s line t = c cos(phi) + s sin(phi), " << line.points << " points: c = " << sig(line.c / 1e6)
            << " MPa (standard error " << se(line.c_standard_error, 1e-6) << "), phi = " << sig(line.phi_deg)
            << " deg (standard error " << se(line.phi_standard_error_deg, 1) << "), R^2 = " << sig(line.r2, 6)
            << ", max |residual| = " << sig(line.max_abs_residual / 1e6) << " MPa\n"
            << "# E = "
            << (modulus == "E50" ? "mean E50"
                : modulus == "initial"
                    ? "mean M_initial (the initial tangents' axial modulus)"
                    : "mean secant to calibrate/secant_strain = " + to_string_exact(set.secant_strain))
            << " over the paths x (1 - nu^2); nu = "
            << (nu_source == "material" ? "material/poisson_ratio of the input (the FE2 nu_zz)"
                                        : "mean of the tangents' nu")
            << "; dilatancy_angle = " << (fitted_psi ? "mean post-peak psi clipped to [0, phi]" : "0") << "\n"
            << "# use: mhbs wellbore <FE2 file>.prm surrogate.prm --set material/model=mohr_coulomb\n"
            << "subsection material\n"
            << "  set parameters      = explicit\n"
            << "  set E               = " << to_string_exact(E) << "\n"
            << "  set c               = " << to_string_exact(line.c) << "\n"
            << "  set phi             = " << to_string_exact(line.phi_deg) << "\n"
            << "  set poisson_ratio   = " << to_string_exact(nu) << "\n"
            << "  set dilatancy_angle = " << to_string_exact(psi) << "\n"
            << "end\n";

    if (rank0)
      {
        write_file_atomically(ctx.output->file("calibration.csv"), table.str());
        write_file_atomically(ctx.output->file("curves.csv"), curves.str());
        write_file_atomically(ctx.output->file("surrogate.prm"), prmfile.str());
        if (!ctx.json)
          {
            std::cout << "\nMohr-Coulomb surrogate of the " << b.sample.particles << "-disk RVE (seed " << b.sample.seed
                      << ", S_MH " << b.S_MH << ", sigma_w " << m.rve.test_state.sigma_w / 1e6 << " MPa)\n\n"
                      << std::right << std::setw(11) << "sigma3'" << std::setw(10) << "peak t" << std::setw(10)
                      << "peak s" << std::setw(10) << "eps_pk%" << std::setw(10) << "E50" << std::setw(10) << "E_init"
                      << std::setw(8) << "nu" << std::setw(8) << "intact" << std::setw(8) << "psi" << std::setw(8)
                      << "time"
                      << "\n"
                      << std::setw(11) << "[MPa]" << std::setw(10) << "[MPa]" << std::setw(10) << "[MPa]"
                      << std::setw(10) << "" << std::setw(10) << "[GPa]" << std::setw(10) << "[GPa]" << std::setw(8)
                      << "" << std::setw(8) << "" << std::setw(8) << "[deg]" << std::setw(8) << "[s]"
                      << "\n";
            for (const Path &p : paths)
              {
                const auto &r = p.summary;
                std::cout << std::fixed << std::setprecision(3) << std::setw(11) << p.sigma3 / 1e6 << std::setw(10)
                          << r.peak_t / 1e6 << std::setw(10) << r.peak_s / 1e6 << std::setw(10)
                          << 100 * r.strain_at_peak << std::setw(10) << r.E50 / 1e9 << std::setw(10)
                          << p.elastic.E / 1e9 << std::setw(8) << p.elastic.nu << std::setw(8) << r.intact_at_peak
                          << std::setprecision(1) << std::setw(8) << r.psi_deg << std::setw(8) << p.wall_s << "\n";
              }
            std::cout << std::defaultfloat << std::setprecision(4) << "\npeak t-s line (" << line.points
                      << " points): c = " << line.c / 1e6 << " MPa (s.e. " << se(line.c_standard_error, 1e-6)
                      << "), phi = " << line.phi_deg << " deg (s.e. " << se(line.phi_standard_error_deg, 1)
                      << "), R^2 = " << std::setprecision(6) << line.r2 << std::setprecision(4) << ", max |residual| "
                      << line.max_abs_residual / 1e6 << " MPa\nsurrogate: E = " << E / 1e9 << " GPa (" << modulus
                      << "), nu = " << nu << ", c = " << line.c / 1e6 << " MPa, phi = " << line.phi_deg
                      << " deg, psi = " << psi << " deg -> surrogate.prm\n"
                      << "wall time " << std::setprecision(3) << wall << " s (paths " << total_path_s << " s)\n\n";
          }
      }
    return {{"sigma3", sigma3s},
            {"sigma3_source", sigma3_source},
            {"rve", {{"particles", b.sample.particles}, {"seed", b.sample.seed}, {"S_MH", b.S_MH}}},
            {"settings",
             {{"max_strain", set.max_strain},
              {"strain_increment", set.increment},
              {"stop_after_peak", set.stop_after_peak},
              {"stop_window", set.stop_window},
              {"modulus", modulus},
              {"poisson_ratio", nu_source},
              {"threads", threads}}},
            {"paths", runs},
            {"fit",
             {{"c", line.c},
              {"phi", line.phi_deg},
              {"c_standard_error",
               std::isfinite(line.c_standard_error) ? nlohmann::json(line.c_standard_error) : nlohmann::json(nullptr)},
              {"phi_standard_error", std::isfinite(line.phi_standard_error_deg)
                                         ? nlohmann::json(line.phi_standard_error_deg)
                                         : nlohmann::json(nullptr)},
              {"r2", line.r2},
              {"rmse", line.rmse},
              {"max_abs_residual", line.max_abs_residual},
              {"points", line.points}}},
            {"surrogate",
             {{"E", E}, {"c", line.c}, {"phi", line.phi_deg}, {"poisson_ratio", nu}, {"dilatancy_angle", psi}}},
            {"contact_updates", updates},
            {"path_time_s", total_path_s},
            {"wall_time_s", wall},
            {"units", {{"stress", "Pa"}, {"E", "Pa"}, {"angles", "deg"}, {"strain", "- (compression positive)"}}},
            {"files", {"calibration.csv", "curves.csv", "surrogate.prm"}}};
  }
} // namespace mhbs::app
