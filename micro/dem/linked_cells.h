// The linked-cell grid of the neighbour search (neighbour_list.cpp): the cell
// of every particle at the last rebuild and the neighbouring rows and columns,
// clamped in a walled box, wrapped round in a periodic cell.
#pragma once

#include "micro/dem/cell.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace mhbs::micro::dem::detail
{
  /// Linked-cell grid of the neighbour search: cell index per particle, and
  /// the neighbouring rows/columns (clamped in a box, wrapped round periodically;
  /// a periodic grid of 1 or 2 columns visits each column once).
  struct LinkedCells
  {
    long              nx = 1, ny = 1;
    bool              wraps = false;
    std::vector<long> cell;

    /// Walls: a grid over the particles' bounding box.
    void bin(const WalledCell &, const std::vector<double> &x, const std::vector<double> &y, double h)
    {
      const std::size_t n    = x.size();
      double            xmin = std::numeric_limits<double>::max(), ymin = xmin, xmax = -xmin, ymax = -xmin;
      for (std::size_t k = 0; k < n; ++k)
        {
          xmin = std::min(xmin, x[k]), xmax = std::max(xmax, x[k]);
          ymin = std::min(ymin, y[k]), ymax = std::max(ymax, y[k]);
        }
      nx = std::max(1L, std::min(100000L, static_cast<long>((xmax - xmin) / h) + 1));
      ny = std::max(1L, std::min(100000L, static_cast<long>((ymax - ymin) / h) + 1));
      cell.resize(n);
      for (std::size_t k = 0; k < n; ++k)
        {
          const long cx = std::min(nx - 1, static_cast<long>((x[k] - xmin) / h));
          const long cy = std::min(ny - 1, static_cast<long>((y[k] - ymin) / h));
          cell[k]       = cy * nx + cx;
        }
    }

    /// Periodic: a grid over the fractional coordinates s0, s1 (positions
    /// wrapped), as many columns as the cell widths across s0, s1 allow.
    void bin(const PeriodicCell &c, const std::vector<double> &x, const std::vector<double> &y, double h)
    {
      const double w0 = c.width_across(1), w1 = c.width_across(0);
      wraps = true;
      nx    = std::max(1L, std::min(100000L, static_cast<long>(w0 / h)));
      ny    = std::max(1L, std::min(100000L, static_cast<long>(w1 / h)));
      cell.resize(x.size());
      for (std::size_t k = 0; k < x.size(); ++k)
        {
          double s0, s1;
          c.fractional(x[k], y[k], s0, s1);
          const long cx = std::clamp(static_cast<long>(std::floor(s0 * nx)), 0L, nx - 1);
          const long cy = std::clamp(static_cast<long>(std::floor(s1 * ny)), 0L, ny - 1);
          cell[k]       = cy * nx + cx;
        }
    }

    void range(long c, long count, long &lo, long &hi) const
    {
      if (!wraps)
        lo = std::max(0L, c - 1), hi = std::min(count - 1, c + 1);
      else if (count >= 3)
        lo = c - 1, hi = c + 1;
      else
        lo = 0, hi = count - 1;
    }
    static long wrapped(long c, long count) { return c < 0 ? c + count : (c >= count ? c - count : c); }
  };
} // namespace mhbs::micro::dem::detail
