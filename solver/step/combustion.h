// Combustion of a gaseous fuel (Nguyen, Fedkiw and Jensen 2002, as simplified in Bridson, ch. 9
// and mantaflow's plugin/fire.cpp): fuel in cells hotter than the ignition temperature burns at a
// first-order rate; each unit burned releases heat, flame and smoke, and expands the gas, which
// the pressure solve sees as a divergence source. Hot gas then cools radiatively (Stam's
// T^4 law) or at a Newtonian rate, and flame fades with a lifetime.
#pragma once

#include "solver/core/array3.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/step/fire_settings.h"

namespace stoke {

struct CombustionReport {
    double fuelBurned = 0.0;    // sum over cells of fuel burned * cell volume (fuel units * m^3)
    size_t burningCells = 0;
};

// One substep of burning. On return burned(i,j,k) holds the fuel burned in the cell during dt
// (fuel units): fuel * (1 - exp(-burnRate dt)) where T > ignition, else 0. burned may be null
// (the up-res grid does not expand); flags may be empty (no solid cells).
CombustionReport burnFuel(const GridSpec& grid, const FlagGrid& flags, const FireSettings& fire, float dt,
                          Array3f* fuel, Array3f* flame, Array3f* density, Array3f* temperatureK, Array3f* burned);

// Cooling towards ambient over dt: radiative, d(theta)/dt = -rate theta^4 with
// theta = (T - T_amb) / (T_max - T_amb), integrated exactly; or Newtonian, theta *= exp(-rate dt).
void coolGas(const GridSpec& grid, const FireSettings& fire, float ambientK, float dt, Array3f* temperatureK);

// Turns burned (fuel units per substep) into the divergence the projection must produce (1/s):
// expansion * burned / dt.
void expansionDivergence(const GridSpec& grid, const FireSettings& fire, float dt, Array3f* burnedToDivergence);

// The cell updates above over n consecutive samples of plain arrays: the dense grid's slabs, or a
// tile of the sparse domain's pool (flags null: no solid cells; burned null: not kept). burnSpan adds to *fuelBurned
// (fuel units, not yet times the cell volume) and *burningCells.
void burnSpan(const FireSettings& fire, float dt, size_t n, const uint8_t* flags, float* fuel, float* flame,
              float* density, float* temperatureK, float* burned, double* fuelBurned, size_t* burningCells);
void coolSpan(const FireSettings& fire, float ambientK, float dt, size_t n, float* temperatureK);

}  // namespace stoke
