// Cost of the periodic bonded RVE as a material point (not a test): one strain
// increment (loading at the spec's strain rate + relaxation to the
// unbalanced-force tolerance) and one probed tangent, for several sizes.
//
//   rve_increment [--sizes 300,1000,4000] [--increments 5]
//
// Each RVE is prepared (periodic radius expansion, 0.2 MPa, bonding at σw = 4 MPa
// with S_MH = 0.4, consolidation to 1 MPa), then takes `increments` axial
// compression increments of 1e-4 (compression positive) with lateral 0; prints
// the mean steps, contact updates and wall time per increment and per tangent, and
// the contact updates per second of wall time and of CPU time (upd/cpu-s: robust
// on a core shared with other jobs) of the increments — everything the RVE does
// per step (the run, the relaxation checks, the stress) included.
#include "micro/rve.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <sstream>
#include <string>
#include <vector>

using namespace mhbs::micro;

int main(int argc, char **argv)
{
  std::vector<long> sizes{300, 1000, 4000};
  int               increments = 5;
  for (int a = 1; a + 1 < argc; a += 2)
    {
      if (!std::strcmp(argv[a], "--sizes"))
        {
          sizes.clear();
          std::string t(argv[a + 1]);
          for (char &c : t)
            c = c == ',' ? ' ' : c;
          std::istringstream in(t);
          for (long x; in >> x;)
            sizes.push_back(x);
        }
      else if (!std::strcmp(argv[a], "--increments"))
        increments = std::atoi(argv[a + 1]);
    }
  using clock = std::chrono::steady_clock;
  auto secs   = [](clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); };
  // CPU time of the process: the time it ran on a core shared with other jobs.
  auto cpu_seconds = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
  };
  std::printf("%8s %7s %10s %12s %12s %14s %10s %11s %11s %10s %12s\n", "disks", "bonds", "prepare_s", "steps/incr",
              "relax/incr", "updates/incr", "ms/incr", "upd/s", "upd/cpu-s", "I", "ms/tangent");
  for (long n : sizes)
    {
      RveSpec s;
      s.formation             = Formation::laboratory; // the formation of the recorded tables
      s.base.sample.particles = n;
      PeriodicRve rve(s);
      auto        t0 = clock::now();
      rve.prepare();
      const double prep  = secs(t0);
      double       steps = 0, relax = 0, updates = 0, I = 0;
      Matrix2      e  = Matrix2::Zero();
      e(1, 1)         = 1e-4;
      t0              = clock::now();
      const double c0 = cpu_seconds();
      for (int k = 0; k < increments; ++k)
        {
          rve.apply_strain_increment(e);
          const auto &c = rve.last_increment();
          steps += c.loading_steps + c.relax_steps, relax += c.relax_steps, updates += c.contact_updates;
          I = c.inertial_number;
        }
      const double per = secs(t0) / increments, cpu = (cpu_seconds() - c0) / increments;
      t0 = clock::now();
      rve.tangent();
      const double tan = secs(t0);
      std::printf("%8ld %7zu %10.2f %12.0f %12.0f %14.3g %10.2f %11.3e %11.3e %10.2e %12.1f\n", n,
                  rve.system().bonds.size(), prep, steps / increments, relax / increments, updates / increments,
                  1e3 * per, updates / increments / per, updates / increments / cpu, I, 1e3 * tan);
    }
}
