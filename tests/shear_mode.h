// The shear-mode decay problem that both backends' viscosity tests solve: u_x = mode(y) on
// 4 x 32 x 4 cells, L = 1 m across y, open x faces, free-slip z walls, and y walls that are no-slip
// for the sine mode and free-slip for the cosine. Diffusion decays it as exp(-nu k^2 t), k = pi.
#pragma once

#include <cmath>

#include "solver/core/boundary.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"

namespace stoke::test {

// Open x faces, free-slip z walls, and y walls no-slip or free-slip.
inline DomainBoundary shearBoundary(bool noSlipY)
{
    DomainBoundary b;
    b.faces[kXMinus].type = b.faces[kXPlus].type = BoundaryType::Open;
    b.faces[kYMinus].noSlip = b.faces[kYPlus].noSlip = noSlipY;
    return b;  // z faces: free-slip walls
}

struct ShearMode {
    static constexpr double kWaveNumber = 3.14159265358979323846;  // one half wave across y, 1/m

    explicit ShearMode(bool noSlipWalls) : noSlip(noSlipWalls) {}

    bool noSlip;
    GridSpec grid{4, 32, 4, 1.f / 32.f, Vec3(0.f, 0.f, 0.f)};

    double mode(int j) const
    {
        const double y = (j + 0.5) * grid.dx;
        return noSlip ? std::sin(kWaveNumber * y) : std::cos(kWaveNumber * y);
    }
    DomainBoundary boundary() const { return shearBoundary(noSlip); }
    MacVelocity initial() const
    {
        MacVelocity vel(grid);
        for (int k = 0; k < grid.nz; ++k)
            for (int j = 0; j < grid.ny; ++j)
                for (int i = 0; i <= grid.nx; ++i) vel.u(i, j, k) = float(mode(j));
        return vel;
    }
    // The mode's amplitude in v, by projection.
    double amplitude(const MacVelocity& v) const
    {
        double num = 0.0, den = 0.0;
        for (int k = 0; k < grid.nz; ++k)
            for (int j = 0; j < grid.ny; ++j)
                for (int i = 0; i <= grid.nx; ++i) {
                    num += v.u(i, j, k) * mode(j);
                    den += mode(j) * mode(j);
                }
        return num / den;
    }
};

}  // namespace stoke::test
