// The liquid stage list. Its stages are particle gathers and scatters with no bandwidth model yet.
#include "solver/liquid/liquid_stages.h"

#include <cstdio>

namespace stoke {

const std::array<Stage<LiquidStageOps>, kLiquidStageCount>& liquidStages()
{
    using L = LiquidStageOps;
    static const std::array<Stage<L>, kLiquidStageCount> stages = {{
        {StageId::Sources, 0u, &L::sources, nullptr, nullptr},
        {StageId::P2g, 0u, &L::p2g, nullptr, nullptr},
        {StageId::Classify, 0u, &L::classify, nullptr, nullptr},
        {StageId::Extrapolate, 0u, &L::extrapolate, nullptr, nullptr},
        {StageId::Gravity, 0u, &L::gravity, nullptr, nullptr},
        {StageId::Surface, 0u, &L::surface, nullptr, nullptr},
        {StageId::Project, 0u, &L::project, nullptr, nullptr},
        {StageId::Extrapolate, 0u, &L::extrapolateProjected, nullptr, nullptr},
        {StageId::G2p, kWritesParticles, &L::g2p, nullptr, nullptr},
        {StageId::AdvectParticles, kWritesParticles, &L::advectParticles, nullptr, nullptr},
        {StageId::Reseed, kWritesParticles, &L::reseed, nullptr, nullptr},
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
