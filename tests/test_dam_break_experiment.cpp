// The liquid against a published experiment: the collapse of a water column on a dry horizontal
// floor (Martin and Moyce 1952, square columns of width a and height 2a, their n^2 = 2), whose
// surge front Z = x / a they tabulated against T = t sqrt(2 g / a). docs/validation.md gives the
// data's provenance and what limits the agreement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "solver/liquid/liquid_solver.h"
#include "solver/sim/scene_loader.h"

namespace stoke {
namespace {

// Martin and Moyce (1952), Phil. Trans. R. Soc. Lond. A 244, 312-324: the front of the n^2 = 2
// column, as docs/validation.md lists it.
constexpr double kExperimentT[] = {0.41, 0.84, 1.19, 1.43, 1.63, 1.83, 1.98, 2.20,
                                   2.32, 2.51, 2.65, 2.83, 2.98, 3.11, 3.33};
constexpr double kExperimentZ[] = {1.11, 1.22, 1.44, 1.67, 1.89, 2.11, 2.33, 2.56,
                                   2.78, 3.00, 3.22, 3.44, 3.67, 3.89, 4.11};

// The front (m from the wall): along the bottom row of cells, the furthest zero crossing of the
// level set, averaged over z.
double frontPosition(const GridSpec& g, const Array3f& phi)
{
    double sum = 0.0;
    for (int k = 0; k < g.nz; ++k) {
        double front = 0.0;
        for (int i = 0; i + 1 < g.nx; ++i) {
            const float a = phi(i, 0, k), b = phi(i + 1, 0, k);
            if (a < 0.f && b >= 0.f) front = (double(i) + 0.5 + double(a) / double(a - b)) * g.dx;
        }
        sum += front;
    }
    return sum / g.nz;
}

TEST(DamBreakExperiment, SurgeFrontSpeedWithinTenPercentOfMartinAndMoyce)
{
    // a = 0.2 m at 25 cells across the column, in a quasi-2D tank four cells deep; free-slip walls.
    const double a = 0.2, h = a / 25.0, g = 9.81;
    const Scene sc = parseScene(R"({"domain": {"min": [0, 0, 0], "max": [1.0, 0.504, 0.032], "voxel_size": 0.008},
        "time": {"fps": 24, "end_frame": 12, "cfl": 1.0, "max_substeps": 40},
        "gravity": [0, -9.81, 0],
        "liquid": {"particles_per_cell": 8, "regions": [{"type": "box", "min": [0, 0, 0], "max": [0.2, 0.4, 0.032]}]},
        "pressure": {"tolerance": 1e-5}})",
                                "martin_moyce.json");
    ASSERT_NEAR(h, sc.grid.dx, 1e-6);
    LiquidSolver solver(sc);
    const double timeScale = std::sqrt(2.0 * g / a);  // T = t sqrt(2 g / a)
    const double tEnd = kExperimentT[std::size(kExperimentT) - 1] / timeScale;
    std::vector<double> times{0.0}, fronts{frontPosition(sc.grid, solver.liquidSurface())};
    double t = 0.0;
    const double v0 = solver.liquidVolume();
    double worstVolume = 0.0;
    while (t < tEnd) {
        const double dt = std::min(1.0 / 240.0, double(sc.time.cfl) * h / std::max(1e-3f, solver.speedBound(1)));
        t += dt;
        solver.step(float(dt), t, 1);
        times.push_back(t);
        fronts.push_back(frontPosition(sc.grid, solver.liquidSurface()));
        worstVolume = std::max(worstVolume, std::fabs(solver.liquidVolume() / v0 - 1.0));
    }
    // The simulated front at the experiment's times, by linear interpolation between substeps.
    std::vector<double> z(std::size(kExperimentT));
    double meanError = 0.0;
    for (size_t n = 0; n < z.size(); ++n) {
        const double at = kExperimentT[n] / timeScale;
        const size_t s = size_t(std::upper_bound(times.begin(), times.end(), at) - times.begin());
        ASSERT_GT(s, 0u);
        ASSERT_LT(s, times.size());
        const double w = (at - times[s - 1]) / (times[s] - times[s - 1]);
        z[n] = ((1.0 - w) * fronts[s - 1] + w * fronts[s]) / a;
        meanError += std::fabs(z[n] - kExperimentZ[n]) / kExperimentZ[n];
        std::printf("T %.2f: Z %.3f (experiment %.2f)\n", kExperimentT[n], z[n], kExperimentZ[n]);
    }
    meanError /= double(z.size());
    // The speed of the front once the column has been released (T from 1.19 to 3.33), dZ/dT.
    const size_t first = 2, last = z.size() - 1;
    const double dT = kExperimentT[last] - kExperimentT[first];
    const double speed = (z[last] - z[first]) / dT, measured = (kExperimentZ[last] - kExperimentZ[first]) / dT;
    std::printf("front: mean relative error %.1f%%; speed dZ/dT %.3f (experiment %.3f, %+.1f%%); worst volume change "
                "%.2f%%\n",
                100.0 * meanError, speed, measured, 100.0 * (speed / measured - 1.0), 100.0 * worstVolume);
    // Measured at 12.5 and 25 cells across the column: 14.6% and 14.4% ahead on average, the speed
    // 10.7% and 8.5% above the experiment's; an inviscid, free-slip front leads the measured one,
    // which the release of the column and the floor's friction held back (docs/validation.md).
    EXPECT_LT(std::fabs(speed / measured - 1.0), 0.10);
    EXPECT_LT(meanError, 0.16);
    EXPECT_LT(worstVolume, 0.02);
}

}  // namespace
}  // namespace stoke
