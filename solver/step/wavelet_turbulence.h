// Wavelet turbulence (Kim, Thuerey, James and Gross 2008, "Wavelet Turbulence for Fluid
// Simulation"): scalar fields on a grid `factor` times finer than the simulation's, carried by the
// coarse velocity plus a synthetic, divergence-free turbulence whose amplitude follows the energy
// the coarse grid leaves unresolved. The coarse fields keep driving the motion (one way).
//
// Per substep (advect()):
// 1. The coarse velocity's top band, u - B(u) with B the [1 2 1]/4 binomial filter along each axis
//    (the paper's wavelet decomposition, to the first band), gives per coarse cell the RMS speed
//    per component of what the grid cannot carry further, A = |u - B(u)| / sqrt(3). (The paper and
//    Blender's implementation decompose the energy field |u|^2 / 2 instead, whose top band also
//    holds the cross term of the mean flow with the fluctuation, so it grows with the frame's
//    speed, and vanishes across a symmetric shear layer, where u and -u carry the same energy: tried
//    on scenes/plume_upres.json it spread grain evenly along the laminar column and left the shear
//    at its edges no stronger. The velocity's own band is Galilean invariant.)
// 2. Two sets of texture coordinates (coarse cells, fine-cell units) ride the coarse velocity
//    (semi-Lagrangian), so the noise moves with the flow; each set is reset to the undeformed
//    lattice every timeScale seconds, the two half a period apart and cross-faded by sin^2 weights
//    that vanish at a set's reset (the paper's regeneration, on a fixed schedule instead of its
//    Jacobian test), so the noise never stretches far and never pops.
// 3. Each fine cell's velocity is the coarse one plus strength * A * the sum over the added
//    octaves of the curl noise (wavelet_noise.h) at the texture coordinates, each octave 2^(-5/6)
//    weaker than the next coarser (the paper's Kolmogorov -5/3 energy scaling); the fine fields are
//    carried back along it with trilinear sampling. The coarse part of the backtrace is the coarse
//    grid's own RK2 displacement, taken once per coarse cell centre (where the texture coordinates
//    use it too) and interpolated trilinearly to the fine cells with A and the coordinates: exact
//    for a velocity that varies linearly over a coarse cell, second order otherwise, and it costs
//    one interpolation of a per-cell record per fine cell where an RK2 backtrace through the MAC
//    faces would cost six (the stage's cost is the fine sweep's).
//    Fine cells of coarse cells that nothing away from rest can reach within the substep (their
//    own and their neighbours' fine samples all at rest, out to the substep's largest
//    displacement) are left as they are: the sweep's cost follows the smoke, not the box.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "solver/core/array3.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/step/advection.h"
#include "solver/step/upres_settings.h"
#include "solver/step/wavelet_noise.h"

namespace stoke {

class WaveletTurbulence {
public:
    // Fine fields at rest: density (and fuel and flame with fire) 0, temperature ambientK.
    // `scheme` carries the fine fields: the scene's gas.advection (MacCormack's backward pass
    // reuses each cell's forward displacement; its limiter keeps the result within the forward
    // result's range over the cell and its six neighbours).
    WaveletTurbulence(const GridSpec& coarse, const UpresSettings& settings, bool fire, float ambientK,
                      AdvectionScheme scheme = AdvectionScheme::SemiLagrangian);

    const GridSpec& fineGrid() const { return mFine; }
    bool burns() const { return mFields[2].size() != 0; }
    Array3f& density() { return mFields[0]; }
    Array3f& temperature() { return mFields[1]; }
    Array3f& fuel() { return mFields[2]; }   // empty without fire
    Array3f& flame() { return mFields[3]; }  // empty without fire
    const Array3f& density() const { return mFields[0]; }
    const Array3f& temperature() const { return mFields[1]; }
    const Array3f& fuel() const { return mFields[2]; }
    const Array3f& flame() const { return mFields[3]; }

    // Carries the fine fields over the substep of dt seconds ending at timeEnd (s) through `vel`,
    // the coarse grid's (the up-res stage hands it the velocity the coarse advection uses).
    void advect(const MacVelocity& vel, float dt, double timeEnd);

    // The largest synthetic speed of the last substep (m/s), for the stage's reports.
    float maxTurbulenceSpeed() const { return mMaxTurbulence; }
    // The fraction of the fine cells the last substep's sweep visited (the rest, out of reach of
    // anything away from rest, were left as they were): what the stage's cost follows.
    double sweptFraction() const { return mSwept; }

    // The state a checkpoint keeps: fine fields, texture coordinates and their generations. read()
    // throws IoError naming `path` for a file of another shape.
    void write(std::ostream& os) const;
    void read(std::istream& is, const std::string& path);

    // Bytes held now: the fine fields, the coarse channels and reach mask, the rings as large as
    // they have grown, the noise tile.
    size_t heldBytes() const;

    // Bytes held at peak: the fine fields and the sweep's ring, the coarse channels, the noise tile.
    static size_t estimateBytes(const GridSpec& coarse, const UpresSettings& settings, bool fire,
                                AdvectionScheme scheme, float cfl);

private:
    void computeAmplitude(const MacVelocity& vel);
    void regenerate(double timeMid);
    void advectTextureCoordinates(const MacVelocity& vel, float dt);
    void markReached(float dt);
    void sweep(const float weights[2], float dt);

    double period() const { return double(mSettings.timeScale); }  // s, > 0 (the loader's range)

    GridSpec mCoarse, mFine;
    UpresSettings mSettings;
    int mOctaves = 1;
    // Per octave m (0 the finest): the curl lattice's frequency per fine cell and the amplitude
    // against A; and the amplitudes' sum (the turbulence's bound per unit A and curl).
    float mFrequency[2] = {}, mGain[2] = {}, mGainSum = 0.f;
    float mAmbient = 0.f;           // K
    std::vector<Array3f> mFields;   // density, temperature, fuel, flame (fine; the last two empty without fire)
    std::vector<float> mRing;       // the in-place sweeps' rings of slabs (slab_ring.h)
    static constexpr int kSpan = 256;           // fine cells of a row per call of the row kernels
    static constexpr int kRingBatch = 8;        // slabs swept at once (in parallel) through a ring
    static constexpr int kMacCormackBatch = 4;  // MacCormack's slabs a wave, each way, at most
    // What the sweep interpolates from the coarse cell centres: A (m/s), the substep's RK2
    // displacement (fine cells) and the two sets of texture coordinates (fine-cell units).
    static constexpr int kChannels = 10, kAmp = 0, kDisp = 1, kTex = 4;
    Array3f mChannel[kChannels];
    int64_t mGeneration[2] = {-1, -1};
    float mMaxAmplitude = 0.f;      // m/s, this substep's
    float mMaxDisplacement = 0.f;   // coarse cells, this substep's
    // Per fine index along each axis: the coarse cell-centre bracket it interpolates from.
    std::vector<int> mLowerX, mLowerY, mLowerZ;
    std::vector<float> mWeightX, mWeightY, mWeightZ;
    Array3<uint8_t> mReached;       // coarse cells whose fine cells the sweep must visit
    CurlNoiseTile mNoise;
    AdvectionScheme mScheme;
    AdvectionKernels mKernels = bestAdvectionKernels();
    float mMaxTurbulence = 0.f;
    double mSwept = 0.0;
};

}  // namespace stoke
