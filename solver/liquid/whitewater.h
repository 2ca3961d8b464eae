// Whitewater: spray, foam and bubbles as secondary particles (Ihmsen, Akinci, Akinci and Teschner,
// "Unified spray, foam and bubbles for particle-based fluids", The Visual Computer 28(6), 2012),
// adapted from SPH neighbourhoods to the FLIP liquid's MAC grid. Each substep, after the liquid's
// particles moved:
// - Potentials per liquid cell from the projected velocity u at cell centres: trapped air, the sum
//   over the six neighbours n of |u_c - u_n| (1 - (u_c - u_n)^ . (x_c - x_n)^) (liquid rushing
//   together); wave crest, at surface cells (a liquid cell beside air) moving outwards (u^ . n >=
//   0.6), the sum over neighbouring surface cells below the tangent plane of 1 - n_c . n_n (n the
//   level set's normal: a convex crest); kinetic energy 0.5 |u|^2. Each is clamped to [0, 1] by
//   (min(I, max) - min(I, min)) / (max - min) (eq. 1).
// - A cell makes Phi_k (k_ta Phi_ta + k_wc Phi_wc) dt particles on average (the fraction is drawn),
//   at uniform random places in the cell, with u there; the numbers come from counter-based random
//   numbers of (cell, substep, seed), so the particles do not depend on the thread count.
// - Each particle is classified by the liquid's level set phi at it: spray above the surface (phi >
//   dx / 2), bubbles below (phi < -dx / 2), foam between. Spray flies ballistically under gravity
//   with a little air drag; foam is carried by u and ages, dying after its lifetime; bubbles rise
//   (buoyancy against gravity) and are dragged towards u. They leave through open faces, stop at
//   walls and die inside solids.
// Kept in a deterministic order (made in cell order, the dead removed in place). Runs on the CPU.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "solver/core/array3.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/liquid/whitewater_settings.h"

namespace stoke {

class Collider;
struct DomainBoundary;
struct PointsField;

enum class WhitewaterKind : uint32_t { Spray = 0, Foam = 1, Bubble = 2 };

struct WhitewaterParticles {
    std::vector<float> px, py, pz, vx, vy, vz, age;  // m, m/s, s
    std::vector<float> foamTime;                     // s as foam (it dissolves after the lifetime)
    std::vector<uint32_t> kind;                      // WhitewaterKind
    size_t size() const { return px.size(); }
    // Every float array, for the loops that resize, compact and checkpoint them all.
    std::array<std::vector<float>*, 8> floatArrays() { return {&px, &py, &pz, &vx, &vy, &vz, &age, &foamTime}; }
    std::array<const std::vector<float>*, 8> floatArrays() const
    {
        return {&px, &py, &pz, &vx, &vy, &vz, &age, &foamTime};
    }
};

class Whitewater {
public:
    explicit Whitewater(const WhitewaterSettings& settings);

    // One substep: new particles from the liquid cells of `flags` and the velocity `vel`, then all
    // classified by `phi` (the liquid's level set, m, negative inside, clamped to about a cell) and
    // moved over dt. `step` is the substep's index (seeds the new particles).
    void step(const GridSpec& grid, const FlagGrid& flags, const MacVelocity& vel, const Array3f& phi,
              const Vec3& gravity, const DomainBoundary& boundary,
              const std::vector<std::unique_ptr<Collider>>& colliders, float dt, uint64_t step);

    const WhitewaterParticles& particles() const { return mParticles; }
    // How many of each kind (spray, foam, bubbles) there are now.
    std::array<size_t, 3> counts() const;
    uint64_t dropped() const { return mDropped; }

    // The points grid "whitewater" of a frame: positions, `v`, `kind` and `age`.
    PointsField pointsField() const;

    // The particles and counters for a checkpoint; read throws IoError naming `path`.
    void write(std::ostream& os) const;
    void read(std::istream& is, const std::string& path);

private:
    WhitewaterSettings mSettings;
    WhitewaterParticles mParticles;
    uint64_t mDropped = 0;
};

}  // namespace stoke
