// The liquid's particles, structure of arrays: position (m, world), velocity (m/s) and a stable id
// (Houdini's and Blender's `id`), in a deterministic order (seeding order, then emission order).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/core/grid_spec.h"

namespace stoke {

// Particles per task of the loops over the particles: large enough to amortise a task, small
// enough to balance two to sixteen cores.
constexpr size_t kParticleChunk = 4096;

struct LiquidParticles {
    std::vector<float> px, py, pz;
    std::vector<float> vx, vy, vz;
    std::vector<uint32_t> id;
    // APIC's affine velocity (Jiang et al. 2015): c[3 a + b] = d(v_a)/d(x_b), 1/s; zero for FLIP.
    std::vector<float> c[9];

    size_t size() const { return px.size(); }
    bool empty() const { return px.empty(); }
    void push(float x, float y, float z, float u, float v, float w, uint32_t ident)
    {
        px.push_back(x);
        py.push_back(y);
        pz.push_back(z);
        vx.push_back(u);
        vy.push_back(v);
        vz.push_back(w);
        id.push_back(ident);
        for (auto& a : c) a.push_back(0.f);
    }
    // n particles, the new ones at the origin at rest with id 0 (set() fills them in).
    void resize(size_t n)
    {
        for (std::vector<float>* a : floatArrays()) a->resize(n, 0.f);
        id.resize(n, 0);
    }
    // Particle n: position (m), velocity (m/s), id; no affine part.
    void set(size_t n, const Vec3& x, const Vec3& v, uint32_t ident)
    {
        px[n] = x.x;
        py[n] = x.y;
        pz[n] = x.z;
        vx[n] = v.x;
        vy[n] = v.y;
        vz[n] = v.z;
        id[n] = ident;
        for (auto& a : c) a[n] = 0.f;
    }
    // The cell (i, j, k) holding particle n, clamped to the grid.
    void cellOf(const GridSpec& g, size_t n, int c[3]) const
    {
        const Vec3 q = g.worldToCellIndex(Vec3(px[n], py[n], pz[n]));
        c[0] = std::clamp(int(std::lround(q.x)), 0, g.nx - 1);
        c[1] = std::clamp(int(std::lround(q.y)), 0, g.ny - 1);
        c[2] = std::clamp(int(std::lround(q.z)), 0, g.nz - 1);
    }
    // Removes the particles with drop[n] set, keeping the others in order (so ids and order stay
    // deterministic).
    void removeFlagged(const std::vector<uint8_t>& drop);
    // Every per-particle array, for moving particles as a whole (compaction, checkpoints).
    std::vector<std::vector<float>*> floatArrays()
    {
        std::vector<std::vector<float>*> out = {&px, &py, &pz, &vx, &vy, &vz};
        for (auto& a : c) out.push_back(&a);
        return out;
    }
    std::vector<const std::vector<float>*> floatArrays() const
    {
        std::vector<const std::vector<float>*> out = {&px, &py, &pz, &vx, &vy, &vz};
        for (const auto& a : c) out.push_back(&a);
        return out;
    }
};

}  // namespace stoke
