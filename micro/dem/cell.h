// The engine's boundary policies: cell_common.h (the hooks every policy
// provides, Stress, the fused kick-and-drift loop), walled_cell.h (WalledCell,
// Walls), periodic_cell.h (PeriodicCell).
#pragma once

#include "micro/dem/cell_common.h"
#include "micro/dem/periodic_cell.h"
#include "micro/dem/walled_cell.h"
