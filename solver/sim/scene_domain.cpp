// The scene's "domain" block (docs/scenes.md, "Domain" and "Boundary"): the box, its voxel size or
// resolution, and each face's boundary condition, checked for an inflow that blows outwards and,
// in a closed box, for a net flux the projection cannot hold.
#include "solver/sim/scene_blocks.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace stoke {
namespace scene_blocks {
namespace {

constexpr int kMaxCellsPerAxis = 16384;
constexpr double kMaxCells = 2147483647.0;  // cell indices and counts stay within a signed int
constexpr double kCubicTolerance = 1e-4;    // relative spread of (max - min) / resolution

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

}  // namespace

void readDomain(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    const JsonObject domain(r, root.require("domain"), root.child("domain"),
                            {"min", "max", "voxel_size", "resolution", "boundary", "sparse"});
    readDomainGrid(r, domain, scene);
    readBoundary(r, domain, scene);
    readSparse(r, domain, scene);
}

}  // namespace scene_blocks
}  // namespace stoke
