// The liquid's part of a checkpoint (GasSolver::writeExtra): the particles and the counters the
// volume control and the ids go on from. One layout for both backends, so either resumes the other.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "solver/liquid/liquid_particles.h"

namespace stoke {

struct LiquidCounters {
    uint32_t nextId = 0;             // the id the next new particle gets
    double volumePerParticle = 0.0;  // m^3, the volume control's target per particle
    uint64_t volumeParticles = 0;    // the particles that target counts
};

void writeLiquidState(std::ostream& os, const LiquidParticles& particles, const LiquidCounters& counters);
// Throws IoError naming `path` when the stream ends early or holds an impossible count.
void readLiquidState(std::istream& is, const std::string& path, LiquidParticles* particles, LiquidCounters* counters);

}  // namespace stoke
