// The gas's up-res stage (docs/scenes.md, "gas.upres"; issue 18): after the coarse advection, the
// fine fields take the scene's sources and colliders at the fine resolution, are carried by the
// coarse velocity plus wavelet turbulence (solver/step/wavelet_turbulence.h), dissipate and burn
// by the coarse grid's rules (so a fine flame cannot outlive its fuel). Both backends run this on
// the host from the coarse velocity they hand it.
//
// The coarse grid owns the amount of smoke, the fine grid its distribution: after each fine
// advection and dissipation the fine density is scaled to the coarse total after the coarse ones.
// Fuel is not: the fine grid burns its own, and topping it up to the coarse total would feed fine
// flames the coarse grid has put out. Neither advection conserves mass exactly, and they drift
// apart as the smoke rolls up (on scenes/plume.json the coarse MacCormack total rose 6% above what
// its sources and dissipation account for by frame 10 and a fine semi-Lagrangian one held within
// 2%, so uncorrected they parted by up to 10% in 24 frames; the fine MacCormack gains most at a
// source's sharp edge, 2.3% in the plume's first frame); without the scaling a fine cache would
// hold visibly more or less smoke than the run the artist tuned.
#pragma once

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "solver/core/cell_flags.h"
#include "solver/core/mac_grid.h"
#include "solver/sim/stage.h"
#include "solver/step/wavelet_turbulence.h"

namespace stoke {

class Collider;
struct Scene;

class GasUpres {
public:
    GasUpres(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders);

    // One substep on the fine grid, right after the coarse advection: `colliders` are posed at the
    // substep's end, `vel` is the velocity the coarse advection carried the fields through, and
    // `coarseDensityTotal` the coarse density's total after its advection and dissipation
    // (density units * m^3).
    void step(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders, const MacVelocity& vel,
              double coarseDensityTotal, const StepContext& ctx);
    // Throws SimulationError naming the frame, the stage and the fine field ("density (up-res)") at
    // the first NaN, Inf or temperature below 0 K.
    void checkWrites(int frame) const;

    const WaveletTurbulence& fields() const { return mFields; }
    const GridSpec& fineGrid() const { return mFields.fineGrid(); }
    void write(std::ostream& os) const { mFields.write(os); }
    void read(std::istream& is, const std::string& path) { mFields.read(is, path); }
    double totalDensity() const;  // density units * m^3, on the fine grid
    size_t heldBytes() const { return mFields.heldBytes() + mFlags.size(); }

private:
    WaveletTurbulence mFields;
    FlagGrid mFlags;           // the colliders' solid cells at the fine resolution; empty without colliders
    bool mCollidersMove = false;
};

}  // namespace stoke
