// Ember and spark particles of a fire: emitted where fuel burns, carried by the fluid plus a slip
// velocity that relaxes towards it under drag and is pushed up by buoyancy (one-way coupled
// particles with linear drag, as in Feldman, O'Brien and Arikan 2003, "Animating suspended particle
// explosions"), cooling towards ambient (Newton's law) and dying when cold, old or out of the
// domain. Positions and slips
// are integrated together with RK2 (midpoint) or Ralston's RK3 (Ralston 1962). Storage is
// structure-of-arrays so a device backend can advect the same arrays; random numbers come from a
// counter-based hash (Salmon et al. 2011, "Parallel random numbers: as easy as 1, 2, 3") keyed by
// seed, substep and cell, so particles do not depend on threads or on a resume. The physics is written
// once over what reads the grid: the dense arrays, or the sparse domain's tiles (issue 15), where
// only the active tiles emit and inactive space reads as ambient air at rest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "kernels/params.h"
#include "solver/core/array3.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/core/tiled_array.h"
#include "solver/core/tiled_mac.h"
#include "solver/core/vec3.h"
#include "solver/io/frame_fields.h"
#include "solver/sim/scene.h"
#include "solver/step/advection.h"

namespace stoke {

// One particle per index across every array. v is the full velocity (fluid + slip), m/s, in world
// space; positions are world meters; ids are unique over a run.
struct ParticleSoA {
    std::vector<float> px, py, pz, vx, vy, vz, temperatureK, age, lifetime;
    std::vector<uint32_t> id;

    size_t size() const { return px.size(); }
    void resize(size_t n);
    void clear() { resize(0); }
    // True when every array has size() elements.
    bool consistent() const;
};

class EmberSystem {
public:
    // Throws std::invalid_argument for settings that cannot be simulated (negative rates, a
    // lifetime that is not positive, an empty grid).
    EmberSystem(const GridSpec& grid, const EmberSettings& settings);

    // burned: per cell, the fuel burned during this substep (fuel units, i.e. density-like per
    // cell); temperatureK and vel: the fluid after the step. stepIndex: a global substep counter
    // (for the seeded RNG, so resume gives the same particles). Emission stops at maxParticles:
    // the particles that would not fit are dropped in cell order and counted in droppedCount().
    void emit(const Array3f& burned, const Array3f& temperatureK, const MacVelocity& vel, float dt,
              uint64_t stepIndex);
    // The same on the sparse domain's tiles (burned and temperatureK on the cells' tile index): the
    // active tiles emit in slot order, each its cells in order, with the random numbers of the
    // dense run's cells. The velocity reads 0 where a tile is inactive.
    void emit(const TiledField& burned, const TiledField& temperatureK, const TiledMac& vel, float dt,
              uint64_t stepIndex);

    // Moves, cools, ages and kills (colder than deathTemperatureK, older than their lifetime, or
    // outside the domain box), keeping the survivors in their order. The slip at the start is
    // v - u(x) in the velocity given, so a particle's velocity is continuous across fluid updates
    // and the slip takes up the fluid's change (then relaxes at the drag rate).
    void advance(const MacVelocity& vel, float ambientK, const Vec3& up, float dt);
    // The same through the tiles: a particle in an inactive tile is in air at rest (velocity 0; the
    // particle's own temperature relaxes towards ambientK as everywhere).
    void advance(const TiledMac& vel, float ambientK, const Vec3& up, float dt);

    const ParticleSoA& particles() const { return mParticles; }
    ParticleSoA& particles() { return mParticles; }  // for checkpoint restore
    uint32_t nextId() const { return mNextId; }
    void setNextId(uint32_t id) { mNextId = id; }
    // Particles not emitted because maxParticles was reached, over the run.
    uint64_t droppedCount() const { return mDropped; }
    void setDroppedCount(uint64_t n) { mDropped = n; }  // a device backend's count, read back

    // Selects the instruction set of advance() (the sets of advection's sweeps; tests compare
    // them: every set gives the same bits); false, changing nothing, where this CPU lacks it.
    // Grids the vector steps cannot take (nx = 1) run the scalar code regardless. The default is
    // the widest set the CPU runs.
    bool useKernels(AdvectionKernels kernels);
    AdvectionKernels kernels() const { return mKernels; }

    const GridSpec& grid() const { return mGrid; }
    const EmberSettings& settings() const { return mSettings; }

    // Binary (de)serialisation for checkpoints: appends to / reads from a stream at its current
    // position. read() throws IoError naming pathForErrors on a truncated or foreign record.
    void write(std::ostream& os) const;
    void read(std::istream& is, const std::string& pathForErrors);

private:
    // The physics of emit() and advance(), over what reads the grid (embers.cpp: the dense arrays'
    // z-slices or the active tiles as Cells, a velocity sampler of either).
    template <typename Cells, typename Sampler>
    void emitFrom(const Cells& cells, const Sampler& sample, uint64_t stepIndex);
    template <typename Sampler>
    void advanceThrough(const Sampler& sample, float ambientK, const Vec3& up, float dt);

    GridSpec mGrid;
    EmberSettings mSettings;
    ParticleSoA mParticles;
    ParticleSoA mScratch;               // compaction target, swapped with mParticles
    std::vector<uint8_t> mAlive;        // per particle, this advance
    std::vector<size_t> mChunkCounts;   // survivors per chunk, then their output offsets
    std::vector<size_t> mUnitCounts;    // emitted per z-slice or tile, then their output offsets
    AdvectionKernels mKernels = AdvectionKernels::Scalar;
    uint32_t mNextId = 0;
    uint64_t mDropped = 0;
};

// The constants of one substep of dt (s) at the ambient temperature ambientK (K), buoyancy along
// `up`, as both backends' advance reads them (StokeEmberSubstep, kernels/params.h).
StokeEmberSubstep emberSubstep(const EmberSettings& settings, const GridSpec& grid, float ambientK, const Vec3& up,
                               float dt);

// The particles as the `embers` points grid of a frame cache, with attributes v (m/s),
// temperature (K), age (s) and id. The field points into `particles`, which must outlive it.
PointsField embersPointsField(const ParticleSoA& particles);

}  // namespace stoke
