// `mhbs calibrate`: parameters, progress, calibration.csv / curves.csv /
// surrogate.prm / summary.json. The paths and fits are macro/rve_calibration.
#include "apps/command_calibrate.h"

#include "apps/command_wellbore.h"
#include "macro/rve_calibration.h"
#include "macro/rve_parameters.h"
#include "micro/input_error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace mhbs::app
{
  namespace
  {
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

    std::string standard_error_text(double v, double scale)
    {
      return std::isfinite(v) ? sig(v * scale) : std::string("n/a");
    }

    /// The calibrate/ settings of the paths and of the surrogate.
    macro::RveCalibrationSettings calibration_settings(const ParameterSet &prm)
    {
      macro::RveCalibrationSettings r;
      fit::PathSettings            &set = r.path;
      set.max_strain = prm.real("calibrate/max_strain"), set.increment = prm.real("calibrate/strain_increment");
      set.stop_after_peak = prm.real("calibrate/stop_after_peak"), set.stop_window = prm.real("calibrate/stop_window");
      set.secant_strain = prm.real("calibrate/secant_strain");
      if (!(set.increment < set.max_strain))
        throw InputError("calibrate/strain_increment", to_string_exact(set.increment),
                         "allowed: < calibrate/max_strain = " + to_string_exact(set.max_strain));
      r.nu_zz = prm.real("material/poisson_ratio");
      // In situ: every path's RVE forms at the wellbore's in-situ effective stress.
      const double sw = prm.real("state/sigma_w");
      r.formation_stress << prm.real("in_situ/sigma_H") - sw, 0.0, 0.0, prm.real("in_situ/sigma_h") - sw;
      r.threads                    = static_cast<int>(prm.integer("calibrate/threads"));
      r.surrogate.modulus          = prm.string("calibrate/modulus");
      r.surrogate.poisson_ratio    = prm.string("calibrate/poisson_ratio");
      r.surrogate.fitted_dilatancy = prm.string("calibrate/dilatancy") == "fitted";
      r.surrogate.material_nu      = r.nu_zz;
      r.surrogate.max_strain       = set.max_strain;
      r.surrogate.sigma3_text      = prm.string("calibrate/sigma3");
      return r;
    }

    /// The per-path progress line on stderr.
    void print_path_line(const fit::CalibrationPath &p)
    {
      char line[200];
      std::snprintf(
          line, sizeof line, "mhbs calibrate: sigma3' = %g MPa: %zu increments, peak t %.4g MPa at %.3g %%, %.1f s",
          p.sigma3 / 1e6, p.curve.size() - 1, p.summary.peak_t / 1e6, 100 * p.summary.strain_at_peak, p.wall_s);
      std::cerr << line << std::endl;
    }

    /// calibration.csv: one row per path at the peak of t.
    std::string calibration_table(const macro::RveCalibration &cal)
    {
      const double       young = cal.surrogate.plane_strain_factor;
      std::ostringstream table;
      table.precision(10);
      table << "# mhbs calibrate: per sigma3' path at the peak of t; compression positive; E50: secant of "
               "sigma1 - sigma3 to half its peak (plane strain); E_initial, nu: "
               "isotropic plane-strain fit of the probed tangent of the prepared RVE; M_initial: its axial modulus "
               "with sigma_xx held; E50_young = E50 (1 - nu_s^2) with the surrogate's nu_s; psi: post-peak dilation "
               "angle\n"
            << "sigma3 [Pa],peak_t [Pa],peak_s [Pa],axial_strain_at_peak [-],E50 [Pa],E50_young [Pa],"
               "E_initial [Pa],nu [-],M_initial [Pa],G_shear [Pa],intact_bond_fraction_at_peak [-],psi [deg],"
               "increments [-],wall_time [s]\n";
      for (const fit::CalibrationPath &p : cal.paths)
        {
          const auto &r = p.summary;
          table << p.sigma3 << ',' << r.peak_t << ',' << r.peak_s << ',' << r.strain_at_peak << ',' << r.E50 << ','
                << young * r.E50 << ',' << p.elastic.E << ',' << p.elastic.nu << ',' << p.elastic.M << ','
                << p.elastic.G_shear << ',' << r.intact_at_peak << ',' << r.psi_deg << ',' << p.curve.size() - 1 << ','
                << p.wall_s << '\n';
        }
      return table.str();
    }

    /// curves.csv: every increment of every path.
    std::string curves_csv(const macro::RveCalibration &cal)
    {
      std::ostringstream curves;
      curves.precision(10);
      curves << "# mhbs calibrate: every increment of every path; logarithmic strains of the cell since the prepared "
                "state, compression positive, volumetric strain dilation positive; stresses compression positive\n"
             << "sigma3 [Pa],increment [-],axial_strain [-],lateral_strain [-],volumetric_strain [-],sigma1 [Pa],"
                "sigma3_measured [Pa],s [Pa],t [Pa],intact_bond_fraction [-],steps [-]\n";
      for (const fit::CalibrationPath &p : cal.paths)
        for (std::size_t k = 0; k < p.curve.size(); ++k)
          {
            const auto &c = p.curve[k];
            curves << p.sigma3 << ',' << k << ',' << c.eps_a << ',' << c.eps_lat << ',' << c.eps_v << ',' << c.sigma1
                   << ',' << c.sigma3 << ',' << c.s() << ',' << c.t() << ',' << c.intact_fraction << ',' << p.steps[k]
                   << '\n';
          }
      return curves.str();
    }

    /// The summary's `paths[]` item of one path.
    nlohmann::json path_json(const fit::CalibrationPath &p, double young)
    {
      const auto    &r = p.summary;
      nlohmann::json C = nlohmann::json::array();
      for (int a = 0; a < 3; ++a)
        C.push_back({p.tangent(a, 0), p.tangent(a, 1), p.tangent(a, 2)});
      return {{"sigma3", p.sigma3},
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
              {"prepared_intact_bond_fraction", p.curve.front().intact_fraction},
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
              {"wall_time_s", p.wall_s}};
    }

    /// What the summary and the report say about the calibration's inputs.
    struct CalibrationInputs
    {
      const macro::MaterialSpec           &material;
      const std::vector<double>           &sigma3s;
      const std::string                   &sigma3_source;
      const macro::RveCalibrationSettings &settings;
    };

    /// surrogate.prm: the `material` subsection, headed by how it was obtained.
    std::string surrogate_prm(const ParameterSet &prm, const CalibrationInputs &in, const macro::RveCalibration &cal)
    {
      const auto &b    = in.material.rve.base;
      const auto &w    = in.material.rve.test_state;
      const auto &set  = in.settings.path;
      const auto &o    = in.settings.surrogate;
      const auto &line = cal.surrogate.line;
      const auto &f    = cal.surrogate;
      std::string list;
      for (double x : in.sigma3s)
        list += (list.empty() ? "" : ", ") + to_string_exact(x);
      std::ostringstream prmfile;
      prmfile << "# Mohr-Coulomb surrogate fitted to the periodic bonded DEM RVE by mhbs calibrate.\n"
              << "# command: mhbs calibrate" << given_settings(prm) << "\n"
              << "# RVE: " << b.sample.particles << " disks, seed " << b.sample.seed << ", S_MH = " << b.S_MH
              << " (beta " << sig(cal.paths[0].beta) << "), sigma_w = " << w.sigma_w << " Pa, T = " << w.T
              << " degC, rho = " << w.rho << " kg/m^3\n"
              << "# biaxial paths (plane strain, sigma_xx held): sigma3' = " << list << " Pa (" << in.sigma3_source
              << "), increments " << set.increment << " to " << set.max_strain << " or a drop of "
              << set.stop_after_peak << " below the peak " << set.stop_window << " past it\n"
              << "# peak t-s line t = c cos(phi) + s sin(phi), " << line.points << " points: c = " << sig(line.c / 1e6)
              << " MPa (standard error " << standard_error_text(line.c_standard_error, 1e-6)
              << "), phi = " << sig(line.phi_deg) << " deg (standard error "
              << standard_error_text(line.phi_standard_error_deg, 1) << "), R^2 = " << sig(line.r2, 6)
              << ", max |residual| = " << sig(line.max_abs_residual / 1e6) << " MPa\n"
              << "# E = "
              << (o.modulus == "E50" ? "mean E50"
                  : o.modulus == "initial"
                      ? "mean M_initial (the initial tangents' axial modulus)"
                      : "mean secant to calibrate/secant_strain = " + to_string_exact(set.secant_strain))
              << " over the paths x (1 - nu^2); nu = "
              << (o.poisson_ratio == "material" ? "material/poisson_ratio of the input (the FE2 nu_zz)"
                                                : "mean of the tangents' nu")
              << "; dilatancy_angle = " << (o.fitted_dilatancy ? "mean post-peak psi clipped to [0, phi]" : "0") << "\n"
              << "# strength: the in-plane t-s line above (the RVE has no sigma_z)\n"
              << "# use: mhbs wellbore <FE2 file>.prm surrogate.prm --set material/model=mohr_coulomb\n"
              << "subsection material\n"
              << "  set parameters      = explicit\n"
              << "  set E               = " << to_string_exact(f.E) << "\n"
              << "  set c               = " << to_string_exact(line.c) << "\n"
              << "  set phi             = " << to_string_exact(line.phi_deg) << "\n"
              << "  set poisson_ratio   = " << to_string_exact(f.nu) << "\n"
              << "  set dilatancy_angle = " << to_string_exact(f.psi_deg) << "\n"
              << "  set strength        = in_plane\n" // the RVE is 2D: its strength is the in-plane one
              << "end\n";
      return prmfile.str();
    }

    double total_path_seconds(const macro::RveCalibration &cal)
    {
      double s = 0;
      for (const fit::CalibrationPath &p : cal.paths)
        s += p.wall_s;
      return s;
    }

    /// The table of the paths on stdout (without --json).
    void print_paths(const CalibrationInputs &in, const macro::RveCalibration &cal)
    {
      const auto &b = in.material.rve.base;
      std::cout << "\nMohr-Coulomb surrogate of the " << b.sample.particles << "-disk RVE (seed " << b.sample.seed
                << ", S_MH " << b.S_MH << ", sigma_w " << in.material.rve.test_state.sigma_w / 1e6 << " MPa)\n\n"
                << std::right << std::setw(11) << "sigma3'" << std::setw(10) << "peak t" << std::setw(10) << "peak s"
                << std::setw(10) << "eps_pk%" << std::setw(10) << "E50" << std::setw(10) << "E_init" << std::setw(8)
                << "nu" << std::setw(8) << "intact" << std::setw(8) << "psi" << std::setw(8) << "time"
                << "\n"
                << std::setw(11) << "[MPa]" << std::setw(10) << "[MPa]" << std::setw(10) << "[MPa]" << std::setw(10)
                << "" << std::setw(10) << "[GPa]" << std::setw(10) << "[GPa]" << std::setw(8) << "" << std::setw(8)
                << "" << std::setw(8) << "[deg]" << std::setw(8) << "[s]"
                << "\n";
      for (const fit::CalibrationPath &p : cal.paths)
        {
          const auto &r = p.summary;
          std::cout << std::fixed << std::setprecision(3) << std::setw(11) << p.sigma3 / 1e6 << std::setw(10)
                    << r.peak_t / 1e6 << std::setw(10) << r.peak_s / 1e6 << std::setw(10) << 100 * r.strain_at_peak
                    << std::setw(10) << r.E50 / 1e9 << std::setw(10) << p.elastic.E / 1e9 << std::setw(8)
                    << p.elastic.nu << std::setw(8) << r.intact_at_peak << std::setprecision(1) << std::setw(8)
                    << r.psi_deg << std::setw(8) << p.wall_s << "\n";
        }
    }

    /// The fitted line and the surrogate on stdout (without --json).
    void print_surrogate(const CalibrationInputs &in, const macro::RveCalibration &cal)
    {
      const auto &line = cal.surrogate.line;
      const auto &f    = cal.surrogate;
      std::cout << std::defaultfloat << std::setprecision(4) << "\npeak t-s line (" << line.points
                << " points): c = " << line.c / 1e6 << " MPa (s.e. " << standard_error_text(line.c_standard_error, 1e-6)
                << "), phi = " << line.phi_deg << " deg (s.e. " << standard_error_text(line.phi_standard_error_deg, 1)
                << "), R^2 = " << std::setprecision(6) << line.r2 << std::setprecision(4) << ", max |residual| "
                << line.max_abs_residual / 1e6 << " MPa\nsurrogate: E = " << f.E / 1e9 << " GPa ("
                << in.settings.surrogate.modulus << "), nu = " << f.nu << ", c = " << line.c / 1e6
                << " MPa, phi = " << line.phi_deg << " deg, psi = " << f.psi_deg << " deg -> surrogate.prm\n"
                << "wall time " << std::setprecision(3) << cal.wall_s << " s (paths " << total_path_seconds(cal)
                << " s)\n\n";
    }

    nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

    /// summary.json.
    nlohmann::json calibration_summary(const CalibrationInputs &in, const macro::RveCalibration &cal)
    {
      const auto    &b       = in.material.rve.base;
      const auto    &set     = in.settings.path;
      const auto    &line    = cal.surrogate.line;
      const auto    &f       = cal.surrogate;
      nlohmann::json runs    = nlohmann::json::array();
      std::uint64_t  updates = 0;
      for (const fit::CalibrationPath &p : cal.paths)
        runs.push_back(path_json(p, f.plane_strain_factor)), updates += p.contact_updates;
      return {
          {"sigma3", in.sigma3s},
          {"sigma3_source", in.sigma3_source},
          {"rve", {{"particles", b.sample.particles}, {"seed", b.sample.seed}, {"S_MH", b.S_MH}}},
          {"settings",
           {{"max_strain", set.max_strain},
            {"strain_increment", set.increment},
            {"stop_after_peak", set.stop_after_peak},
            {"stop_window", set.stop_window},
            {"modulus", in.settings.surrogate.modulus},
            {"poisson_ratio", in.settings.surrogate.poisson_ratio},
            {"threads", in.settings.threads}}},
          {"paths", runs},
          {"fit",
           {{"c", line.c},
            {"phi", line.phi_deg},
            {"c_standard_error", number_or_null(line.c_standard_error)},
            {"phi_standard_error", number_or_null(line.phi_standard_error_deg)},
            {"r2", line.r2},
            {"rmse", line.rmse},
            {"max_abs_residual", line.max_abs_residual},
            {"points", line.points}}},
          {"surrogate",
           {{"E", f.E}, {"c", line.c}, {"phi", line.phi_deg}, {"poisson_ratio", f.nu}, {"dilatancy_angle", f.psi_deg}}},
          {"contact_updates", updates},
          {"path_time_s", total_path_seconds(cal)},
          {"wall_time_s", cal.wall_s},
          {"units", {{"stress", "Pa"}, {"E", "Pa"}, {"angles", "deg"}, {"strain", "- (compression positive)"}}},
          {"files", {"calibration.csv", "curves.csv", "surrogate.prm"}}};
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
    std::string                         sigma3_source;
    const std::vector<double>           sigma3s  = confining_stresses(prm, sigma3_source);
    const macro::RveCalibrationSettings settings = calibration_settings(prm);
    macro::MaterialSpec                 m;
    macro::read_rve_parameters(prm, m); // checks the RVE specification, names the bad key
    check_confinement(sigma3s, m.rve.base.contact.kn, sigma3_source, prm);
    const bool rank0 = ctx.mpi_rank == 0;
    if (rank0)
      std::cerr << "mhbs calibrate: " << sigma3s.size() << " biaxial paths on a " << m.rve.base.sample.particles
                << "-disk RVE, " << settings.threads << " thread(s)" << std::endl;
    const auto progress = [&](std::size_t, const fit::CalibrationPath &p) {
      if (rank0)
        print_path_line(p);
    };
    const macro::RveCalibration cal = macro::calibrate_rve(m.rve, sigma3s, settings, progress);
    const CalibrationInputs     in{m, sigma3s, sigma3_source, settings};
    if (rank0)
      {
        write_file_atomically(ctx.output->file("calibration.csv"), calibration_table(cal));
        write_file_atomically(ctx.output->file("curves.csv"), curves_csv(cal));
        write_file_atomically(ctx.output->file("surrogate.prm"), surrogate_prm(prm, in, cal));
        if (!ctx.json)
          print_paths(in, cal), print_surrogate(in, cal);
      }
    return calibration_summary(in, cal);
  }
} // namespace mhbs::app
