#include "solver/sim/mesh_sdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/core/parallel.h"

namespace stoke {
namespace {

constexpr int kSlab = 4;  // z cells per task: each cell is written by exactly one task

// One surface crossing of a +x row of cell centres: where, and +1 entering, -1 leaving.
struct Crossing {
    uint32_t row;
    double x;
    int step;
    bool operator<(const Crossing& o) const
    {
        return row != o.row ? row < o.row : (x != o.x ? x < o.x : step < o.step);
    }
};

// Whether edge u -> v of a counter-clockwise triangle owns the points on it (the top-left rule of
// rasterisers): of two triangles sharing an edge, exactly one does, so a row through a shared
// edge or vertex crosses the surface once.
bool ownsEdge(double uy, double uz, double vy, double vz) { return vz < uz || (vz == uz && vy < uy); }

}  // namespace

double closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, double w[3])
{
    auto sub = [](const Vec3d& x, const Vec3d& y) { return Vec3d{x.x - y.x, x.y - y.y, x.z - y.z}; };
    auto dotd = [](const Vec3d& x, const Vec3d& y) { return x.x * y.x + x.y * y.y + x.z * y.z; };
    auto set = [&](double u, double v, double s) {
        w[0] = u;
        w[1] = v;
        w[2] = s;
    };
    const Vec3d ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
    const double d1 = dotd(ab, ap), d2 = dotd(ac, ap);
    const Vec3d bp = sub(p, b), cp = sub(p, c);
    const double d3 = dotd(ab, bp), d4 = dotd(ac, bp), d5 = dotd(ab, cp), d6 = dotd(ac, cp);
    const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (d1 <= 0 && d2 <= 0) {
        set(1, 0, 0);  // vertex a
    } else if (d3 >= 0 && d4 <= d3) {
        set(0, 1, 0);  // vertex b
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double v = d1 / (d1 - d3);  // edge ab
        set(1 - v, v, 0);
    } else if (d6 >= 0 && d5 <= d6) {
        set(0, 0, 1);  // vertex c
    } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double v = d2 / (d2 - d6);  // edge ac
        set(1 - v, 0, v);
    } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));  // edge bc
        set(0, 1 - v, v);
    } else {
        const double den = 1.0 / (va + vb + vc);  // the face
        const double v = vb * den, s = vc * den;
        set(1 - v - s, v, s);
    }
    const Vec3d q{w[0] * a.x + w[1] * b.x + w[2] * c.x, w[0] * a.y + w[1] * b.y + w[2] * c.y,
                  w[0] * a.z + w[1] * b.z + w[2] * c.z};
    const Vec3d d = sub(p, q);
    return dotd(d, d);
}

void buildMeshSdf(const GridSpec& grid, const TriangleMesh& mesh, float bandVoxels, float thickness, MeshSdf* out)
{
    const double h = grid.dx;
    // A shell is never thinner than a cell: of two face neighbours on either side of a surface,
    // one centre is within half a cell of it, so no face path crosses a shell that thick.
    const double half = thickness > 0.f ? std::max(0.5 * double(thickness), 0.5 * grid.dx) : 0.0;
    const double reach = double(bandVoxels) + half / h;  // cells each triangle visits around itself
    out->band = float(double(bandVoxels) * h);
    out->distance.clear();
    out->closest.clear();

    // Vertices in cell-index coordinates, where cell centres sit at integers.
    std::vector<Vec3d> q(mesh.positions.size());
    double qmin[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                      std::numeric_limits<double>::infinity()};
    double qmax[3] = {-qmin[0], -qmin[1], -qmin[2]};
    for (size_t v = 0; v < q.size(); ++v) {
        const Vec3d& p = mesh.positions[v];
        q[v] = {(p.x - grid.origin.x) / h - 0.5, (p.y - grid.origin.y) / h - 0.5, (p.z - grid.origin.z) / h - 0.5};
        const double c[3] = {q[v].x, q[v].y, q[v].z};
        for (int a = 0; a < 3; ++a) {
            qmin[a] = std::min(qmin[a], c[a]);
            qmax[a] = std::max(qmax[a], c[a]);
        }
    }
    const int n[3] = {grid.nx, grid.ny, grid.nz};
    for (int a = 0; a < 3; ++a) {
        out->lo[a] = int(std::max(0.0, std::floor(qmin[a] - reach)));
        out->hi[a] = int(std::min(double(n[a] - 1), std::ceil(qmax[a] + reach)));
    }
    if (q.empty() || out->empty()) {
        out->lo[0] = out->lo[1] = out->lo[2] = 0;
        out->hi[0] = out->hi[1] = out->hi[2] = -1;
        return;
    }
    const int* lo = out->lo;
    const int* hi = out->hi;
    const int sy = hi[1] - lo[1] + 1, sz = hi[2] - lo[2] + 1;
    const size_t cells = size_t(hi[0] - lo[0] + 1) * size_t(sy) * size_t(sz);
    std::vector<double> best(cells, std::numeric_limits<double>::infinity());
    out->closest.assign(cells, -1);

    // Triangles binned by the z slabs their reach overlaps, in index order (so ties keep the lowest).
    const int slabs = (sz + kSlab - 1) / kSlab;
    std::vector<std::vector<uint32_t>> bins(static_cast<size_t>(slabs));
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        const double z0 = std::min({q[tri[0]].z, q[tri[1]].z, q[tri[2]].z}) - reach;
        const double z1 = std::max({q[tri[0]].z, q[tri[1]].z, q[tri[2]].z}) + reach;
        const int k0 = std::max(lo[2], int(std::ceil(z0))), k1 = std::min(hi[2], int(std::floor(z1)));
        for (int s = (k0 - lo[2]) / kSlab; k0 <= k1 && s <= (k1 - lo[2]) / kSlab; ++s)
            bins[size_t(s)].push_back(uint32_t(t));
    }

    const bool signedField = thickness <= 0.f;
    parallelFor(slabs, [&](int s) {
        const int k0 = lo[2] + s * kSlab, k1 = std::min(hi[2], k0 + kSlab - 1);
        std::vector<Crossing> crossings;
        for (uint32_t t : bins[size_t(s)]) {
            const auto& tri = mesh.triangles[t];
            const Vec3d& A = q[tri[0]];
            const Vec3d& B = q[tri[1]];
            const Vec3d& C = q[tri[2]];
            int r0[3], r1[3];
            const double tmin[3] = {std::min({A.x, B.x, C.x}), std::min({A.y, B.y, C.y}), std::min({A.z, B.z, C.z})};
            const double tmax[3] = {std::max({A.x, B.x, C.x}), std::max({A.y, B.y, C.y}), std::max({A.z, B.z, C.z})};
            for (int a = 0; a < 3; ++a) {
                r0[a] = std::max(lo[a], int(std::ceil(tmin[a] - reach)));
                r1[a] = std::min(hi[a], int(std::floor(tmax[a] + reach)));
            }
            r0[2] = std::max(r0[2], k0);
            r1[2] = std::min(r1[2], k1);
            // Distances, in cell units (scaled to meters at the end). The distance to the
            // triangle's box bounds the distance to the triangle from below: cells beyond the reach,
            // or already closer to another triangle, are skipped without the exact test.
            const double reach2 = reach * reach;
            for (int k = r0[2]; k <= r1[2]; ++k) {
                const double ez = std::max({0.0, tmin[2] - k, k - tmax[2]});
                for (int j = r0[1]; j <= r1[1]; ++j) {
                    const double ey = std::max({0.0, tmin[1] - j, j - tmax[1]});
                    const double eyz = ey * ey + ez * ez;
                    if (eyz > reach2) continue;
                    for (int i = r0[0]; i <= r1[0]; ++i) {
                        const double ex = std::max({0.0, tmin[0] - i, i - tmax[0]});
                        const double bound = ex * ex + eyz;
                        const size_t at = out->index(i, j, k);
                        if (bound > reach2 || bound >= best[at]) continue;
                        double w[3];
                        const double d2 = closestPointOnTriangle({double(i), double(j), double(k)}, A, B, C, w);
                        if (d2 < best[at]) {
                            best[at] = d2;
                            out->closest[at] = int32_t(t);
                        }
                    }
                }
            }
            if (!signedField) continue;
            // Where the +x rows through this slab's cell centres cross the triangle.
            double ay = A.y, az = A.z, by = B.y, bz = B.z, cy = C.y, cz = C.z;
            double ax = A.x, bx = B.x, cx = C.x;
            double area = (by - ay) * (cz - az) - (bz - az) * (cy - ay);  // the normal's x, times 2
            if (area == 0.0) continue;                                    // edge-on to the rows
            const int step = area > 0.0 ? -1 : 1;  // a normal along +x: the row leaves the solid here
            if (area < 0.0) {
                std::swap(by, cy);
                std::swap(bz, cz);
                std::swap(bx, cx);
                area = -area;
            }
            const int j0 = std::max(lo[1], int(std::ceil(tmin[1]))), j1 = std::min(hi[1], int(std::floor(tmax[1])));
            const int kk0 = std::max(k0, int(std::ceil(tmin[2]))), kk1 = std::min(k1, int(std::floor(tmax[2])));
            for (int k = kk0; k <= kk1; ++k)
                for (int j = j0; j <= j1; ++j) {
                    const double py = j, pz = k;
                    const double w0 = (cy - by) * (pz - bz) - (cz - bz) * (py - by);
                    const double w1 = (ay - cy) * (pz - cz) - (az - cz) * (py - cy);
                    const double w2 = (by - ay) * (pz - az) - (bz - az) * (py - ay);
                    if (w0 < 0 || (w0 == 0 && !ownsEdge(by, bz, cy, cz))) continue;
                    if (w1 < 0 || (w1 == 0 && !ownsEdge(cy, cz, ay, az))) continue;
                    if (w2 < 0 || (w2 == 0 && !ownsEdge(ay, az, by, bz))) continue;
                    const double x = (w0 * ax + w1 * bx + w2 * cx) / area;
                    crossings.push_back({uint32_t((k - k0) * sy + (j - lo[1])), x, step});
                }
        }
        std::sort(crossings.begin(), crossings.end());
        // Each row: the winding number at each cell centre gives the sign; a closed surface with
        // outward normals winds once around its inside, overlapping parts more.
        size_t c = 0;
        for (int k = k0; k <= k1; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j) {
                const uint32_t row = uint32_t((k - k0) * sy + (j - lo[1]));
                while (c < crossings.size() && crossings[c].row < row) ++c;
                int winding = 0;
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    while (c < crossings.size() && crossings[c].row == row && crossings[c].x < double(i))
                        winding += crossings[c++].step;
                    const size_t at = out->index(i, j, k);
                    const double d = std::sqrt(best[at]);
                    if (d > reach) out->closest[at] = -1;
                    const double dm = signedField ? d * h : d * h - half;
                    const double clamped = std::min(dm, double(out->band));
                    best[at] = winding != 0 && signedField ? -clamped : clamped;
                }
                while (c < crossings.size() && crossings[c].row == row) ++c;
            }
    });
    out->distance.resize(cells);
    for (size_t at = 0; at < cells; ++at) out->distance[at] = float(std::max(best[at], -double(out->band)));
}

}  // namespace stoke
