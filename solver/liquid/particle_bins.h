// The liquid's particles sorted by the cell that holds them (LiquidParticles::cellOf), as the
// device sorts them (kernels/particle_bins.cl): a stable counting sort, so each cell's particles
// stay in particle order and the bins depend only on the particles, never on the thread count.
// A row of cells' particles is one contiguous range, which is what the gathers over a cell's
// neighbourhood (the level set, solver/liquid/liquid_surface.cpp) and the race-free scatter of
// particles to grid (solver/liquid/flip_transfer.cpp) read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/core/grid_spec.h"
#include "solver/liquid/liquid_particles.h"

namespace stoke {

struct ParticleBins {
    int nx = 0, ny = 0, nz = 0;
    std::vector<uint32_t> start;  // per cell: its first entry in `order`
    std::vector<uint32_t> count;  // per cell: how many particles it holds
    std::vector<uint32_t> order;  // particle indices, by cell, in particle order within a cell
    std::vector<float> x, y, z;   // the particles' positions (m) in that order

    void build(const GridSpec& grid, const LiquidParticles& particles);

    size_t cell(int i, int j, int k) const { return size_t(i) + size_t(nx) * (size_t(j) + size_t(ny) * size_t(k)); }
    // The sorted entries of the cells i0..i1 of row (j, k): [first, last).
    uint32_t rowBegin(int i0, int j, int k) const { return start[cell(i0, j, k)]; }
    uint32_t rowEnd(int i1, int j, int k) const
    {
        const size_t c = cell(i1, j, k);
        return start[c] + count[c];
    }
};

}  // namespace stoke
