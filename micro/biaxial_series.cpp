#include "micro/biaxial_series.h"

#include <chrono>
#include <cmath>

namespace mhbs::micro
{
  namespace
  {
    /// s of the curve point at the peak strain (0 if none is).
    double peak_s(const BiaxialResult &r)
    {
      double s = 0;
      for (const auto &c : r.curve)
        if (c.eps_a == r.axial_strain_at_peak)
          s = c.s;
      return s;
    }

    BiaxialSeriesRun shear_one(BiaxialTest &test, const BiaxialSpec &spec, const HydrateState &state, double sw,
                               double s3, const BiaxialSeriesCallbacks &cb)
    {
      const BiaxialSnapshot snapshot = [&](double e, const dem::DemSystem &sys) {
        if (cb.snapshot)
          cb.snapshot(sw, s3, e, sys);
      };
      BiaxialSeriesRun run;
      run.result     = test.shear({sw, state.T, state.rho}, s3, cb.progress, snapshot);
      run.sigma_w    = spec.bonded ? sw : std::nan(""); // host sand: no σw
      run.sigma3     = s3;
      run.peak_s     = peak_s(run.result);
      run.phi_secant = run.peak_s > 0 ? fit_secant_angle({run.peak_s}, {run.result.peak_t}) : std::nan("");
      return run;
    }

    /// t = s sin φ + c cos φ by least squares over σ3', per σw.
    std::vector<BiaxialSeriesLine> strength_lines(const std::vector<BiaxialSeriesRun> &runs, std::size_t n_sw,
                                                  std::size_t n_s3)
    {
      std::vector<BiaxialSeriesLine> lines;
      for (std::size_t a = 0; a < n_sw; ++a)
        {
          std::vector<double> s, t;
          for (std::size_t b = 0; b < n_s3; ++b)
            {
              const BiaxialSeriesRun &run = runs[a * n_s3 + b];
              s.push_back(run.peak_s), t.push_back(run.result.peak_t);
            }
          lines.push_back({runs[a * n_s3].sigma_w, fit_strength_line(s, t), fit_secant_angle(s, t)});
        }
      return lines;
    }
  } // namespace

  BiaxialSeries run_biaxial_series(const BiaxialSpec &spec, const HydrateState &state, std::vector<double> sigma_ws,
                                   const std::vector<double> &sigma3s, const BiaxialSeriesCallbacks &cb)
  {
    const auto  t0 = std::chrono::steady_clock::now();
    BiaxialTest test(spec);
    test.prepare(cb.progress);
    if (!spec.bonded)
      sigma_ws.resize(1);
    BiaxialSeries out;
    out.steps = test.preparation_steps(), out.contact_updates = test.preparation_contact_updates();
    const std::size_t count = sigma_ws.size() * sigma3s.size();
    for (double sw : sigma_ws)
      for (double s3 : sigma3s)
        {
          if (cb.run_started)
            cb.run_started(out.runs.size() + 1, count, sw, s3);
          out.runs.push_back(shear_one(test, spec, state, sw, s3, cb));
          if (cb.run_finished)
            cb.run_finished(out.runs.back());
          out.steps += out.runs.back().result.steps - test.preparation_steps();
          out.contact_updates += out.runs.back().result.contact_updates - test.preparation_contact_updates();
        }
    if (sigma3s.size() >= 2)
      out.lines = strength_lines(out.runs, sigma_ws.size(), sigma3s.size());
    out.beta        = out.runs.front().result.beta;
    out.psd         = dem::size_statistics(test.prepared().particles.r);
    out.width       = test.prepared().cell.walls.width();
    out.height      = test.prepared().cell.walls.height();
    out.e_p         = test.planar_void_ratio();
    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
} // namespace mhbs::micro
