// The liquid stage list and its bandwidth models.
#include "solver/liquid/liquid_stages.h"

#include <cstdio>

#include "solver/sim/gas_stages.h"
#include "solver/sim/scene.h"

namespace stoke {
namespace {

// Minimum bytes each stage moves (4-byte floats, 1-byte flags), per particle (position 12,
// velocity 12, APIC's affine matrix 36) and per cell (the MAC velocity 12), for stoke bench's GB/s
// (app/bench.cpp adds particles x the first and cells x the second).
bool apic(const Scene& s) { return s.liquid.method == LiquidMethod::Apic; }
// The bins (position read, cell key written and read, index and sorted position written), then the
// scatter's reads: the sorted position and the velocity (and the affine matrix).
double p2gParticle(const Scene& s) { return 12 + 8 + 16 + 12 + (apic(s) ? 48 : 12); }
// Each component's weighted sum and weight written, then read and normalised in place.
double p2gCell(const Scene&, int) { return 3 * (8 + 8 + 4); }
// The bins' counts read, the flags read and written.
double classifyCell(const Scene&, int) { return 4 + 2; }
// The velocity read and written, the flags read (one layer's worth: the sweeps touch only the band).
double extrapolateCell(const Scene&, int) { return 24 + 1; }
// The velocity copied (read 12, written 12) for FLIP's change, and the up component updated.
double gravityCell(const Scene&, int) { return 24 + 8; }
// The level set gathers the sorted positions; per cell the counts, the level set written and each
// smoothing pass read and written, the volume's sum and the target divergence written.
double surfaceParticle(const Scene&) { return 12; }
double surfaceCell(const Scene& s, int) { return 4 + 4 + 8.0 * s.liquid.surfaceSmoothing + 4 + 4 + 1; }
// The gas's projection, plus the level set read and the ghost-fluid diagonal written and read.
double projectCell(const Scene& s, int iterations) { return projectionBytesPerCell(s, iterations) + 12; }
// FLIP: position read, velocity read and written, the grid before and after read; APIC: position
// read, velocity and affine matrix written, the grid read.
double g2pParticle(const Scene& s) { return apic(s) ? 12 + 12 + 36 : 12 + 24; }
double g2pCell(const Scene& s, int) { return apic(s) ? 12 : 24; }
// Position read and written; the grid read.
double advectParticle(const Scene&) { return 24; }
double advectCell(const Scene&, int) { return 12; }
// The bins again (the particles moved); per cell the counts and the flags.
double reseedParticle(const Scene&) { return 12 + 8 + 4; }
double reseedCell(const Scene&, int) { return 4 + 4 + 1; }

// Only in scenes with whitewater: the flags and the velocity read (potentials), the level set read
// (classification).
bool whitewaterOn(const Scene& s) { return s.liquid.whitewater.enabled; }
double whitewaterCell(const Scene&, int) { return 1 + 12 + 4; }

}  // namespace

const std::array<Stage<LiquidStageOps>, kLiquidStageCount>& liquidStages()
{
    using L = LiquidStageOps;
    static const std::array<Stage<L>, kLiquidStageCount> stages = {{
        {StageId::Sources, 0u, &L::sources, nullptr, nullptr, nullptr},
        {StageId::P2g, 0u, &L::p2g, nullptr, p2gCell, p2gParticle},
        {StageId::Classify, 0u, &L::classify, nullptr, classifyCell, nullptr},
        {StageId::Extrapolate, 0u, &L::extrapolate, nullptr, extrapolateCell, nullptr},
        {StageId::Gravity, 0u, &L::gravity, nullptr, gravityCell, nullptr},
        {StageId::Surface, 0u, &L::surface, nullptr, surfaceCell, surfaceParticle},
        {StageId::Project, 0u, &L::project, nullptr, projectCell, nullptr},
        {StageId::Extrapolate, 0u, &L::extrapolateProjected, nullptr, extrapolateCell, nullptr},
        {StageId::G2p, kWritesParticles, &L::g2p, nullptr, g2pCell, g2pParticle},
        {StageId::AdvectParticles, kWritesParticles, &L::advectParticles, nullptr, advectCell, advectParticle},
        {StageId::Reseed, kWritesParticles, &L::reseed, nullptr, reseedCell, reseedParticle},
        {StageId::Whitewater, 0u, &L::whitewater, whitewaterOn, whitewaterCell, nullptr},
    }};
    return stages;
}

std::string invalidParticleMessage(int frame, StageId stage, uint32_t id)
{
    char msg[200];
    std::snprintf(msg, sizeof msg, "frame %d, stage %s: liquid particle %u holds a NaN or Inf", frame, stageName(stage),
                  id);
    return msg;
}

}  // namespace stoke
