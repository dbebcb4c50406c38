// Sample generation: the paper's particle size distribution (§4.2: 10 sizes,
// 6.0–9.0 mm, d50 = 7.6 mm, Cu ≈ 1.3) and a dense, homogeneous packing inside
// four walls by the radius-expansion method (see generate_sample()).
#pragma once

#include "micro/dem/system.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace mhbs::micro::dem
{
  /// A discrete size distribution: diameters and mass (area) fractions.
  struct SizeDistribution
  {
    std::vector<double> diameters;      ///< [m], ascending
    std::vector<double> mass_fractions; ///< sum 1

    /// The paper's: 10 equally spaced sizes 6.0–9.0 mm, mass passing linear
    /// through (6.0 mm, 9 %), (7.6 mm, 50 %), (9.0 mm, 100 %) at the sizes:
    /// d50 = 7.58 mm, Cu = d60/d10 = 7.88/6.04 = 1.30 (size_statistics()).
    static SizeDistribution paper();
  };

  /// d10, d50, d60 and Cu = d60/d10 of a set of disk radii, by mass (area)
  /// passing, linearly interpolated between sizes.
  struct SizeStatistics
  {
    double d10 = 0, d50 = 0, d60 = 0, Cu = 0;
  };
  SizeStatistics size_statistics(const std::vector<double> &radii);

  struct SampleSpec
  {
    std::size_t      particles = 800;
    double           aspect    = 2.0;  ///< height / width
    double           density   = 2650; ///< grain density [kg/m³]
    double           porosity  = 0.19; ///< target porosity of the expansion [-]
    std::uint64_t    seed      = 1;
    SizeDistribution psd       = SizeDistribution::paper();
  };

  /// Radius expansion (the documented equivalent of the multi-layer
  /// under-compaction method): disks of the PSD, in random order, on a jittered
  /// grid filling a box sized for the target porosity, at 80 % of their radius;
  /// the radii then grow to full size over `growth_steps` steps inside fixed walls
  /// and the packing relaxes. Growth is local (every disk moves a fraction of its
  /// radius), so the result is homogeneous without layer-by-layer deposition and
  /// the cost is O(N) whatever the size. The engine (contact law, damping, dt)
  /// must be set in `sys` before the call; `sys` is replaced by the sample.
  /// `progress` (if set) gets the fraction of the growth done, at least every 1 %.
  void generate_sample(DemSystem &sys, const SampleSpec &spec, std::uint64_t growth_steps = 4000,
                       const std::function<void(double)> &progress = {});

  /// The same radius expansion in a W × H periodic cell (no walls: the images
  /// hold the packing); the cell is at rest (L = 0) afterwards.
  void generate_periodic_sample(PeriodicSystem &sys, const SampleSpec &spec, std::uint64_t growth_steps = 4000,
                                const std::function<void(double)> &progress = {});

  /// Upper estimate of the memory one bonded disk takes in a DemSystem [bytes]:
  /// its arrays, ~4 candidate pairs with history and force, ~2 bonds, the
  /// per-particle gather lists and the rebuild scratch, with vector growth slack
  /// (measured: bench/dem_throughput with 10 000 bonded disks peaks at 25 MB RSS,
  /// program included).
  constexpr std::size_t bytes_per_particle = 2048;

  /// Memory this process may still allocate [bytes]: MemAvailable of
  /// /proc/meminfo, less if an address-space limit (ulimit -v) leaves less.
  /// 0 when neither is known.
  std::size_t available_memory();

  /// Refuses (InputError naming `parameter`) a sample of `particles` disks when
  /// `copies` DemSystems of it would not fit into `available` bytes (default:
  /// available_memory(); unknown memory is not checked).
  void check_sample_memory(std::size_t particles, std::size_t copies, const char *parameter,
                           std::size_t available = available_memory());

  /// Area of the disks [m²].
  double solid_area(const Particles &p);
} // namespace mhbs::micro::dem
