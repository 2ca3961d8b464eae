// The gas stage list, its bandwidth models and what both gas backends share around it.
#include "solver/sim/gas_stages.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/sim/collider.h"
#include "solver/sim/gas_solver.h"
#include "solver/sim/scene.h"

namespace stoke {
namespace {

bool burns(const Scene& s) { return s.fire.enabled; }
bool viscous(const Scene& s) { return s.gas.viscosity > 0.f; }
bool hasEmbers(const Scene& s) { return s.fire.enabled && s.fire.embers.enabled; }
bool upresed(const Scene& s) { return s.gas.upres.enabled; }

// Minimum bytes per cell each stage moves (4-byte floats, 1-byte flags). MacCormack advects five
// fields (u, v, w, density, temperature; fire adds fuel and flame); each takes a forward pass (3
// velocity samples + source read, 1 write), a backward pass (the same) and a correction (source,
// forward, backward read, 1 write): 14 floats; then a dissipation pass (2 read, 2 written, flags).
double advectionBytes(const Scene& s, int)
{
    const int fields = s.fire.enabled ? 7 : 5;
    return (s.gas.advection == AdvectionScheme::MacCormack ? fields * 14 : fields * 5) * 4.0 + 4 * 4.0 + 1;
}
// Fuel, flame, density and temperature read and written.
double combustionBytes(const Scene&, int) { return (4 + 4) * 4.0 + 1; }
// Buoyancy reads density and temperature and updates the up component (4 floats); confinement
// reads velocity (3), writes vorticity and its magnitude (4), then reads those and updates the
// velocity (3 + 3 + 4).
double forcesBytes(const Scene&, int) { return (4 + 3 + 4 + 10) * 4.0 + 1; }
// Per coarse cell: the amplitude (the velocity read twice, the three smoothing passes over three
// components, the amplitude written: 43 floats) and the texture coordinates (six read, written
// and copied back: 18); per fine cell, each field read and written by the sweep and by
// dissipation (4 floats) and the flags, plus with fire the combustion's 8 floats.
double upresBytes(const Scene& s, int)
{
    const int f = s.gas.upres.factor;
    const int fields = s.fire.enabled ? 4 : 2;
    return (43 + 18) * 4.0 + double(f * f * f) * (fields * 4 * 4.0 + 1 + (s.fire.enabled ? 8 * 4.0 : 0.0));
}
constexpr unsigned kScalars = kWritesDensity | kWritesTemperature | kWritesFuel | kWritesFlame;

}  // namespace

// Divergence (3 velocity reads, 1 write) and the gradient update (1 pressure read, 3 velocity read
// and written) once, plus per iteration of MGPCG about 40 floats (the fine-level operator, two dot
// products, three vector updates and the fine level of the V-cycle: 2 pre- and 2 post-smoothing
// sweeps, residual, restriction, prolongation).
double projectionBytesPerCell(const Scene&, int iterations) { return (4 + 7) * 4.0 + iterations * 40 * 4.0 + 1; }

const std::array<Stage<GasStageOps>, kGasStageCount>& gasStages()
{
    // Sources and viscosity (off in the standard step) are not bandwidth-bound: no model.
    static const std::array<Stage<GasStageOps>, kGasStageCount> stages = {{
        {StageId::Sources, kWritesVelocity | kScalars, &GasStageOps::sources, nullptr, nullptr, nullptr},
        {StageId::Advection, kWritesVelocity | kScalars, &GasStageOps::advect, nullptr, advectionBytes, nullptr},
        {StageId::Upres, kWritesUpres, &GasStageOps::upres, upresed, upresBytes, nullptr},
        {StageId::Combustion, kScalars, &GasStageOps::combust, burns, combustionBytes, nullptr},
        {StageId::Forces, kWritesVelocity, &GasStageOps::forces, nullptr, forcesBytes, nullptr},
        {StageId::Viscosity, kWritesVelocity, &GasStageOps::diffuse, viscous, nullptr, nullptr},
        {StageId::Pressure, kWritesVelocity | kWritesPressure, &GasStageOps::project, nullptr, projectionBytesPerCell,
         nullptr},
        {StageId::Particles, 0u, &GasStageOps::moveEmbers, hasEmbers, nullptr, nullptr},
    }};
    return stages;
}

SubstepReport runGasStep(const Scene& scene, GasStageOps& ops, float dt, double timeEnd, int frame)
{
    SubstepReport report;
    report.dt = dt;
    const StepContext ctx{dt, timeEnd, frame, &report};
    runStages(gasStages(), scene, ops, ctx, &report.ms);
    return report;
}

const GasFieldInfo& gasField(int field)
{
    constexpr float kAny = -std::numeric_limits<float>::infinity();
    static const GasFieldInfo fields[kGasFieldCount] = {
        {"vel.x", kWritesVelocity, kAny, false},     {"vel.y", kWritesVelocity, kAny, false},
        {"vel.z", kWritesVelocity, kAny, false},     {"density", kWritesDensity, kAny, false},
        {"temperature", kWritesTemperature, 0.f, false}, {"pressure", kWritesPressure, kAny, false},
        {"fuel", kWritesFuel, kAny, true},           {"flame", kWritesFlame, kAny, true}};
    return fields[field];
}

float gasSpeedBound(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders, int frame,
                    double u, double v, double w)
{
    double bound = std::sqrt(u * u + v * v + w * w);
    for (const FaceBoundary& f : scene.boundary.faces) bound = std::max(bound, double(length(f.velocity)));
    for (const Source& s : scene.sources)
        if (s.velocity && frame >= s.startFrame && frame <= s.endFrame)
            bound = std::max(bound, double(length(*s.velocity)));
    bound = std::max(bound, colliderSpeedBound(scene, colliders, frame));
    return float(bound);
}

}  // namespace stoke
