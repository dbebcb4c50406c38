// Scatter of the periodic bonded RVE between realisations (seeds) and with size
// (not a test; issue 9 §1): the probed elastic tangent of the prepared RVE and
// the peak deviator of a biaxial stress path, so that a user can choose an RVE
// size knowing its cost and how representative it is.
//
// Each RVE (S_MH = 0.4, σw = 10 MPa, prepared at σ' = 1 MPa, the RveSpec
// defaults otherwise) gives its tangent (three Mandel strain probes of 1e-4),
// then takes mixed increments Δεyy (compression positive) with σxx held at
// σ3' = 1 MPa and σxy = 0 up to --max-strain; the peak is the largest
// q = σyy − σxx. Sizes from --large-from on use only the first --large-seeds
// seeds (cost).
//
//   rve_scatter [--sizes 400,1000,4000] [--seeds 1,2,3,4,5] [--large-from 4000]
//               [--large-seeds 2] [--increment 2.5e-4] [--max-strain 0.015]
#include "micro/rve.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using namespace mhbs::micro;

namespace
{
  std::vector<double> list(const char *a)
  {
    std::string t(a);
    for (char &c : t)
      c = c == ',' ? ' ' : c;
    std::istringstream  in(t);
    std::vector<double> v;
    for (double x; in >> x;)
      v.push_back(x);
    return v;
  }

  struct Sample
  {
    double C11 = 0, C22 = 0, C12 = 0, C33 = 0; // Mandel tangent entries [Pa]
    double q_peak = 0, eps_peak = 0;
    double prepare_s = 0, tangent_s = 0, ms_per_increment = 0, steps_per_increment = 0;
    double lateral_dev = 0; // max |σxx/σ3' − 1| over the path
  };

  /// Mean and sample standard deviation.
  void stats(const std::vector<double> &v, double &m, double &sd)
  {
    m = 0, sd = 0;
    for (double x : v)
      m += x;
    m /= v.size();
    for (double x : v)
      sd += (x - m) * (x - m);
    sd = v.size() > 1 ? std::sqrt(sd / (v.size() - 1)) : 0.0;
  }
} // namespace

int main(int argc, char **argv)
{
  std::vector<double> sizes{400, 1000, 4000}, seeds{1, 2, 3, 4, 5};
  double              large_from = 4000, large_seeds = 2, d_eps = 2.5e-4, max_strain = 0.015, sigma3 = 1e6;
  for (int a = 1; a + 1 < argc; a += 2)
    {
      const std::string k = argv[a];
      if (k == "--sizes")
        sizes = list(argv[a + 1]);
      else if (k == "--seeds")
        seeds = list(argv[a + 1]);
      else if (k == "--large-from")
        large_from = std::atof(argv[a + 1]);
      else if (k == "--large-seeds")
        large_seeds = std::atof(argv[a + 1]);
      else if (k == "--increment")
        d_eps = std::atof(argv[a + 1]);
      else if (k == "--max-strain")
        max_strain = std::atof(argv[a + 1]);
      else
        {
          std::fprintf(stderr, "unknown option %s\n", argv[a]);
          return 2;
        }
    }
  using clock = std::chrono::steady_clock;
  auto secs   = [](clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); };
  std::printf("# per RVE: Mandel tangent [GPa], peak q = syy - sxx [MPa] with sxx held at %.3g MPa\n", 1e-6 * sigma3);
  std::printf("%6s %5s %7s %7s %7s %7s %8s %8s %9s %9s %10s %9s %8s\n", "disks", "seed", "C11", "C22", "C12", "C33",
              "q_peak", "eps_pk%", "prep_s", "tangent_s", "ms/incr", "steps/in", "lat_dev");
  struct Row
  {
    double              size;
    std::vector<Sample> samples;
  };
  std::vector<Row> rows;
  for (double n : sizes)
    {
      Row               row{n, {}};
      const std::size_t ns =
          n >= large_from ? std::min<std::size_t>(seeds.size(), std::size_t(large_seeds)) : seeds.size();
      for (std::size_t si = 0; si < ns; ++si)
        {
          RveSpec s;
          s.base.sample.particles = static_cast<long>(n);
          s.base.sample.seed      = static_cast<std::uint64_t>(seeds[si]);
          s.test_state            = {10e6, 1.0, 900.0};
          s.sigma                 = sigma3;
          s.formation             = Formation::laboratory; // the formation of the recorded tables
          PeriodicRve rve(s);
          Sample      r;
          auto        t0 = clock::now();
          rve.prepare();
          r.prepare_s      = secs(t0);
          t0               = clock::now();
          const Tangent3 C = rve.tangent();
          r.tangent_s      = secs(t0);
          r.C11 = C(0, 0), r.C22 = C(1, 1), r.C12 = 0.5 * (C(0, 1) + C(1, 0)), r.C33 = C(2, 2);
          const int incs  = static_cast<int>(std::lround(max_strain / d_eps));
          double    steps = 0;
          t0              = clock::now();
          for (int k = 1; k <= incs; ++k)
            {
              const Matrix2 sig = rve.apply_mixed_increment(d_eps, sigma3);
              const double  q   = sig(1, 1) - sig(0, 0);
              steps += rve.last_increment().loading_steps + rve.last_increment().relax_steps;
              r.lateral_dev = std::max(r.lateral_dev, std::abs(sig(0, 0) / sigma3 - 1));
              if (q > r.q_peak)
                r.q_peak = q, r.eps_peak = k * d_eps;
            }
          r.ms_per_increment    = 1e3 * secs(t0) / incs;
          r.steps_per_increment = steps / incs;
          std::printf("%6.0f %5.0f %7.3f %7.3f %7.3f %7.3f %8.3f %8.3f %9.2f %9.2f %10.1f %9.0f %8.1e\n", n, seeds[si],
                      1e-9 * r.C11, 1e-9 * r.C22, 1e-9 * r.C12, 1e-9 * r.C33, 1e-6 * r.q_peak, 100 * r.eps_peak,
                      r.prepare_s, r.tangent_s, r.ms_per_increment, r.steps_per_increment, r.lateral_dev);
          std::fflush(stdout);
          row.samples.push_back(r);
        }
      rows.push_back(row);
    }
  std::printf(
      "\n| disks | seeds | C11 [GPa] | C22 [GPa] | C12 [GPa] | C33 [GPa] | peak q [MPa] | strain at peak [%%] | "
      "prepare [s] | tangent [s] | ms/increment |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row &row : rows)
    {
      auto col = [&](auto f, double scale) {
        std::vector<double> v;
        for (const Sample &s : row.samples)
          v.push_back(f(s) * scale);
        double m, sd;
        stats(v, m, sd);
        char b[64];
        if (v.size() > 1)
          std::snprintf(b, sizeof b, "%.3g ± %.2g (%.1f %%)", m, sd, 100 * sd / std::abs(m));
        else
          std::snprintf(b, sizeof b, "%.3g", m);
        return std::string(b);
      };
      auto cost = [&](auto f) {
        std::vector<double> v;
        for (const Sample &s : row.samples)
          v.push_back(f(s));
        double m, sd;
        stats(v, m, sd);
        char b[32];
        std::snprintf(b, sizeof b, "%.3g", m);
        return std::string(b);
      };
      std::printf("| %.0f | %zu | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", row.size, row.samples.size(),
                  col([](const Sample &s) { return s.C11; }, 1e-9).c_str(),
                  col([](const Sample &s) { return s.C22; }, 1e-9).c_str(),
                  col([](const Sample &s) { return s.C12; }, 1e-9).c_str(),
                  col([](const Sample &s) { return s.C33; }, 1e-9).c_str(),
                  col([](const Sample &s) { return s.q_peak; }, 1e-6).c_str(),
                  col([](const Sample &s) { return s.eps_peak; }, 100).c_str(),
                  cost([](const Sample &s) { return s.prepare_s; }).c_str(),
                  cost([](const Sample &s) { return s.tangent_s; }).c_str(),
                  cost([](const Sample &s) { return s.ms_per_increment; }).c_str());
    }
}
