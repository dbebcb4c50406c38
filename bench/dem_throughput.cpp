// End-to-end timing of the DEM engine (not a test): contact updates per second
// (one evaluation of one interacting pair's contact or bond law) and time per
// step, for several sample sizes, workloads and thread counts.
//
//   dem_throughput [--sizes 400,2000,10000,50000] [--modes bonded,unbonded,periodic]
//                  [--threads 1,2,1x2] [--steps 1000] [--repeat 3] [--reorder 0,1,-1]
//                  [--series 1] [--between 'peer command, %n = disks'] [--skin f] [--aspect a]
//
// Workloads (the paper's PSD, 6–9 mm disks, kn = 1e9, ks = 5e8 N/m², μ = 0.5, local
// damping 0.7, dt = 0.5 √(m/k)_min):
//   bonded    walled sample consolidated to 0.2 MPa and bonded (S_MH = 0.4), σw switched
//             to 10 MPa, consolidated to 1 MPa, sheared by the platens at ε̇ = 1/s with
//             servo lateral walls (the biaxial test's loop: servo_walls + step);
//   unbonded  the same without bonds (the host sand);
//   periodic  unbonded, in a periodic cell consolidated to 1 MPa, then constant-volume
//             simple shear L01 = γ̇ with γ̇ dt = 1e-5 per step — the workload of
//             ../shared/peers/lammps/bench.in (LAMMPS: erate 10/s × dt 1e-6 s).
// `--reorder k`: the disks renumbered along the Morton curve at every k-th
// neighbour rebuild (reorder_interval = k; 0: never); -1: once, before the warm-up.
// `--skin f` sets the Verlet skin to f × the smallest radius (default: the
// engine's own, 0.1); the walled workloads' forces do not depend on it, only
// how often the list is rebuilt and how many candidate pairs it holds.
// `--aspect a`: the periodic cell's height / width (default 1; e.g. 25 at 50k
// gives rows as wide as a 2k square's, to tell the row width from the working set).
// Prints one line per (mode, size, threads) with the best and median of the repeats
// (every repeat starts from a copy of the same prepared state), and the best rate
// per second of process CPU time (upd/cpu-s: with one thread, the rate while it
// ran — robust on a core shared with other jobs; with two, the rate per core),
// and a hash of the final state (state_hash(); `*`: the repeats or copies
// differed), to check that a build or a thread count leaves the bits alone.
// `--threads 1x2` runs two one-thread copies at once (two std::threads, each its
// own system) and prints their summed rates: what the two cores give on
// independent work, so 2 × (two threads) / (1x2) is the two-thread speed-up on
// two cores of equal speed — a figure the cores' own speed difference (up to
// 1.5× on the shared hosts) and the core a one-thread run lands on do not move.
// Each size is prepared once; `--series k` times every workload k times, and
// `--between CMD` runs CMD (a peer's timed run, "%n" replaced by the disks)
// before each series, on the same pinned core: bench/side_by_side.sh uses it to
// interleave LAMMPS and this engine, so that their ratio comes from one series.
#include "micro/biaxial_test.h"
#include "micro/consolidation.h"
#include "micro/dem/sample.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace mhbs::micro;

namespace
{
  std::vector<std::string> words(const char *s)
  {
    std::vector<std::string> v;
    std::string              t(s);
    for (char &c : t)
      if (c == ',')
        c = ' ';
    std::istringstream in(t);
    std::string        x;
    while (in >> x)
      v.push_back(x);
    return v;
  }
  std::vector<long> list(const char *s)
  {
    std::vector<long> v;
    for (const auto &w : words(s))
      v.push_back(std::atol(w.c_str()));
    return v;
  }

  using clock_type = std::chrono::steady_clock;
  double since(clock_type::time_point t0) { return std::chrono::duration<double>(clock_type::now() - t0).count(); }
  /// CPU time of the process [s]: on a core shared with other jobs, the time this
  /// process actually ran (one thread: the wall time without the time slices of others).
  double cpu_seconds()
  {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
  }

  double skin_factor     = 0;   // --skin: Verlet skin / smallest radius (0: the engine's default)
  double periodic_aspect = 1.0; // --aspect: the periodic cell's height / width

  struct Series
  {
    std::vector<double> rate, per_step, cpu_rate;
    std::uint64_t       updates = 0, rebuilds = 0;
    std::uint64_t       state = 0;    ///< state_hash() after the timed steps
    bool                same  = true; ///< every repeat (and copy) ended in that state
  };

  /// FNV-1a over the bits of every disk's position, velocity, spin and force
  /// after the timed steps: equal hashes mean bitwise equal runs, so an
  /// optimisation that must not change results is checked on the timed workload
  /// itself (against another build, another thread count, another repeat).
  template <class Sys>
  std::uint64_t state_hash(const Sys &sys)
  {
    std::uint64_t h = 1469598103934665603ull;
    const auto   &p = sys.particles;
    for (const std::vector<double> *a : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque})
      for (const double v : *a)
        {
          std::uint64_t b;
          std::memcpy(&b, &v, sizeof b);
          for (int k = 0; k < 8; ++k, b >>= 8)
            h = (h ^ (b & 0xffu)) * 1099511628211ull;
        }
    return h;
  }

  /// Times `steps` steps of copies of `base`, `repeat` times; `control(sys)` runs
  /// before each step (the servo of the walled workloads).
  template <class Sys, class Control>
  Series time_runs(const Sys &base, int threads, long steps, long repeat, long reorder, Control &&control)
  {
    Series s;
    for (long r = 0; r < repeat; ++r)
      {
        Sys sys              = base;
        sys.schedule.threads = threads;
        sys.reorder_interval = reorder > 0 ? int(reorder) : 0;
        if (reorder == -1)
          {
            double rmax = 0;
            for (const double r : sys.particles.r)
              rmax = std::max(rmax, r);
            sys.permute(sys.spatial_order(2 * rmax + sys.skin));
          }
        if (skin_factor > 0)
          {
            sys.skin = skin_factor * *std::min_element(sys.particles.r.begin(), sys.particles.r.end());
            sys.refresh();
          }
        sys.run(50); // warm-up: first rebuild, caches
        const std::uint64_t u0 = sys.contact_updates, b0 = sys.rebuilds;
        const auto          a  = clock_type::now();
        const double        c0 = cpu_seconds();
        for (long k = 0; k < steps; ++k)
          {
            control(sys);
            sys.step();
          }
        const double t = since(a), c = cpu_seconds() - c0;
        s.updates  = sys.contact_updates - u0;
        s.rebuilds = sys.rebuilds - b0;
        s.rate.push_back(s.updates / t);
        s.per_step.push_back(t / steps);
        s.cpu_rate.push_back(s.updates / c);
        const std::uint64_t h = state_hash(sys);
        s.same                = s.same && (r == 0 || h == s.state);
        s.state               = h;
      }
    std::sort(s.cpu_rate.begin(), s.cpu_rate.end());
    std::sort(s.rate.begin(), s.rate.end());
    std::sort(s.per_step.begin(), s.per_step.end());
    return s;
  }

  /// A --threads entry: `threads` per system, `copies` systems timed at once.
  struct Threads
  {
    int         threads = 1, copies = 1;
    std::string name() const
    {
      return copies > 1 ? std::to_string(threads) + "x" + std::to_string(copies) : std::to_string(threads);
    }
  };

  void print(const char *mode, long series, long n, const Threads &th, long reorder, std::size_t bonds,
             std::size_t pairs, double phi, long steps, const Series &s, double prep)
  {
    char state[24];
    std::snprintf(state, sizeof state, "%016llx%s", static_cast<unsigned long long>(s.state), s.same ? "" : "*");
    std::printf("%-9s %3ld %7ld %3s %3ld %7zu %8zu %6.4f %9.0f %6llu %11.3e %11.3e %11.3e %11.3e %8.1f %17s\n", mode,
                series, n, th.name().c_str(), reorder, bonds, pairs, phi, double(s.updates) / steps,
                static_cast<unsigned long long>(s.rebuilds), s.rate.back(), s.rate[s.rate.size() / 2],
                s.cpu_rate.back(), s.per_step.front(), prep, state);
    std::fflush(stdout);
  }

  BiaxialSpec walled_spec(long n, bool bonded)
  {
    BiaxialSpec spec;
    spec.sample.particles                 = static_cast<std::size_t>(n);
    spec.bonded                           = bonded;
    spec.max_equilibrium_steps            = 20000; // enough for a representative packing
    spec.accept_unconverged_consolidation = true;  // the packing, not its stress, is what is timed
    spec.ufr_tolerance                    = 0.05;
    spec.stress_tolerance                 = 0.02;
    return spec;
  }
  /// One prepared workload: its name, sizes of what is timed, and how to time it.
  struct Workload
  {
    std::string                                  mode;
    std::size_t                                  bonds = 0, pairs = 0;
    double                                       phi = 0, prep = 0;
    std::function<Series(int, long, long, long)> time; // (threads, steps, repeat, reorder)
  };

  Workload walled_workload(long n, bool bonded)
  {
    const auto  t0   = clock_type::now();
    BiaxialSpec spec = walled_spec(n, bonded);
    BiaxialTest test(spec);
    test.prepare();
    auto base = std::make_shared<dem::DemSystem>(test.prepared());
    if (bonded) // σw switch to 10 MPa
      {
        const auto h = checked_hydrate_properties({10e6, 1.0, 900.0});
        for (std::size_t k = 0; k < base->bonds.size(); ++k)
          base->bonds.params[k] =
              bond_parameters(bond_geometry(base->particles.r[base->bonds.i[k]], base->particles.r[base->bonds.j[k]],
                                            test.beta(), base->bonds.t0[k]),
                              h);
        base->dt = base->critical_time_step(spec.dt_safety);
      }
    consolidate(*base, 1e6, 1e6, spec.servo_gain, 0.02, 0.05, 5000);
    const double v                         = 1.0 * base->cell.walls.height();
    base->cell.walls.vel[dem::wall_bottom] = 0.5 * v, base->cell.walls.vel[dem::wall_top] = -0.5 * v;
    Workload w;
    w.mode  = bonded ? "bonded" : "unbonded";
    w.bonds = base->bonds.size(), w.pairs = base->pairs.size();
    w.phi             = dem::solid_area(base->particles) / base->cell.area();
    const double gain = spec.servo_gain;
    w.time            = [base, gain](int th, long steps, long repeat, long ro) {
      return time_runs(*base, th, steps, repeat, ro,
                                  [gain](dem::DemSystem &sys) { servo_walls(sys, true, 1e6, gain); });
    };
    w.prep = since(t0);
    return w;
  }

  Workload periodic_workload(long n)
  {
    const auto t0    = clock_type::now();
    auto       base  = std::make_shared<dem::PeriodicSystem>();
    base->contact.mu = 0.1; // generation friction, as the walled samples
    base->damping    = 0.7;
    dem::SampleSpec ss;
    ss.particles = static_cast<std::size_t>(n);
    ss.aspect    = periodic_aspect;
    {
      dem::PeriodicSystem probe;
      probe.contact = base->contact;
      probe.particles.add(0, 0, 0.5 * ss.psd.diameters.front(), ss.density);
      base->dt = probe.critical_time_step(0.5);
    }
    dem::generate_periodic_sample(*base, ss);
    consolidate_cell(*base, 0.2e6, 0.5, 1.0, 0.02, 0.05, 20000);
    base->contact.mu = 0.5;
    consolidate_cell(*base, 1e6, 0.5, 1.0, 0.02, 0.05, 10000);
    const double rate  = 1e-5 / base->dt; // shear strain 1e-5 per step, as LAMMPS's bench.in
    base->cell.L[0][0] = base->cell.L[1][1] = base->cell.L[1][0] = 0.0;
    base->cell.L[0][1]                                           = rate;
    Workload w;
    w.mode  = "periodic";
    w.pairs = base->pairs.size();
    w.phi   = dem::solid_area(base->particles) / base->cell.area();
    w.time  = [base](int th, long steps, long repeat, long ro) {
      return time_runs(*base, th, steps, repeat, ro, [](dem::PeriodicSystem &) {});
    };
    w.prep = since(t0);
    return w;
  }

  /// `th.copies` runs of `w` at once, each on its own std::thread: the summed rates
  /// (best with best, median with median), the slowest copy's time per step.
  Series time_copies(const Workload &w, const Threads &th, long steps, long repeat, long reorder)
  {
    if (th.copies == 1)
      return w.time(th.threads, steps, repeat, reorder);
    std::vector<Series>      runs(th.copies);
    std::vector<std::thread> pool;
    for (int c = 0; c < th.copies; ++c)
      pool.emplace_back([&, c] { runs[c] = w.time(th.threads, steps, repeat, reorder); });
    for (auto &t : pool)
      t.join();
    Series sum = runs[0];
    for (int c = 1; c < th.copies; ++c)
      {
        for (std::size_t r = 0; r < sum.rate.size(); ++r)
          {
            sum.rate[r] += runs[c].rate[r], sum.cpu_rate[r] += runs[c].cpu_rate[r];
            sum.per_step[r] = std::max(sum.per_step[r], runs[c].per_step[r]);
          }
        sum.updates += runs[c].updates; // once per copy (it was added once per repeat)
        sum.same = sum.same && runs[c].same && runs[c].state == sum.state;
      }
    return sum;
  }

  /// `cmd` with every "%n" replaced by the number of disks.
  std::string with_size(std::string cmd, long n)
  {
    for (std::size_t p; (p = cmd.find("%n")) != std::string::npos;)
      cmd.replace(p, 2, std::to_string(n));
    return cmd;
  }
} // namespace

int main(int argc, char **argv)
{
  std::vector<long>        sizes   = {400, 2000, 10000, 50000};
  std::vector<Threads>     threads = {{1, 1}, {2, 1}};
  std::vector<std::string> modes   = {"bonded", "unbonded", "periodic"};
  long                     steps = 1000, repeat = 3, series = 1;
  std::vector<long>        reorders = {0};
  std::string              between; // a peer's run, interleaved before every series
  const auto               usage = [&] {
    std::fprintf(stderr,
                               "usage: %s [--sizes a,b] [--modes bonded,unbonded,periodic] [--threads 1,2,1x2] [--steps n] "
                                             "[--repeat n] [--series n] [--between 'command, %%n = disks'] [--reorder 0,1,-1] [--skin f] "
                                             "[--aspect a]\n",
                               argv[0]);
    return 2;
  };
  for (int i = 1; i < argc; i += 2)
    {
      const std::string a = argv[i];
      if (i + 1 >= argc) // an option without its value (e.g. --help) must not run the defaults
        return usage();
      if (a == "--sizes")
        sizes = list(argv[i + 1]);
      else if (a == "--threads")
        {
          threads.clear();
          for (const auto &t : words(argv[i + 1]))
            {
              Threads    th;
              const auto x = t.find('x');
              th.threads   = std::atoi(t.substr(0, x).c_str());
              th.copies    = x == std::string::npos ? 1 : std::atoi(t.substr(x + 1).c_str());
              if (th.threads < 1 || th.copies < 1)
                {
                  std::fprintf(stderr, "--threads '%s': allowed: N (threads) or NxC (C copies of N threads)\n",
                               t.c_str());
                  return 2;
                }
              threads.push_back(th);
            }
        }
      else if (a == "--modes")
        modes = words(argv[i + 1]);
      else if (a == "--steps")
        steps = std::atol(argv[i + 1]);
      else if (a == "--repeat")
        repeat = std::atol(argv[i + 1]);
      else if (a == "--series")
        series = std::atol(argv[i + 1]);
      else if (a == "--between")
        between = argv[i + 1];
      else if (a == "--reorder")
        reorders = list(argv[i + 1]);
      else if (a == "--skin")
        skin_factor = std::atof(argv[i + 1]);
      else if (a == "--aspect")
        {
          periodic_aspect = std::atof(argv[i + 1]);
          if (!(periodic_aspect >= 0.05 && periodic_aspect <= 100))
            {
              std::fprintf(stderr, "--aspect '%s': allowed: 0.05 to 100 (the periodic cell's height / width)\n",
                           argv[i + 1]);
              return 2;
            }
        }
      else
        return usage();
    }
  for (const std::string &mode : modes)
    if (mode != "bonded" && mode != "unbonded" && mode != "periodic")
      {
        std::fprintf(stderr, "unknown mode '%s' (allowed: bonded, unbonded, periodic)\n", mode.c_str());
        return 2;
      }
  std::printf("%-9s %3s %7s %3s %3s %7s %8s %6s %9s %6s %11s %11s %11s %11s %8s %17s\n", "mode", "ser", "disks", "thr",
              "ord", "bonds", "pairs", "phi", "upd/step", "rebld", "best upd/s", "med upd/s", "upd/cpu-s",
              "best s/step", "prep[s]", "state");
  for (long n : sizes)
    {
      // Prepared once per size; the series interleave the peer's run (--between)
      // with every workload's repeats, so ratios come from the same minutes.
      std::vector<Workload> work;
      for (const std::string &mode : modes)
        work.push_back(mode == "periodic" ? periodic_workload(n) : walled_workload(n, mode == "bonded"));
      for (long s = 0; s < series; ++s)
        {
          if (!between.empty())
            {
              std::fflush(stdout);
              if (std::system(with_size(between, n).c_str()) != 0)
                {
                  std::fprintf(stderr, "the --between command failed: %s\n", with_size(between, n).c_str());
                  return 2;
                }
            }
          for (const Workload &w : work)
            for (long ro : reorders)
              for (const Threads &th : threads)
                print(w.mode.c_str(), s, n, th, ro, w.bonds, w.pairs, w.phi, steps,
                      time_copies(w, th, steps, repeat, ro), w.prep);
        }
    }
  return 0;
}
