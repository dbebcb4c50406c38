// ParaView output of a DEM state: particles (points with radius, velocity,
// rotation) and bonds (lines with state: 0 intact, else the break mode).
#pragma once

#include "micro/dem/system.h"

#include <string>

namespace mhbs::micro::dem
{
  /// VTK XML PolyData text of the particles (one vertex per disk).
  template <class Cell>
  std::string particles_vtp(const System<Cell> &sys);
  /// VTK XML PolyData text of the bonds (one line per bond, cell data
  /// `state`: 0 intact, 1 tension, 2 compression, 3 shear–moment).
  template <class Cell>
  std::string bonds_vtp(const System<Cell> &sys);
} // namespace mhbs::micro::dem
