// Scene files: JSON (RFC 8259) read through solver/io/json_reader.h and validated key by key.
// Every message names the file and the RFC 6901 JSON pointer of the offending value; unknown and
// duplicate keys are errors, as pbrt-v4 reports parameters nothing read (paramdict.cpp).
// docs/scenes.md is the reference for every key.
#include "solver/sim/scene_loader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "solver/anim/gltf_rig.h"
#include "solver/anim/mesh_file.h"
#include "solver/anim/obj_mesh.h"
#include "solver/core/errors.h"
#include "solver/io/json_reader.h"

namespace stoke {
namespace {

using json = nlohmann::json;

constexpr int kMaxCellsPerAxis = 16384;
constexpr double kMaxCells = 2147483647.0;  // cell indices and counts stay within a signed int
constexpr double kCubicTolerance = 1e-4;    // relative spread of (max - min) / resolution

// Names end up in file names (DIR/cache/<name>.0001.vdb) and in logs.
std::string readName(const JsonReader& r, const json& v, const std::string& ptr)
{
    const char* phrase = "a non-empty name without '/', '\\' or control characters";
    if (!v.is_string()) {
        r.expected(ptr, phrase, v);
    }
    const std::string s = v.get<std::string>();
    const bool bad = s.empty() || std::any_of(s.begin(), s.end(), [](char c) {
        return c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20;
    });
    if (bad) {
        r.expected(ptr, phrase, v);
    }
    return s;
}

// --- sections --------------------------------------------------------------------------------

// max > min on every axis; reported at the component of `max` that fails.
void checkBoxOrder(const JsonReader& r, const JsonObject& o, const Vec3& lo, const Vec3& hi)
{
    for (int a = 0; a < 3; ++a) {
        if (!(hi[a] > lo[a])) {
            const json& maxV = o.require("max");
            r.expected(childPointer(o.child("max"), size_t(a)),
                       "a number of meters greater than min[" + std::to_string(a) + "] (" +
                           dumpShort(o.require("min")[size_t(a)]) + ")",
                       maxV[size_t(a)]);
        }
    }
}

Shape readShape(const JsonReader& r, const json& v, const std::string& ptr)
{
    const JsonObject o(r, v, ptr, "a shape object");
    Shape s;
    const int type = r.choice(o.require("type"), o.child("type"), {"sphere", "box", "capsule"});
    s.type = type == 0 ? ShapeType::Sphere : (type == 1 ? ShapeType::Box : ShapeType::Capsule);
    if (s.type == ShapeType::Capsule) {
        o.allowOnly({"type", "a", "b", "radius"});
        s.a = r.vec3(o.require("a"), o.child("a"), "m");
        s.b = r.vec3(o.require("b"), o.child("b"), "m");
        s.radius = float(r.number(o.require("radius"), o.child("radius"),
                                  "a positive number of meters", [](double x) { return x > 0; }));
    } else if (s.type == ShapeType::Sphere) {
        o.allowOnly({"type", "center", "radius"});
        s.center = r.vec3(o.require("center"), o.child("center"), "m");
        s.radius = float(r.number(o.require("radius"), o.child("radius"),
                                  "a positive number of meters", [](double x) { return x > 0; }));
    } else {
        o.allowOnly({"type", "min", "max"});
        s.min = r.vec3(o.require("min"), o.child("min"), "m");
        s.max = r.vec3(o.require("max"), o.child("max"), "m");
        checkBoxOrder(r, o, s.min, s.max);
    }
    return s;
}

// Whether the shape reaches into the box [lo, hi] (closed sets).
bool shapeMeetsBox(const Shape& s, const Vec3& lo, const Vec3& hi)
{
    if (s.type == ShapeType::Capsule) {
        // The capsule's bounding box is conservative: close enough for a placement check.
        Vec3 blo, bhi;
        s.bounds(&blo, &bhi);
        for (int a = 0; a < 3; ++a)
            if (bhi[a] < lo[a] || blo[a] > hi[a]) return false;
        return true;
    }
    if (s.type == ShapeType::Box) {
        for (int a = 0; a < 3; ++a) {
            if (s.max[a] < lo[a] || s.min[a] > hi[a]) {
                return false;
            }
        }
        return true;
    }
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double c = s.center[a];
        const double e = c < lo[a] ? lo[a] - c : (c > hi[a] ? c - hi[a] : 0.0);
        d2 += e * e;
    }
    return d2 <= double(s.radius) * double(s.radius);
}

void readDomainGrid(const JsonReader& r, const JsonObject& d, Scene* scene)
{
    const Vec3 lo = r.vec3(d.require("min"), d.child("min"), "m");
    const Vec3 hi = r.vec3(d.require("max"), d.child("max"), "m");
    checkBoxOrder(r, d, lo, hi);
    const bool hasVoxel = d.has("voxel_size");
    const bool hasRes = d.has("resolution");
    if (hasVoxel == hasRes) {
        r.fail(d.ptr(), "give exactly one of \"voxel_size\" and \"resolution\"");
    }
    GridSpec& g = scene->grid;
    g.origin = lo;
    int n[3];
    if (hasVoxel) {
        const std::string ptr = d.child("voxel_size");
        const json& v = *d.find("voxel_size");
        const double h = r.number(v, ptr, "a positive number of meters",
                                  [](double x) { return float(x) > 0.f; });
        for (int a = 0; a < 3; ++a) {
            const double cells = std::round((double(hi[a]) - double(lo[a])) / h);
            if (cells > kMaxCellsPerAxis) {
                r.fail(ptr, "expected a voxel size giving at most " +
                                std::to_string(kMaxCellsPerAxis) + " cells per axis, got " +
                                dumpShort(v) + " (" + formatNumber(cells) + " cells along " +
                                "xyz"[a] + ")");
            }
            // The domain's max corner snaps to min + n * voxel_size.
            n[a] = std::max(1, int(cells));
        }
        g.dx = float(h);
    } else {
        const std::string ptr = d.child("resolution");
        const json& v = *d.find("resolution");
        if (!v.is_array() || v.size() != 3) {
            r.expected(ptr, "an array of 3 integers (cells)", v);
        }
        double h[3];
        for (int a = 0; a < 3; ++a) {
            const std::string p = childPointer(ptr, size_t(a));
            const json& e = v[size_t(a)];
            constexpr unsigned long long kMax = kMaxCellsPerAxis;
            const bool tooMany = (e.is_number_unsigned() && e.get<unsigned long long>() > kMax);
            n[a] = int(r.integer(e, p,
                                 tooMany ? "an integer <= " + std::to_string(kMaxCellsPerAxis) +
                                               " (cells per axis)"
                                         : std::string("an integer >= 4"),
                                 4, kMaxCellsPerAxis));
            h[a] = (double(hi[a]) - double(lo[a])) / n[a];
        }
        const double hMin = std::min(h[0], std::min(h[1], h[2]));
        const double hMax = std::max(h[0], std::max(h[1], h[2]));
        if (hMax - hMin > kCubicTolerance * hMax) {
            r.expected(ptr,
                       "a resolution giving cubic voxels ((max - min) / resolution equal on all "
                       "axes within 1e-4 relative)",
                       v);
        }
        g.dx = float((h[0] + h[1] + h[2]) / 3.0);
    }
    if (double(n[0]) * n[1] * n[2] > kMaxCells) {
        r.fail(d.ptr(), "the grid has " + formatNumber(double(n[0]) * n[1] * n[2]) +
                            " cells, more than the 2147483647 a run can index");
    }
    g.nx = n[0];
    g.ny = n[1];
    g.nz = n[2];
}

FaceBoundary readFace(const JsonReader& r, const json& v, const std::string& ptr)
{
    const JsonObject o(r, v, ptr, "a boundary object");
    FaceBoundary f;
    const int type = r.choice(o.require("type"), o.child("type"), {"wall", "open", "inflow"});
    if (type == 0) {
        o.allowOnly({"type", "slip", "velocity"});
        f.type = BoundaryType::Wall;
        readOptional(o, "slip", &f.noSlip, [&](const json& s, const std::string& p) {
            return r.choice(s, p, {"free", "no"}) == 1;
        });
        readOptional(o, "velocity", &f.velocity,
                     [&](const json& s, const std::string& p) { return r.vec3(s, p, "m/s"); });
    } else if (type == 1) {
        o.allowOnly({"type"});
        f.type = BoundaryType::Open;
    } else {
        o.allowOnly({"type", "velocity"});
        f.type = BoundaryType::Inflow;
        f.velocity = r.vec3(o.require("velocity"), o.child("velocity"), "m/s");
    }
    return f;
}

void readBoundary(const JsonReader& r, const JsonObject& d, Scene* scene)
{
    const json* bv = d.find("boundary");
    if (!bv) {
        return;  // every face a free-slip wall at rest (FaceBoundary's defaults)
    }
    const JsonObject b(r, *bv, d.child("boundary"), {"default", "x-", "x+", "y-", "y+", "z-", "z+"});
    // Where each face's settings came from, for messages about it.
    std::string source[6];
    const json* sourceJson[6] = {};
    FaceBoundary fallback;
    std::string fallbackPtr;
    const json* fallbackJson = b.find("default");
    if (fallbackJson) {
        fallbackPtr = b.child("default");
        fallback = readFace(r, *fallbackJson, fallbackPtr);
    }
    for (int face = 0; face < 6; ++face) {
        if (const json* fv = b.find(faceName(face))) {
            source[face] = b.child(faceName(face));
            sourceJson[face] = fv;
            scene->boundary.faces[face] = readFace(r, *fv, source[face]);
        } else {
            source[face] = fallbackPtr;
            sourceJson[face] = fallbackJson;
            scene->boundary.faces[face] = fallback;
        }
    }

    // An inflow blows into the domain: its velocity's normal component points inwards.
    const GridSpec& g = scene->grid;
    const Vec3 extent = g.maxCorner() - g.origin;
    bool hasOpen = false;
    double netInflow = 0.0, totalFlux = 0.0;  // m^3/s through prescribed faces
    for (int face = 0; face < 6; ++face) {
        const FaceBoundary& f = scene->boundary.faces[face];
        const int axis = face / 2;
        const double inward = (face % 2 == 0 ? 1.0 : -1.0) * f.velocity[axis];
        if (f.type == BoundaryType::Open) {
            hasOpen = true;
            continue;
        }
        if (f.type == BoundaryType::Inflow && !(inward > 0.0)) {
            r.expected(source[face] + "/velocity",
                       std::string("a velocity (m/s) pointing into the domain through face ") +
                           faceName(face) + " (component " + std::to_string(axis) +
                           (face % 2 == 0 ? " > 0" : " < 0") + ")",
                       sourceJson[face]->at("velocity"));
        }
        const double area = double(extent[(axis + 1) % 3]) * double(extent[(axis + 2) % 3]);
        netInflow += inward * area;
        totalFlux += std::fabs(inward) * area;
    }
    // Without an open face, the projection's Poisson problem only has a solution when what the
    // walls and inflows push in sums to zero (the divergence theorem).
    if (!hasOpen && std::fabs(netInflow) > 1e-6 * totalFlux) {
        r.fail(b.ptr(), "no face is \"open\", yet the walls and inflows push a net " +
                            formatNumber(netInflow) +
                            " m^3/s into the domain, which a divergence-free flow cannot hold");
    }
}

void readTime(const JsonReader& r, const JsonObject& root, TimeSettings* t)
{
    const json* tv = root.find("time");
    if (!tv) {
        return;
    }
    const JsonObject o(r, *tv, root.child("time"),
                       {"fps", "start_frame", "end_frame", "cfl", "max_substeps"});
    constexpr long long kMaxInt = std::numeric_limits<int>::max();
    readOptional(o, "fps", &t->fps, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number of frames per second > 0",
                        [](double x) { return float(x) > 0.f; });
    });
    readOptional(o, "start_frame", &t->startFrame, [&](const json& v, const std::string& p) {
        return r.integer(v, p, "an integer frame number >= 0", 0, kMaxInt);
    });
    if (const json* ev = o.find("end_frame")) {
        t->endFrame = int(r.integer(*ev, o.child("end_frame"),
                                    "an integer frame number >= start_frame (" +
                                        std::to_string(t->startFrame) + ")",
                                    t->startFrame, kMaxInt));
    } else if (t->endFrame < t->startFrame) {
        r.expected(o.child("start_frame"),
                   "an integer frame number <= end_frame (" + std::to_string(t->endFrame) +
                       ", the default)",
                   *o.find("start_frame"));
    }
    readOptional(o, "cfl", &t->cfl, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a CFL number > 0 (cells per substep)",
                        [](double x) { return float(x) > 0.f; });
    });
    readOptional(o, "max_substeps", &t->maxSubsteps, [&](const json& v, const std::string& p) {
        return r.integer(v, p, "an integer >= 1 (substeps per frame)", 1, kMaxInt);
    });
}

void readGas(const JsonReader& r, const JsonObject& root, GasSettings* gas)
{
    const json* gv = root.find("gas");
    if (!gv) {
        return;
    }
    const JsonObject o(r, *gv, root.child("gas"),
                       {"advection", "ambient_temperature", "buoyancy", "vorticity", "viscosity",
                        "dissipation"});
    const auto nonNegative = [](double x) { return x >= 0; };
    readOptional(o, "advection", &gas->advection, [&](const json& v, const std::string& p) {
        return r.choice(v, p, {"maccormack", "semi-lagrangian"}) == 0
                   ? AdvectionScheme::MacCormack
                   : AdvectionScheme::SemiLagrangian;
    });
    readOptional(o, "ambient_temperature", &gas->ambientTemperature,
                 [&](const json& v, const std::string& p) {
                     return r.number(v, p, "a temperature in kelvin > 0",
                                     [](double x) { return float(x) > 0.f; });
                 });
    if (const json* bv = o.find("buoyancy")) {
        const JsonObject b(r, *bv, o.child("buoyancy"), {"density", "temperature"});
        readOptional(b, "density", &gas->buoyancyDensity, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a number >= 0 (m/s^2 per unit density)", nonNegative);
        });
        readOptional(b, "temperature", &gas->buoyancyTemperature,
                     [&](const json& v, const std::string& p) {
                         return r.number(v, p, "a number >= 0 (m/s^2 per kelvin)", nonNegative);
                     });
    }
    readOptional(o, "vorticity", &gas->vorticity, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (confinement strength, dimensionless)", nonNegative);
    });
    readOptional(o, "viscosity", &gas->viscosity, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a kinematic viscosity >= 0 (m^2/s)", nonNegative);
    });
    if (const json* dv = o.find("dissipation")) {
        const JsonObject d(r, *dv, o.child("dissipation"), {"density", "temperature"});
        readOptional(d, "density", &gas->dissipationDensity,
                     [&](const json& v, const std::string& p) {
                         return r.number(v, p, "a rate >= 0 (1/s)", nonNegative);
                     });
        readOptional(d, "temperature", &gas->dissipationTemperature,
                     [&](const json& v, const std::string& p) {
                         return r.number(v, p, "a rate >= 0 (1/s)", nonNegative);
                     });
    }
}

void readPressure(const JsonReader& r, const JsonObject& root, PressureSettings* ps)
{
    const json* pv = root.find("pressure");
    if (!pv) {
        return;
    }
    const JsonObject o(r, *pv, root.child("pressure"), {"solver", "tolerance", "max_iterations"});
    readOptional(o, "solver", &ps->solver, [&](const json& v, const std::string& p) {
        return r.choice(v, p, {"mgpcg", "pcg"}) == 0 ? PressureSolverType::Mgpcg
                                                     : PressureSolverType::Pcg;
    });
    readOptional(o, "tolerance", &ps->tolerance, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a relative residual tolerance in (0, 1)",
                        [](double x) { return x > 0 && x < 1; });
    });
    readOptional(o, "max_iterations", &ps->maxIterations, [&](const json& v, const std::string& p) {
        return r.integer(v, p, "an integer >= 1 (iterations)", 1,
                         std::numeric_limits<int>::max());
    });
}

SourceNoise readNoise(const JsonReader& r, const json& v, const std::string& ptr)
{
    const JsonObject o(r, v, ptr, {"amplitude", "scale", "speed", "seed"});
    SourceNoise n;
    readOptional(o, "amplitude", &n.amplitude, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number in [0, 1] (fraction of the rates)",
                        [](double a) { return a >= 0 && a <= 1; });
    });
    readOptional(o, "scale", &n.scale, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a positive number of meters",
                        [](double a) { return float(a) > 0.f; });
    });
    readOptional(o, "speed", &n.speed, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (1/s)", [](double a) { return a >= 0; });
    });
    readOptional(o, "seed", &n.seed, [&](const json& x, const std::string& p) {
        return r.integer(x, p, "an integer in [0, 4294967295]", 0, 4294967295LL);
    });
    return n;
}

void checkInsideDomain(const JsonReader& r, const Shape& s, const Scene& scene, const std::string& ptr)
{
    if (!shapeMeetsBox(s, scene.grid.origin, scene.grid.maxCorner())) {
        r.fail(ptr, "the shape lies entirely outside the domain");
    }
}

void checkUniqueName(const JsonReader& r, const std::vector<std::string>& names,
                     const std::string& listPtr, size_t index, const std::string& ptr)
{
    for (size_t i = 0; i < index; ++i) {
        if (names[i] == names[index]) {
            r.fail(ptr, "duplicate name \"" + names[index] + "\" (also " +
                            childPointer(listPtr, i) + ")");
        }
    }
}

void readEmbers(const JsonReader& r, const json& v, const std::string& ptr, EmberSettings* e)
{
    const JsonObject o(r, v, ptr,
                       {"rate", "lifetime", "drag", "buoyancy", "cooling_rate", "death_temperature", "speed_jitter",
                        "integrator", "seed", "max_particles"});
    e->enabled = true;
    const auto positive = [](double x) { return float(x) > 0.f; };
    const auto nonNegative = [](double x) { return x >= 0; };
    readOptional(o, "rate", &e->rate, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (particles per unit of fuel burned per m^3)", nonNegative);
    });
    readOptional(o, "lifetime", &e->lifetime, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a time > 0 (s)", positive);
    });
    readOptional(o, "drag", &e->drag, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a rate >= 0 (1/s)", nonNegative);
    });
    readOptional(o, "buoyancy", &e->buoyancy, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (m/s^2 per kelvin above ambient)", nonNegative);
    });
    readOptional(o, "cooling_rate", &e->coolingRate, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a rate >= 0 (1/s)", nonNegative);
    });
    readOptional(o, "death_temperature", &e->deathTemperatureK, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a temperature in kelvin > 0", positive);
    });
    readOptional(o, "speed_jitter", &e->speedJitter, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a speed >= 0 (m/s)", nonNegative);
    });
    readOptional(o, "integrator", &e->integrator, [&](const json& v, const std::string& p) {
        return r.choice(v, p, {"rk2", "rk3"}) == 0 ? ParticleIntegrator::Rk2 : ParticleIntegrator::Rk3;
    });
    readOptional(o, "seed", &e->seed, [&](const json& v, const std::string& p) {
        return uint32_t(r.integer(v, p, "an integer seed >= 0", 0, 4294967295LL));
    });
    readOptional(o, "max_particles", &e->maxParticles, [&](const json& v, const std::string& p) {
        // ids are stored as int32 in the VDB points grid (what Houdini reads), so the cap stays below 2^31
        return size_t(r.integer(v, p, "an integer from 1 to 100000000", 1, 100000000));
    });
}

void readFrameRange(const JsonReader& r, const JsonObject& o, const Scene& scene, int* start, int* end);

void readLiquid(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    const json* lv = root.find("liquid");
    if (!lv) {
        return;
    }
    LiquidSettings& liq = scene->liquid;
    liq.enabled = true;
    const JsonObject o(r, *lv, root.child("liquid"),
                       {"method", "flip_ratio", "particles_per_cell", "seed", "regions", "sources", "surface"});
    readOptional(o, "method", &liq.method, [&](const json& v, const std::string& p) {
        return r.choice(v, p, {"flip", "apic"}) == 0 ? LiquidMethod::Flip : LiquidMethod::Apic;
    });
    readOptional(o, "flip_ratio", &liq.flipRatio, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a FLIP fraction from 0 (PIC) to 1 (FLIP)", [](double x) { return x >= 0 && x <= 1; });
    });
    readOptional(o, "particles_per_cell", &liq.particlesPerCell, [&](const json& v, const std::string& p) {
        return int(r.integer(v, p, "an integer from 1 to 64", 1, 64));
    });
    readOptional(o, "seed", &liq.seed, [&](const json& v, const std::string& p) {
        return uint32_t(r.integer(v, p, "an integer from 0 to 4294967295", 0, 4294967295LL));
    });
    if (const json* rv = o.find("regions")) {
        const std::string p = o.child("regions");
        if (!rv->is_array()) {
            r.expected(p, "an array of shapes", *rv);
        }
        for (size_t i = 0; i < rv->size(); ++i) {
            const Shape s = readShape(r, (*rv)[i], childPointer(p, i));
            checkInsideDomain(r, s, *scene, childPointer(p, i));
            liq.regions.push_back(s);
        }
    }
    if (const json* sv = o.find("sources")) {
        const std::string listPtr = o.child("sources");
        if (!sv->is_array()) {
            r.expected(listPtr, "an array of liquid source objects", *sv);
        }
        std::vector<std::string> names;
        for (size_t i = 0; i < sv->size(); ++i) {
            const std::string ptr = childPointer(listPtr, i);
            const JsonObject so(r, (*sv)[i], ptr, {"name", "shape", "velocity", "frames"}, "a liquid source object");
            LiquidSource src;
            src.name = "liquid_source" + std::to_string(i);
            readOptional(so, "name", &src.name, [&](const json& v, const std::string& p) { return readName(r, v, p); });
            names.push_back(src.name);
            checkUniqueName(r, names, listPtr, i, so.child("name"));
            src.shape = readShape(r, so.require("shape"), so.child("shape"));
            checkInsideDomain(r, src.shape, *scene, so.child("shape"));
            readOptional(so, "velocity", &src.velocity,
                         [&](const json& v, const std::string& p) { return r.vec3(v, p, "m/s"); });
            readFrameRange(r, so, *scene, &src.startFrame, &src.endFrame);
            liq.sources.push_back(src);
        }
    }
    if (liq.regions.empty() && liq.sources.empty()) {
        r.fail(root.child("liquid"), "a liquid needs at least one of \"regions\" or \"sources\"");
    }
    if (const json* fv = o.find("surface")) {
        const JsonObject so(r, *fv, o.child("surface"), {"radius", "smoothing"});
        readOptional(so, "radius", &liq.surfaceRadius, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a particle radius in cells, from 0.5 to 4",
                            [](double x) { return x >= 0.5 && x <= 4; });
        });
        readOptional(so, "smoothing", &liq.surfaceSmoothing, [&](const json& v, const std::string& p) {
            return int(r.integer(v, p, "a number of smoothing passes from 0 to 8", 0, 8));
        });
    }
    if (scene->fire.enabled) {
        r.fail(root.child("liquid"), "a scene is either a liquid or a gas with fire, not both");
    }
}

void readFire(const JsonReader& r, const JsonObject& root, FireSettings* fire)
{
    const json* fv = root.find("fire");
    if (!fv) {
        return;
    }
    fire->enabled = true;
    const JsonObject o(r, *fv, root.child("fire"),
                       {"ignition_temperature", "max_temperature", "burn_rate", "heat_release", "smoke_yield",
                        "flame_lifetime", "expansion", "cooling", "flame_vorticity", "embers"});
    const auto positive = [](double x) { return float(x) > 0.f; };
    const auto nonNegative = [](double x) { return x >= 0; };
    readOptional(o, "ignition_temperature", &fire->ignitionTemperatureK,
                 [&](const json& v, const std::string& p) {
                     return r.number(v, p, "a temperature in kelvin > 0", positive);
                 });
    readOptional(o, "max_temperature", &fire->maxTemperatureK, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a temperature in kelvin > 0", positive);
    });
    readOptional(o, "burn_rate", &fire->burnRate, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a rate > 0 (1/s)", positive);
    });
    readOptional(o, "heat_release", &fire->heatRelease, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (kelvin per unit of fuel burned)", nonNegative);
    });
    readOptional(o, "smoke_yield", &fire->smokeYield, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (density per unit of fuel burned)", nonNegative);
    });
    readOptional(o, "flame_lifetime", &fire->flameLifetime, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a time > 0 (s)", positive);
    });
    readOptional(o, "expansion", &fire->expansion, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (m^3 of gas per unit of fuel burned)", nonNegative);
    });
    readOptional(o, "flame_vorticity", &fire->flameVorticity, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (extra confinement strength in flames)", nonNegative);
    });
    if (const json* cv = o.find("cooling")) {
        const JsonObject c(r, *cv, o.child("cooling"), {"model", "rate"});
        readOptional(c, "model", &fire->cooling, [&](const json& v, const std::string& p) {
            return r.choice(v, p, {"radiative", "newtonian"}) == 0 ? CoolingModel::Radiative
                                                                    : CoolingModel::Newtonian;
        });
        readOptional(c, "rate", &fire->coolingRate, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a rate >= 0 (1/s)", nonNegative);
        });
    }
    if (const json* ev = o.find("embers")) readEmbers(r, *ev, o.child("embers"), &fire->embers);
    if (!(fire->maxTemperatureK > fire->ignitionTemperatureK)) {
        r.fail(o.child("max_temperature"), "must be above ignition_temperature (" +
                                               std::to_string(int(fire->ignitionTemperatureK)) + " K)");
    }
}

// An emitter's optional "frames": [start, end]; without it, every frame of the run (frame 0
// included when the run starts there).
void readFrameRange(const JsonReader& r, const JsonObject& o, const Scene& scene, int* start, int* end)
{
    const json* fv = o.find("frames");
    if (!fv) {
        *start = std::min(*start, scene.time.startFrame);
        return;
    }
    const std::string p = o.child("frames");
    const char* phrase = "an array of 2 integer frames [start, end], 0 <= start <= end";
    if (!fv->is_array() || fv->size() != 2) {
        r.expected(p, phrase, *fv);
    }
    constexpr long long kMaxInt = std::numeric_limits<int>::max();
    *start = int(r.integer((*fv)[0], childPointer(p, size_t(0)), "an integer frame number >= 0", 0, kMaxInt));
    *end = int(r.integer((*fv)[1], childPointer(p, size_t(1)),
                         "an integer frame number >= start (" + std::to_string(*start) + ")", *start, kMaxInt));
}

void readSources(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    const json* sv = root.find("sources");
    if (!sv) {
        return;
    }
    const std::string listPtr = root.child("sources");
    if (!sv->is_array()) {
        r.expected(listPtr, "an array of source objects", *sv);
    }
    std::vector<std::string> names;
    for (size_t i = 0; i < sv->size(); ++i) {
        const std::string ptr = childPointer(listPtr, i);
        const JsonObject o(r, (*sv)[i], ptr,
                           {"name", "shape", "emit", "density", "fuel", "temperature", "velocity", "frames",
                            "noise"},
                           "a source object");
        Source s;
        s.name = "source" + std::to_string(i);
        readOptional(o, "name", &s.name, [&](const json& v, const std::string& p) {
            return readName(r, v, p);
        });
        names.push_back(s.name);
        checkUniqueName(r, names, listPtr, i, o.child("name"));
        s.shape = readShape(r, o.require("shape"), o.child("shape"));
        checkInsideDomain(r, s.shape, *scene, o.child("shape"));
        if (!o.has("density") && !o.has("fuel") && !o.has("temperature") && !o.has("velocity")) {
            r.fail(ptr, "a source needs at least one of \"density\", \"fuel\", \"temperature\", "
                        "\"velocity\"");
        }
        readOptional(o, "emit", &s.emit, [&](const json& v, const std::string& p) {
            return r.choice(v, p, {"volume", "surface"}) == 0 ? EmitRegion::Volume : EmitRegion::Surface;
        });
        readOptional(o, "fuel", &s.fuel, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a number >= 0 (fuel per second)", [](double x) { return x >= 0; });
        });
        readOptional(o, "density", &s.density, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a number >= 0 (density per second)",
                            [](double x) { return x >= 0; });
        });
        if (const json* tv = o.find("temperature")) {
            s.temperature = float(r.number(*tv, o.child("temperature"),
                                           "a temperature in kelvin > 0",
                                           [](double x) { return float(x) > 0.f; }));
        }
        if (const json* vv = o.find("velocity")) {
            s.velocity = r.vec3(*vv, o.child("velocity"), "m/s");
        }
        readFrameRange(r, o, *scene, &s.startFrame, &s.endFrame);
        if (const json* nv = o.find("noise")) {
            s.noise = readNoise(r, *nv, o.child("noise"));
        }
        scene->sources.push_back(std::move(s));
    }
}

// A key's rotation: a quaternion [w, x, y, z] (normalised here) or {"axis": [x, y, z], "angle_deg": a}.
void readKeyRotation(const JsonReader& r, const json& v, const std::string& ptr, TransformKey* key)
{
    double q[4] = {1.0, 0.0, 0.0, 0.0};
    if (v.is_object()) {
        const JsonObject o(r, v, ptr, {"axis", "angle_deg"});
        const Vec3 axis = r.vec3(o.require("axis"), o.child("axis"), "a direction");
        const double n = std::sqrt(double(dot(axis, axis)));
        if (!(n > 0.0)) {
            r.expected(o.child("axis"), "a non-zero direction", o.require("axis"));
        }
        const double angle = r.number(o.require("angle_deg"), o.child("angle_deg"), "an angle in degrees",
                                      [](double) { return true; }) * M_PI / 180.0;
        q[0] = std::cos(angle / 2);
        for (int a = 0; a < 3; ++a) {
            q[a + 1] = std::sin(angle / 2) * double(axis[a]) / n;
        }
    } else {
        const char* phrase = "a non-zero quaternion [w, x, y, z] or an {\"axis\", \"angle_deg\"} object";
        if (!v.is_array() || v.size() != 4) {
            r.expected(ptr, phrase, v);
        }
        double n2 = 0.0;
        for (size_t a = 0; a < 4; ++a) {
            if (!v[a].is_number() || !std::isfinite(v[a].get<double>())) {
                r.expected(ptr, phrase, v);
            }
            q[a] = v[a].get<double>();
            n2 += q[a] * q[a];
        }
        if (!(n2 > 1e-12)) {
            r.expected(ptr, phrase, v);
        }
        for (double& c : q) {
            c /= std::sqrt(n2);
        }
    }
    std::copy(q, q + 4, key->rotate);
}

ColliderAnimation readAnimation(const JsonReader& r, const json& v, const std::string& ptr)
{
    const JsonObject o(r, v, ptr, {"interpolation", "keys"}, "an animation object");
    ColliderAnimation anim;
    readOptional(o, "interpolation", &anim.interpolation, [&](const json& x, const std::string& p) {
        const int c = r.choice(x, p, {"linear", "step", "smooth"});
        return c == 0 ? Interpolation::Linear : (c == 1 ? Interpolation::Step : Interpolation::Smooth);
    });
    const json& kv = o.require("keys");
    const std::string keysPtr = o.child("keys");
    if (!kv.is_array() || kv.empty()) {
        r.expected(keysPtr, "a non-empty array of key objects", kv);
    }
    for (size_t i = 0; i < kv.size(); ++i) {
        const JsonObject k(r, kv[i], childPointer(keysPtr, i), {"time", "translate", "rotate", "scale"},
                           "a key object");
        TransformKey key;
        if (i == 0) {
            key.timeSeconds = r.number(k.require("time"), k.child("time"), "a time in seconds",
                                       [](double) { return true; });
        } else {
            const double prev = anim.keys.back().timeSeconds;
            key.timeSeconds = r.number(k.require("time"), k.child("time"),
                                       "a time in seconds greater than the previous key's (" +
                                           formatNumber(prev) + ")",
                                       [&](double x) { return x > prev; });
        }
        readOptional(k, "translate", &key.translate,
                     [&](const json& x, const std::string& p) { return r.vec3(x, p, "m"); });
        if (const json* rv = k.find("rotate")) {
            readKeyRotation(r, *rv, k.child("rotate"), &key);
        }
        if (const json* sv = k.find("scale")) {
            const std::string p = k.child("scale");
            key.scale = r.vec3(*sv, p, "scale factors");
            if (!(key.scale.x > 0.f && key.scale.y > 0.f && key.scale.z > 0.f)) {
                r.expected(p, "an array of 3 scale factors > 0", *sv);
            }
        }
        anim.keys.push_back(key);
    }
    return anim;
}

// The bounding box of the shape posed by `key` (translate + rotate (scale * p)).
Shape posedBounds(const Shape& s, const TransformKey& key)
{
    Vec3 lo, hi;
    s.bounds(&lo, &hi);
    const double w = key.rotate[0], x = key.rotate[1], y = key.rotate[2], z = key.rotate[3];
    const double m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                            {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                            {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    Shape out;
    out.type = ShapeType::Box;
    out.min = Vec3(std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max());
    out.max = -out.min;
    for (int c = 0; c < 8; ++c) {
        const double p[3] = {double(c & 1 ? hi.x : lo.x) * key.scale.x, double(c & 2 ? hi.y : lo.y) * key.scale.y,
                             double(c & 4 ? hi.z : lo.z) * key.scale.z};
        for (int a = 0; a < 3; ++a) {
            const float q = float(m[a][0] * p[0] + m[a][1] * p[1] + m[a][2] * p[2] + key.translate[a]);
            out.min[a] = std::min(out.min[a], q);
            out.max[a] = std::max(out.max[a], q);
        }
    }
    return out;
}

// colliders[].shape {"type": "mesh", "file": ...}: the file resolved against the scene's folder
// and loaded once here, so that a missing or broken mesh, or a clip the file lacks, stops the run
// before it starts with the file named.
void readMeshCollider(const JsonReader& r, const JsonObject& o, ColliderSpec* c)
{
    const JsonObject shape(r, o.require("shape"), o.child("shape"), {"type", "file"}, "a shape object");
    const json& fv = shape.require("file");
    const std::string fp = shape.child("file");
    if (!fv.is_string() || fv.get<std::string>().empty()) {
        r.expected(fp, "a mesh file path (.obj, .gltf or .glb)", fv);
    }
    namespace fs = std::filesystem;
    fs::path file(fv.get<std::string>());
    if (file.is_relative()) {
        file = fs::path(r.file()).parent_path() / file;
    }
    c->meshFile = file.lexically_normal().string();
    const MeshFileKind kind = meshFileKind(c->meshFile);
    if (kind == MeshFileKind::Unknown) {
        r.fail(fp, "\"" + fv.get<std::string>() + "\" is not a mesh file this version reads (.obj, .gltf or .glb)");
    }
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
        r.fail(fp, "no such mesh file " + c->meshFile);
    }
    try {
        if (kind == MeshFileKind::Obj) {
            readObjMesh(c->meshFile);
            if (o.has("clip")) {
                r.fail(o.child("clip"), c->meshFile + " is an OBJ mesh, which has no skin or clips: a clip needs glTF");
            }
            return;
        }
        const Rig rig = Rig::load(c->meshFile);
        const json* cv = o.find("clip");
        if (!cv) {
            return;
        }
        const std::string cp = o.child("clip");
        const JsonObject clip(r, *cv, cp, {"name", "offset", "speed"}, "a clip object");
        ClipSpec spec;
        spec.name = readName(r, clip.require("name"), clip.child("name"));
        readOptional(clip, "offset", &spec.offsetSeconds, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a time offset in seconds", [](double) { return true; });
        });
        readOptional(clip, "speed", &spec.speed, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a playback rate > 0", [](double x) { return x > 0; });
        });
        if (!rig.skinned()) {
            r.fail(cp, c->meshFile + " has no skin, so clip \"" + spec.name + "\" cannot pose it");
        }
        if (rig.findClip(spec.name) < 0) {
            std::string names;
            for (const RigClip& k : rig.clips()) {
                names += (names.empty() ? "\"" : ", \"") + k.name + "\"";
            }
            r.fail(clip.child("name"), c->meshFile + " has no animation clip named \"" + spec.name + "\" (" +
                                           (names.empty() ? std::string("it has none") : "it has " + names) + ")");
        }
        c->clip = spec;
    } catch (const SceneError& e) {
        if (std::string(e.what()).rfind(r.file() + ":", 0) == 0) {
            throw;  // already one of ours, with the pointer
        }
        r.fail(fp, e.what());
    }
}

ColliderEmit readColliderEmit(const JsonReader& r, const json& v, const std::string& ptr, const Scene& scene)
{
    const JsonObject o(r, v, ptr, {"density", "fuel", "temperature", "frames"}, "an emit object");
    if (!o.has("density") && !o.has("fuel") && !o.has("temperature")) {
        r.fail(ptr, "a collider's emit needs at least one of \"density\", \"fuel\", \"temperature\"");
    }
    ColliderEmit e;
    readOptional(o, "density", &e.density, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (density per second)", [](double d) { return d >= 0; });
    });
    readOptional(o, "fuel", &e.fuel, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (fuel per second)", [](double d) { return d >= 0; });
    });
    if (const json* tv = o.find("temperature")) {
        e.temperature = float(r.number(*tv, o.child("temperature"), "a temperature in kelvin > 0",
                                       [](double x) { return float(x) > 0.f; }));
    }
    readFrameRange(r, o, scene, &e.startFrame, &e.endFrame);
    return e;
}

void readColliders(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    const json* cv = root.find("colliders");
    if (!cv) {
        return;
    }
    const std::string listPtr = root.child("colliders");
    if (!cv->is_array()) {
        r.expected(listPtr, "an array of collider objects", *cv);
    }
    std::vector<std::string> names;
    for (size_t i = 0; i < cv->size(); ++i) {
        const std::string ptr = childPointer(listPtr, i);
        const JsonObject o(r, (*cv)[i], ptr, {"name", "shape", "animation", "clip", "thickness", "emit"},
                           "a collider object");
        ColliderSpec c;
        c.name = "collider" + std::to_string(i);
        readOptional(o, "name", &c.name, [&](const json& v, const std::string& p) {
            return readName(r, v, p);
        });
        names.push_back(c.name);
        checkUniqueName(r, names, listPtr, i, o.child("name"));
        const json& sv = o.require("shape");
        const bool mesh = sv.is_object() && sv.contains("type") && sv["type"] == "mesh";
        if (mesh) {
            readMeshCollider(r, o, &c);
            readOptional(o, "thickness", &c.thickness, [&](const json& v, const std::string& p) {
                return r.number(v, p, "a thickness >= 0 in meters", [](double x) { return x >= 0; });
            });
        } else {
            c.shape = readShape(r, sv, o.child("shape"));
            if (o.has("clip")) {
                r.fail(o.child("clip"), "a clip poses a glTF mesh: give the collider a shape {\"type\": \"mesh\"}");
            }
            if (o.has("thickness")) {
                r.fail(o.child("thickness"), "thickness applies to mesh colliders only");
            }
        }
        if (const json* av = o.find("animation")) {
            c.animation = readAnimation(r, *av, o.child("animation"));
            // The shape is given in the collider's own frame: it must reach the domain at some key.
            const std::vector<TransformKey>& keys = c.animation.keys;
            const bool meets = mesh || std::any_of(keys.begin(), keys.end(), [&](const TransformKey& k) {
                return shapeMeetsBox(posedBounds(c.shape, k), scene->grid.origin, scene->grid.maxCorner());
            });
            if (!meets) {
                r.fail(o.child("animation"), "the posed shape lies entirely outside the domain at every key");
            }
        } else if (!mesh) {
            checkInsideDomain(r, c.shape, *scene, o.child("shape"));
        }
        if (const json* ev = o.find("emit")) {
            c.emit = readColliderEmit(r, *ev, o.child("emit"), *scene);
        }
        scene->colliders.push_back(std::move(c));
    }
}

void readOutput(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    OutputSettings& out = scene->output;
    out.dir = "out/" + scene->name;
    out.fields = sceneFieldNames(*scene);
    const json* ov = root.find("output");
    if (!ov) {
        return;
    }
    const JsonObject o(r, *ov, root.child("output"),
                       {"dir", "fields", "half", "compression", "collider_meshes", "liquid_mesh"});
    if (const json* dv = o.find("dir")) {
        if (!dv->is_string() || dv->get<std::string>().empty()) {
            r.expected(o.child("dir"), "a non-empty directory path", *dv);
        }
        out.dir = dv->get<std::string>();
    }
    if (const json* fv = o.find("fields")) {
        const std::string p = o.child("fields");
        if (!fv->is_array() || fv->empty()) {
            r.expected(p, "a non-empty array of field names", *fv);
        }
        std::vector<std::string> all = sceneFieldNames(*scene);
        for (const std::string& n : sceneOptionalFieldNames(*scene)) {
            all.push_back(n);
        }
        out.fields.clear();
        for (size_t i = 0; i < fv->size(); ++i) {
            const json& e = (*fv)[i];
            const std::string ep = childPointer(p, i);
            const bool known = e.is_string() &&
                               std::find(all.begin(), all.end(), e.get<std::string>()) != all.end();
            if (!known) {
                std::string list;
                for (const std::string& n : all) {
                    list += (list.empty() ? "\"" : ", \"") + n + "\"";
                }
                r.expected(ep, "one of " + list, e);
            }
            const std::string name = e.get<std::string>();
            if (std::find(out.fields.begin(), out.fields.end(), name) != out.fields.end()) {
                r.fail(ep, "duplicate field \"" + name + "\"");
            }
            out.fields.push_back(name);
        }
    }
    readOptional(o, "liquid_mesh", &out.liquidMesh,
                 [&](const json& v, const std::string& p) { return r.boolean(v, p); });
    readOptional(o, "collider_meshes", &out.colliderMeshes,
                 [&](const json& v, const std::string& p) { return r.boolean(v, p); });
    readOptional(o, "half", &out.half,
                 [&](const json& v, const std::string& p) { return r.boolean(v, p); });
    readOptional(o, "compression", &out.compression, [&](const json& v, const std::string& p) {
        const int c = r.choice(v, p, {"blosc", "zip", "none"});
        return c == 0 ? Compression::Blosc : (c == 1 ? Compression::Zip : Compression::None);
    });
}

}  // namespace

Scene parseScene(const std::string& jsonText, const std::string& path)
{
    const JsonReader r(path);
    const json doc = r.parse(jsonText);
    const JsonObject root(r, doc, "",
                          {"name", "domain", "time", "gravity", "gas", "fire", "liquid", "pressure", "sources",
                           "colliders", "output", "render"},
                          "a JSON object (the scene)");
    Scene scene;
    scene.path = path;
    scene.name = std::filesystem::path(path).stem().string();
    if (scene.name.empty()) {
        scene.name = "scene";
    }
    readOptional(root, "name", &scene.name,
                 [&](const json& v, const std::string& p) { return readName(r, v, p); });
    readTime(r, root, &scene.time);
    const JsonObject domain(r, root.require("domain"), root.child("domain"),
                            {"min", "max", "voxel_size", "resolution", "boundary"});
    readDomainGrid(r, domain, &scene);
    readBoundary(r, domain, &scene);
    if (const json* gv = root.find("gravity")) {
        const std::string p = root.child("gravity");
        scene.gravity = r.vec3(*gv, p, "m/s^2");
        if (!(length(scene.gravity) > 0.f)) {
            r.expected(p, "a non-zero vector (m/s^2)", *gv);
        }
    }
    readGas(r, root, &scene.gas);
    readPressure(r, root, &scene.pressure);
    readFire(r, root, &scene.fire);
    readLiquid(r, root, &scene);
    readSources(r, root, &scene);
    readColliders(r, root, &scene);
    if (scene.fire.enabled) {
        const bool fuelled = std::any_of(scene.sources.begin(), scene.sources.end(),
                                         [](const Source& src) { return src.fuel > 0.f; }) ||
                             std::any_of(scene.colliders.begin(), scene.colliders.end(),
                                         [](const ColliderSpec& c) { return c.emit && c.emit->fuel > 0.f; });
        if (!fuelled) {
            r.fail(root.child("fire"),
                   "a fire needs fuel: give at least one source or collider \"emit\" a \"fuel\" rate > 0");
        }
    }
    readOutput(r, root, &scene);
    // The render block belongs to the renderer (render/render_settings.cpp), which validates it
    // with the same kind of messages; the solver only checks that it is an object.
    if (const json* rv = root.find("render")) {
        if (!rv->is_object()) r.expected(root.child("render"), "a JSON object (the render settings)", *rv);
        scene.renderJson = rv->dump();
    }
    return scene;
}

Scene loadScene(const std::string& path)
{
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) {
        throw SceneError(path + ": cannot read scene file (" + std::strerror(errno) + ")");
    }
    std::string text;
    char buf[65536];
    size_t got = 0;
    while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) {
        text.append(buf, got);
    }
    const bool failed = std::ferror(f) != 0;
    const int err = errno;
    std::fclose(f);
    if (failed) {
        throw SceneError(path + ": cannot read scene file (" + std::strerror(err) + ")");
    }
    return parseScene(text, path);
}

}  // namespace stoke
