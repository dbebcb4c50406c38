// End-to-end timing of the DEM engine on bonded samples (not a test):
// contact updates per second (one evaluation of one interacting pair's contact or
// bond law) and time per step, for several sample sizes and thread counts.
//
//   dem_throughput [--sizes 2000,10000,50000] [--threads 1,2] [--steps 2000] [--repeat 3]
//
// Each sample is generated, consolidated to 0.2 MPa and bonded (S_MH = 0.4,
// σw = 10 MPa), then sheared by the platens at ε̇ = 1/s with servo lateral walls —
// the workload of a biaxial test. Prints one line per (size, threads) with the
// best and median of the repeats.
#include "micro/biaxial_test.h"
#include "micro/consolidation.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

using namespace mhbs::micro;

namespace
{
  std::vector<long> list(const char *s)
  {
    std::vector<long> v;
    std::string       t(s);
    for (char &c : t)
      if (c == ',')
        c = ' ';
    std::istringstream in(t);
    long               x;
    while (in >> x)
      v.push_back(x);
    return v;
  }
} // namespace

int main(int argc, char **argv)
{
  std::vector<long> sizes = {2000, 10000, 50000}, threads = {1, 2};
  long              steps = 2000, repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2)
    {
      const std::string a = argv[i];
      if (a == "--sizes")
        sizes = list(argv[i + 1]);
      else if (a == "--threads")
        threads = list(argv[i + 1]);
      else if (a == "--steps")
        steps = std::atol(argv[i + 1]);
      else if (a == "--repeat")
        repeat = std::atol(argv[i + 1]);
      else
        {
          std::fprintf(stderr, "usage: %s [--sizes a,b] [--threads a,b] [--steps n] [--repeat n]\n", argv[0]);
          return 2;
        }
    }
  std::printf("%8s %7s %8s %9s %9s %12s %12s %12s %10s\n", "disks", "threads", "bonds", "pairs", "updates/st",
              "best upd/s", "median upd/s", "best s/step", "prep [s]");
  for (long n : sizes)
    {
      BiaxialSpec spec;
      spec.sample.particles      = static_cast<std::size_t>(n);
      spec.max_equilibrium_steps = 20000; // enough for a representative packing
      spec.ufr_tolerance         = 0.05;
      spec.stress_tolerance      = 0.02;
      const auto  t0             = std::chrono::steady_clock::now();
      BiaxialTest test(spec);
      test.prepare();
      const double   prep = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      dem::DemSystem base = test.prepared();
      // σw switch to 10 MPa and a short isotropic step to 1 MPa.
      const auto h = checked_hydrate_properties({10e6, 1.0, 900.0});
      for (std::size_t k = 0; k < base.bonds.size(); ++k)
        base.bonds.params[k] =
            bond_parameters(bond_geometry(base.particles.r[base.bonds.i[k]], base.particles.r[base.bonds.j[k]],
                                          test.beta(), base.bonds.t0[k]),
                            h);
      base.dt = base.critical_time_step(spec.dt_safety);
      consolidate(base, 1e6, 1e6, spec.servo_gain, 0.02, 0.05, 5000);
      const double v                        = 1.0 * base.cell.walls.height();
      base.cell.walls.vel[dem::wall_bottom] = 0.5 * v, base.cell.walls.vel[dem::wall_top] = -0.5 * v;
      for (long th : threads)
        {
          std::vector<double> rate, per_step;
          std::uint64_t       upd = 0;
          for (long r = 0; r < repeat; ++r)
            {
              dem::DemSystem sys = base;
              sys.threads        = static_cast<int>(th);
              sys.run(50); // warm-up: first rebuild, caches
              const std::uint64_t u0 = sys.contact_updates;
              const auto          a  = std::chrono::steady_clock::now();
              for (long s = 0; s < steps; ++s)
                {
                  servo_walls(sys, true, 1e6, spec.servo_gain);
                  sys.step();
                }
              const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
              upd            = sys.contact_updates - u0;
              rate.push_back(upd / t);
              per_step.push_back(t / steps);
            }
          std::sort(rate.begin(), rate.end());
          std::sort(per_step.begin(), per_step.end());
          std::printf("%8ld %7ld %8zu %9zu %9.0f %12.3e %12.3e %12.3e %10.1f\n", n, th, base.bonds.size(),
                      base.pairs.size(), double(upd) / steps, rate.back(), rate[rate.size() / 2], per_step.front(),
                      prep);
          std::fflush(stdout);
        }
    }
  return 0;
}
