#include "macro/rve_calibration.h"

#include "macro/dem_rve_point.h"

#include "micro/input_error.h"

#include <chrono>
#include <cmath>
#include <exception>

namespace mhbs::macro
{
  namespace
  {
    using clock = std::chrono::steady_clock;
    double seconds_since(clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); }

    /// Independent paths: one thread each, every RVE serial, so the results do
    /// not depend on the thread count.
    std::vector<fit::CalibrationPath> run_paths(const micro::RveSpec &spec, const std::vector<double> &sigma3s,
                                                const RveCalibrationSettings &settings, const PathFinished &finished)
    {
      const long                        n = long(sigma3s.size());
      std::vector<fit::CalibrationPath> paths(sigma3s.size());
      std::vector<std::exception_ptr>   errors(sigma3s.size());
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(settings.threads)
#endif
      for (long i = 0; i < n; ++i)
        try
          {
            paths[i] = run_calibration_path(spec, sigma3s[i], settings.nu_zz, settings.path, settings.formation_stress);
            if (finished)
              {
#ifdef _OPENMP
#pragma omp critical(mhbs_calibrate_progress)
#endif
                finished(std::size_t(i), paths[i]);
              }
          }
        catch (...)
          {
            errors[i] = std::current_exception();
          }
      for (const auto &e : errors)
        if (e)
          std::rethrow_exception(e);
      return paths;
    }
  } // namespace

  fit::CalibrationPath run_calibration_path(const micro::RveSpec &spec, double sigma3, double nu_zz,
                                            const fit::PathSettings &set, const micro::Matrix2 &formation_stress)
  {
    fit::CalibrationPath path;
    const auto           t0     = clock::now();
    Mandel6              sigma0 = Mandel6::Zero();
    sigma0[0] = sigma0[1] = -sigma3, sigma0[2] = -2 * nu_zz * sigma3;
    const bool formed_elsewhere =
        spec.formation == micro::Formation::in_situ && formation_stress != micro::Matrix2::Zero();
    if (formed_elsewhere) // formed at the in-situ stress, then brought to the path's σ3'
      {
        Mandel6 sigma_f = Mandel6::Zero();
        sigma_f[0] = -formation_stress(0, 0), sigma_f[1] = -formation_stress(1, 1);
        sigma_f[2] = -nu_zz * formation_stress.trace(), sigma_f[5] = -std::sqrt(2.0) * formation_stress(0, 1);
        sigma0 = sigma_f;
      }
    micro::PeriodicRve rve = prepare_rve_at(spec, sigma0);
    if (formed_elsewhere && !consolidate_rve_to(rve, sigma3 * micro::Matrix2::Identity()))
      throw InputError("calibrate/sigma3", to_string_exact(sigma3),
                       "the RVE formed in situ cannot be brought to this confining stress within rve/max_relax_steps; "
                       "allowed: a confining stress the bonded RVE carries");
    path.beta = rve.beta(), path.S_MH = rve.S_MH();
    path.prepare_s = seconds_since(t0);
    fit::follow_biaxial_path(rve, sigma3, set, path);
    path.wall_s = seconds_since(t0);
    return path;
  }

  RveCalibration calibrate_rve(const micro::RveSpec &spec, const std::vector<double> &sigma3s,
                               const RveCalibrationSettings &settings, const PathFinished &finished)
  {
    const auto     t0 = clock::now();
    RveCalibration r;
    r.paths     = run_paths(spec, sigma3s, settings, finished);
    r.surrogate = fit::fit_surrogate(r.paths, settings.surrogate);
    r.wall_s    = seconds_since(t0);
    return r;
  }
} // namespace mhbs::macro
