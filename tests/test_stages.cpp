// The stage runner (solver/sim/stage.h) and the two stage lists: each stage runs once in list
// order, an inactive one not at all, each is timed under its own name, and the fields a stage
// writes are scanned after it, so a bad value is reported by the stage that wrote it.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "solver/liquid/liquid_stages.h"
#include "solver/sim/gas_solver.h"
#include "solver/sim/gas_stages.h"
#include "solver/sim/scene.h"
#include "solver/sim/step_lists.h"

namespace stoke {
namespace {

// Records what the runner asked of it; the forces stage "writes" a NaN when told to.
class RecordingOps final : public GasStageOps {
public:
    std::vector<std::string> log;
    bool nanInForces = false;
    void sources(const StepContext&) override { log.push_back("sources"); }
    void advect(const StepContext&) override { log.push_back("advection"); }
    void combust(const StepContext&) override { log.push_back("combustion"); }
    void forces(const StepContext&) override { log.push_back("forces"); }
    void diffuse(const StepContext&) override { log.push_back("viscosity"); }
    void project(const StepContext&) override { log.push_back("pressure"); }
    void moveEmbers(const StepContext&) override { log.push_back("particles"); }
    void upres(const StepContext&) override { log.push_back("upres"); }
    void finishStage() override { log.push_back("finish"); }
    void checkWrites(int frame, StageId stage, unsigned writes) const override
    {
        if (nanInForces && stage == StageId::Forces && (writes & kWritesVelocity))
            throw std::runtime_error(invalidSampleMessage(frame, stage, "vel.y", std::nanf(""), 1, 2, 3));
    }
};

TEST(StageRunner, RunsTheGasListInOrderSkippingInactiveStages)
{
    Scene smoke;  // no fire, no viscosity: combustion, viscosity and embers are inactive
    RecordingOps ops;
    SubstepReport report;
    runStages(gasStages(), smoke, static_cast<GasStageOps&>(ops), StepContext{0.01f, 0.01, 1, &report}, &report.ms);
    const std::vector<std::string> want = {"sources", "finish", "advection", "finish", "forces",
                                           "finish",  "pressure", "finish"};
    EXPECT_EQ(want, ops.log);
    EXPECT_EQ(0.0, report.ms[StageId::Combustion]);

    Scene fire;
    fire.fire.enabled = true;
    fire.fire.embers.enabled = true;
    fire.gas.viscosity = 1e-3f;
    ops.log.clear();
    runStages(gasStages(), fire, static_cast<GasStageOps&>(ops), StepContext{0.01f, 0.01, 1, &report}, &report.ms);
    EXPECT_EQ(14u, ops.log.size());
    EXPECT_EQ("particles", ops.log[12]);

    fire.gas.upres.enabled = true;  // the fine grid's fields right after the coarse advection
    ops.log.clear();
    runStages(gasStages(), fire, static_cast<GasStageOps&>(ops), StepContext{0.01f, 0.01, 1, &report}, &report.ms);
    EXPECT_EQ(16u, ops.log.size());
    EXPECT_EQ("advection", ops.log[2]);
    EXPECT_EQ("upres", ops.log[4]);
}

TEST(StageRunner, ABadValueIsReportedByTheStageThatWroteIt)
{
    Scene smoke;
    RecordingOps ops;
    ops.nanInForces = true;
    SubstepReport report;
    try {
        runStages(gasStages(), smoke, static_cast<GasStageOps&>(ops), StepContext{0.01f, 0.01, 9, &report},
                  &report.ms);
        FAIL() << "the NaN was not reported";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ("frame 9, stage forces: field \"vel.y\" holds NaN at sample (1, 2, 3)", e.what());
    }
    // The projection after it never ran.
    EXPECT_EQ("finish", ops.log.back());
    EXPECT_EQ("forces", ops.log[ops.log.size() - 2]);
}

TEST(StageLists, EachKindReportsItsOwnStageNamesOnce)
{
    Scene gas;
    std::vector<std::string> names;
    for (StageId id : sceneStages(gas)) names.push_back(stageName(id));
    EXPECT_EQ((std::vector<std::string>{"sources", "advection", "upres", "combustion", "forces", "viscosity",
                                        "pressure", "particles"}),
              names);
    Scene liquid;
    liquid.liquid.enabled = true;
    names.clear();
    for (StageId id : sceneStages(liquid)) names.push_back(stageName(id));
    // The extrapolation runs twice a step and is reported once, summed.
    EXPECT_EQ((std::vector<std::string>{"sources", "p2g", "classify", "extrapolate", "gravity", "surface", "project",
                                        "g2p", "advect_particles", "reseed", "whitewater"}),
              names);
}

TEST(StageLists, GasBytesModelGrowsWithThePressureIterations)
{
    Scene gas;
    const double a = sceneStageBytesPerCell(gas, StageId::Pressure, 5);
    const double b = sceneStageBytesPerCell(gas, StageId::Pressure, 10);
    EXPECT_DOUBLE_EQ(5 * 40 * 4.0, b - a) << "40 floats an iteration";
    EXPECT_EQ(0.0, sceneStageBytesPerCell(gas, StageId::Sources, 5)) << "no model: no GB/s";
    EXPECT_EQ(0.0, sceneStageBytesPerCell(gas, StageId::Combustion, 5)) << "inactive without fire";
}

TEST(StageMessages, ParticleMessageNamesTheStage)
{
    EXPECT_EQ("frame 4, stage advect_particles: liquid particle 17 holds a NaN or Inf",
              invalidParticleMessage(4, StageId::AdvectParticles, 17));
}

}  // namespace
}  // namespace stoke
