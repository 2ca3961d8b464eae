// The benchmark's standard steps (bench_scenes.h).
#include "solver/sim/bench_scenes.h"

#include <algorithm>

namespace stoke {

Scene standardSmokeScene(int res)
{
    Scene s;
    s.path = "<standard smoke step>";
    s.name = "bench_smoke";
    s.grid = {res, res, res, 1.f / float(res), Vec3(0.f, 0.f, 0.f)};
    s.boundary.faces[kYPlus].type = BoundaryType::Open;
    s.gas.advection = AdvectionScheme::MacCormack;
    s.gas.vorticity = 0.2f;
    s.pressure.solver = PressureSolverType::Mgpcg;
    s.pressure.tolerance = 1e-5;
    Source src;
    src.name = "hot_sphere";
    src.shape.type = ShapeType::Sphere;
    src.shape.center = Vec3(0.5f, 0.15f, 0.5f);
    src.shape.radius = 0.1f;
    src.density = 2.f;
    src.temperature = 700.f;
    src.velocity = Vec3(0.f, 1.f, 0.f);
    s.sources.push_back(src);
    return s;
}

Scene standardFireScene(int res)
{
    Scene s = standardSmokeScene(res);
    s.path = "<standard fire step>";
    s.name = "bench_fire";
    s.fire.enabled = true;
    s.fire.flameVorticity = 0.5f;
    s.fire.embers.enabled = true;
    s.fire.embers.rate = 2e5f;
    Source& src = s.sources[0];
    src.density = 0.f;
    src.fuel = 3.f;
    src.temperature = 900.f;
    return s;
}

Scene standardLiquidScene(int res)
{
    Scene s;
    s.path = "<standard liquid step>";
    s.name = "bench_liquid";
    const int half = std::max(1, res / 2);
    s.grid = {res, half, half, 2.f / float(res), Vec3(0.f, 0.f, 0.f)};
    s.pressure.solver = PressureSolverType::Mgpcg;
    s.pressure.tolerance = 1e-5;
    s.liquid.enabled = true;
    s.liquid.method = LiquidMethod::Flip;
    s.liquid.particlesPerCell = 8;
    s.liquid.seed = 1;
    Shape column;
    column.type = ShapeType::Box;
    column.min = Vec3(0.f, 0.f, 0.f);
    column.max = Vec3(0.5f, 0.6f, 1.f);
    s.liquid.regions.push_back(column);
    return s;
}

Scene tallPlumeScene(int width)
{
    Scene s;
    s.path = "<tall plume>";
    s.name = "bench_tall_plume";
    const float dx = 1.f / float(width);
    s.grid = {width, 4 * width, width, dx, Vec3(0.f, 0.f, 0.f)};
    s.boundary.faces[kYPlus].type = BoundaryType::Open;
    s.gas.advection = AdvectionScheme::MacCormack;
    s.gas.vorticity = 0.2f;
    s.pressure.solver = PressureSolverType::Mgpcg;
    s.pressure.tolerance = 1e-5;
    s.sparse.enabled = true;
    s.sparse.tile = 8;
    s.sparse.padding = 1;
    Source src;
    src.name = "hot_sphere";
    src.shape.type = ShapeType::Sphere;
    src.shape.center = Vec3(0.5f, 0.2f, 0.5f);
    src.shape.radius = 0.08f;
    src.density = 2.f;
    src.temperature = 700.f;
    src.velocity = Vec3(0.f, 1.f, 0.f);
    src.noise.amplitude = 0.5f;
    src.noise.scale = 0.05f;
    src.noise.speed = 2.f;
    src.noise.seed = 7;
    s.sources.push_back(src);
    return s;
}

}  // namespace stoke
