#include "micro/dem/sample.h"

#include "micro/dem/rng.h"
#include "micro/input_error.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <string>

namespace mhbs::micro::dem
{
  SizeDistribution SizeDistribution::paper()
  {
    // Mass passing at the 10 sizes, d in mm: linear through (6.0, 9 %),
    // (7.6, 50 %), (9.0, 100 %). Interpolated between sizes (size_statistics)
    // this gives d10 = 6.04, d50 = 7.58, d60 = 7.88 mm, Cu = 1.30.
    auto P = [](double d) { return d <= 7.6 ? 0.09 + 0.41 * (d - 6.0) / 1.6 : 0.5 + 0.5 * (d - 7.6) / 1.4; };
    SizeDistribution s;
    const int        n    = 10;
    double           prev = 0;
    for (int k = 0; k < n; ++k)
      {
        const double d = 6.0 + 3.0 * k / (n - 1);
        s.diameters.push_back(d * 1e-3);
        s.mass_fractions.push_back(P(d) - prev);
        prev = P(d);
      }
    return s;
  }

  SizeStatistics size_statistics(const std::vector<double> &radii)
  {
    std::vector<double> d(radii.size());
    for (std::size_t k = 0; k < d.size(); ++k)
      d[k] = 2 * radii[k];
    std::sort(d.begin(), d.end());
    // Distinct sizes and the area passing each.
    std::vector<double> size, passing;
    double              total = 0;
    for (double v : d)
      total += v * v;
    double acc = 0;
    for (std::size_t k = 0; k < d.size(); ++k)
      {
        acc += d[k] * d[k];
        if (k + 1 == d.size() || d[k + 1] != d[k])
          size.push_back(d[k]), passing.push_back(acc / total);
      }
    auto quantile = [&](double q) {
      // Linear between (size_k, passing_k); below the first size, between
      // (first size − half spacing, 0) and the first point.
      const double h  = size.size() > 1 ? 0.5 * (size[1] - size[0]) : 0.0;
      double       x0 = size[0] - h, y0 = 0;
      for (std::size_t k = 0; k < size.size(); ++k)
        {
          if (passing[k] >= q)
            return x0 + (size[k] - x0) * (q - y0) / std::max(passing[k] - y0, 1e-300);
          x0 = size[k], y0 = passing[k];
        }
      return size.back();
    };
    SizeStatistics s;
    s.d10 = quantile(0.1), s.d50 = quantile(0.5), s.d60 = quantile(0.6);
    s.Cu = s.d60 / s.d10;
    return s;
  }

  double solid_area(const Particles &p)
  {
    double a = 0;
    for (double r : p.r)
      a += M_PI * r * r;
    return a;
  }

  namespace
  {
    /// The radii of spec.particles disks in the number fractions of the PSD
    /// (∝ mass fraction / d², counts by largest remainder), shuffled by `rng`.
    std::vector<double> shuffled_radii(const SampleSpec &spec, Rng &rng)
    {
      const std::size_t   N   = spec.particles;
      const auto         &psd = spec.psd;
      std::vector<double> w(psd.diameters.size());
      for (std::size_t k = 0; k < w.size(); ++k)
        w[k] = psd.mass_fractions[k] / (psd.diameters[k] * psd.diameters[k]);
      const double                                wsum = std::accumulate(w.begin(), w.end(), 0.0);
      std::vector<std::size_t>                    count(w.size());
      std::vector<std::pair<double, std::size_t>> rem;
      std::size_t                                 assigned = 0;
      for (std::size_t k = 0; k < w.size(); ++k)
        {
          const double exact = N * w[k] / wsum;
          count[k]           = static_cast<std::size_t>(exact);
          assigned += count[k];
          rem.push_back({-(exact - count[k]), k});
        }
      std::sort(rem.begin(), rem.end());
      for (std::size_t k = 0; assigned < N; ++k, ++assigned)
        ++count[rem[k % rem.size()].second];
      std::vector<double> radii;
      for (std::size_t k = 0; k < w.size(); ++k)
        radii.insert(radii.end(), count[k], 0.5 * psd.diameters[k]);
      for (std::size_t k = radii.size(); k > 1; --k) // Fisher–Yates
        std::swap(radii[k - 1], radii[rng.below(k)]);
      return radii;
    }

    /// The shared generation of generate_sample() and generate_periodic_sample():
    /// `fresh` carries the engine settings; place(fresh, W, H) sets up the boundary
    /// (walls or cell) of the W × H box.
    template <class Sys, class Place>
    void expand_radii(Sys &sys, const SampleSpec &spec, std::uint64_t growth_steps, Place &&place,
                      const std::function<void(double)> &progress = {})
    {
      Rng                       rng(spec.seed);
      const std::size_t         N     = spec.particles;
      const auto               &psd   = spec.psd;
      const std::vector<double> radii = shuffled_radii(spec, rng);

      double As = 0, rmax = 0;
      for (double r : radii)
        As += M_PI * r * r, rmax = std::max(rmax, r);
      const double A = As / (1.0 - spec.porosity);
      const double W = std::sqrt(A / spec.aspect), H = spec.aspect * W;
      const long   nx = std::max(1L, std::lround(std::sqrt(double(N) / spec.aspect)));
      const long   ny = static_cast<long>((N + nx - 1) / nx);
      const double sx = W / nx, sy = H / ny;
      const double r0 = std::min(1.0, 0.98 * 0.5 * std::min(sx, sy) / rmax); // initial radius scale

      Sys fresh;
      fresh.contact = sys.contact, fresh.damping = sys.damping, fresh.schedule.threads = sys.schedule.threads;
      fresh.schedule.parallel_min_items = sys.schedule.parallel_min_items;
      place(fresh, W, H);
      for (std::size_t k = 0; k < N; ++k)
        {
          const long   cx = static_cast<long>(k) % nx, cy = static_cast<long>(k) / nx;
          const double rr = r0 * radii[k];
          const double jx = 0.5 * sx - rr, jy = 0.5 * sy - rr;
          fresh.particles.add((cx + 0.5) * sx + rng.uniform(-jx, jx), (cy + 0.5) * sy + rng.uniform(-jy, jy), radii[k],
                              spec.density);
        }
      // Spatial order by grid row (already row-major) keeps neighbours close in memory.
      sys      = std::move(fresh);
      sys.skin = 0.1 * 0.5 * psd.diameters.front();
      if (sys.dt <= 0)
        sys.dt = sys.critical_time_step(0.5);

      // Grow the radii from r0·R to R.
      Particles &p = sys.particles;
      for (std::size_t k = 0; k < N; ++k)
        p.r[k] = r0 * radii[k];
      const std::uint64_t every = 10, report_every = std::max<std::uint64_t>(1, growth_steps / 100);
      if (progress)
        progress(0.0);
      for (std::uint64_t s = 1; s <= growth_steps; ++s)
        {
          if (progress && s % report_every == 0)
            progress(double(s) / growth_steps);
          if (s % every == 0 || s == growth_steps)
            {
              const double f = r0 + (1.0 - r0) * double(s) / growth_steps;
              for (std::size_t k = 0; k < N; ++k)
                p.r[k] = f * radii[k];
              sys.refresh();
            }
          sys.step();
        }
      for (std::size_t k = 0; k < N; ++k)
        p.r[k] = radii[k];
      sys.refresh();
      if (progress)
        progress(1.0);
    }
  } // namespace

  std::size_t available_memory()
  {
    std::size_t   available = 0;
    std::ifstream meminfo("/proc/meminfo");
    std::string   key;
    std::size_t   kib = 0;
    while (meminfo >> key >> kib)
      {
        if (key == "MemAvailable:")
          {
            available = kib << 10;
            break;
          }
        meminfo.ignore(256, '\n');
      }
    rlimit limit{};
    if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
      {
        // The limit counts what the process has mapped already (libraries, MPI).
        std::size_t   used = 0;
        std::ifstream status("/proc/self/status");
        while (status >> key)
          if (key == "VmSize:" && status >> kib)
            {
              used = kib << 10;
              break;
            }
        const std::size_t left = limit.rlim_cur > used ? std::size_t(limit.rlim_cur - used) : 0;
        available              = available ? std::min(available, left) : left;
      }
    return available;
  }

  void check_sample_memory(std::size_t particles, std::size_t copies, const char *parameter, std::size_t available)
  {
    if (available == 0)
      return;
    // Keep a fifth for the rest of the program (outputs, the OS).
    const std::size_t usable = available / 5 * 4, per_disk = copies * bytes_per_particle;
    if (particles > usable / per_disk)
      throw InputError(parameter, std::to_string(particles),
                       "needs about " + std::to_string(particles * per_disk >> 20) + " MiB (" + std::to_string(copies) +
                           " copies x " + std::to_string(bytes_per_particle) + " bytes per disk) but only " +
                           std::to_string(available >> 20) + " MiB of memory are available; allowed: at most " +
                           std::to_string(usable / per_disk) + " disks on this machine");
  }

  void generate_sample(DemSystem &sys, const SampleSpec &spec, std::uint64_t growth_steps,
                       const std::function<void(double)> &progress)
  {
    const double kn = sys.cell.walls.kn;
    expand_radii(
        sys, spec, growth_steps,
        [kn](DemSystem &s, double W, double H) {
          s.cell.walls.kn  = kn;
          s.cell.walls.pos = {0.0, W, 0.0, H};
        },
        progress);
  }

  void generate_periodic_sample(PeriodicSystem &sys, const SampleSpec &spec, std::uint64_t growth_steps,
                                const std::function<void(double)> &progress)
  {
    expand_radii(
        sys, spec, growth_steps,
        [](PeriodicSystem &s, double W, double H) {
          s.cell.set_cell(W, 0.0, 0.0, H);
          s.cell.L[0][0] = s.cell.L[0][1] = s.cell.L[1][0] = s.cell.L[1][1] = 0.0;
        },
        progress);
  }
} // namespace mhbs::micro::dem
