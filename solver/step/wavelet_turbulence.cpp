// Wavelet turbulence on the fine grid (wavelet_turbulence.h): the coarse channels, the texture
// coordinates, the reach; the sweep itself is in wavelet_sweep.cpp.
#include "solver/step/wavelet_turbulence.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>

#include "kernels/random.h"
#include "solver/core/binary_io.h"
#include "solver/core/errors.h"
#include "solver/core/field_scan.h"
#include "solver/core/parallel.h"
#include "solver/step/advection.h"
#include "solver/step/interp_trilinear.h"
#include "solver/step/slab_ring.h"

namespace stoke {
namespace {

// The noise tile: 32^3 samples of wavelet noise, its potential on 64^3 (4.3 MB as padded). Its
// period is 16 times the noise's shortest wavelength; the texture coordinates' regenerations shift
// it each time, so the repetition does not stand still.
constexpr int kNoiseTile = 32;
// Each octave's amplitude against the next coarser one: energy per band falling as k^(-5/3).
const float kOctaveRatio = std::pow(2.f, -5.f / 6.f);

// ceil(log2(factor)): 1 at factor 2, 2 at 3 and 4.
int octavesFor(int factor)
{
    int n = 0;
    while ((1 << n) < factor) ++n;
    return std::max(n, 1);
}
constexpr int kMaxOctaves = 2;

// B(x) = x filtered by [1 2 1] / 4 along each axis (ends clamped), in place: along x row by row,
// along y and z a whole row or slab at a time against a copy of the previous one, so that every
// pass reads and writes contiguous memory.
void binomialFilter(float* x, int nx, int ny, int nz)
{
    const size_t row = size_t(nx), slab = row * size_t(ny);
    auto filterRun = [](float* cur, const float* prev, const float* next, size_t n) {
        for (size_t i = 0; i < n; ++i) cur[i] = 0.25f * prev[i] + 0.5f * cur[i] + 0.25f * next[i];
    };
    parallelFor(nz, [&](int k) {
        std::vector<float> line(row), prev(row);
        for (int j = 0; j < ny; ++j) {
            float* r = x + slab * size_t(k) + row * size_t(j);
            std::memcpy(line.data(), r, row * sizeof(float));
            for (int i = 0; i < nx; ++i)
                r[i] = 0.25f * line[size_t(std::max(i - 1, 0))] + 0.5f * line[size_t(i)] +
                       0.25f * line[size_t(std::min(i + 1, nx - 1))];
        }
        float* s = x + slab * size_t(k);
        std::memcpy(prev.data(), s, row * sizeof(float));  // row -1 clamps to row 0
        for (int j = 0; j < ny; ++j) {
            float* r = s + row * size_t(j);
            std::memcpy(line.data(), r, row * sizeof(float));
            filterRun(r, prev.data(), j + 1 < ny ? r + row : line.data(), row);
            prev.swap(line);
        }
    });
    // Along z: slabs split into chunks of rows, each chunk walked through z on its own.
    constexpr size_t kChunk = 2048;
    parallelForChunks(slab, kChunk, [&](size_t begin, size_t end) {
        const size_t n = end - begin;
        std::vector<float> cur(n), prev(x + begin, x + end);
        for (int k = 0; k < nz; ++k) {
            float* r = x + slab * size_t(k) + begin;
            std::memcpy(cur.data(), r, n * sizeof(float));
            filterRun(r, prev.data(), k + 1 < nz ? r + slab : cur.data(), n);
            prev.swap(cur);
        }
    });
}

// m = m dilated by a cube of radius r (cells): along x row by row through prefix counts, along y and
// z by ORing whole rows and slabs of a copy (contiguous memory; r is a few cells).
void dilate(Array3<uint8_t>* m, int r)
{
    const int nx = m->nx(), ny = m->ny(), nz = m->nz();
    const size_t row = size_t(nx), slab = row * size_t(ny);
    parallelFor(nz, [&](int k) {
        std::vector<int> prefix(row + 1);
        std::vector<uint8_t> copy(slab);
        uint8_t* s = m->data() + slab * size_t(k);
        for (int j = 0; j < ny; ++j) {
            uint8_t* p = s + row * size_t(j);
            prefix[0] = 0;
            for (size_t x = 0; x < row; ++x) prefix[x + 1] = prefix[x] + p[x];
            for (int x = 0; x < nx; ++x)
                p[x] = uint8_t(prefix[size_t(std::min(nx, x + r + 1))] > prefix[size_t(std::max(0, x - r))]);
        }
        std::memcpy(copy.data(), s, slab);
        for (int j = 0; j < ny; ++j) {
            uint8_t* p = s + row * size_t(j);
            for (int o = std::max(0, j - r); o <= std::min(ny - 1, j + r); ++o) {
                const uint8_t* q = copy.data() + row * size_t(o);
                for (size_t x = 0; x < row; ++x) p[x] |= q[x];
            }
        }
    });
    const std::vector<uint8_t> copy(m->data(), m->data() + m->size());
    parallelFor(nz, [&](int k) {
        uint8_t* p = m->data() + slab * size_t(k);
        for (int o = std::max(0, k - r); o <= std::min(nz - 1, k + r); ++o) {
            const uint8_t* q = copy.data() + slab * size_t(o);
            for (size_t x = 0; x < slab; ++x) p[x] |= q[x];
        }
    });
}

// Cell-centred velocity of cell n = (i, j, k): the mean of its two faces per component.
inline void cellVelocity(const MacVelocity& v, int i, int j, int k, float out[3])
{
    out[0] = 0.5f * (v.u(i, j, k) + v.u(i + 1, j, k));
    out[1] = 0.5f * (v.v(i, j, k) + v.v(i, j + 1, k));
    out[2] = 0.5f * (v.w(i, j, k) + v.w(i, j, k + 1));
}

using binary::get;
using binary::put;

}  // namespace

WaveletTurbulence::WaveletTurbulence(const GridSpec& coarse, const UpresSettings& settings, bool fire, float ambientK,
                                     AdvectionScheme scheme)
    : mCoarse(coarse),
      mFine(upresGrid(coarse, settings.factor)),
      mSettings(settings),
      mOctaves(octavesFor(settings.factor)),
      mAmbient(ambientK),
      mFields(4),
      mNoise(kNoiseTile, settings.seed),
      mScheme(scheme)
{
    const GridSpec& f = mFine;
    mFields[0].resize(f.nx, f.ny, f.nz, 0.f);
    mFields[1].resize(f.nx, f.ny, f.nz, ambientK);
    if (fire) {
        mFields[2].resize(f.nx, f.ny, f.nz, 0.f);
        mFields[3].resize(f.nx, f.ny, f.nz, 0.f);
    }
    for (Array3f& c : mChannel) c.resize(coarse.nx, coarse.ny, coarse.nz, 0.f);
    // Octave m's band has its shortest wavelength at scale * 2^m fine cells, spanned by 4 lattice
    // samples; its amplitude is 2^(-5/6) per octave below the coarse grid's top band.
    for (int m = 0; m < mOctaves && m < kMaxOctaves; ++m) {
        mFrequency[m] = 4.f / (settings.scale * float(1 << m));
        mGain[m] = std::pow(kOctaveRatio, float(mOctaves - m));
        mGainSum += mGain[m];
    }
    // Fine cell i's centre sits at coarse cell-index (i + 1/2) / factor - 1/2.
    auto table = [&](int axis, std::vector<int>* lower, std::vector<float>* weight) {
        const interp::Axis a(coarse.count(axis), 1);
        for (int i = 0; i < f.count(axis); ++i) {
            const interp::Bracket b = interp::bracket(a, (float(i) + 0.5f) / float(settings.factor) - 0.5f);
            lower->push_back(b.i);
            weight->push_back(b.t);
        }
    };
    table(0, &mLowerX, &mWeightX);
    table(1, &mLowerY, &mWeightY);
    table(2, &mLowerZ, &mWeightZ);
}

void WaveletTurbulence::computeAmplitude(const MacVelocity& vel)
{
    const GridSpec& g = mCoarse;
    // B(u) in the displacement's channels, which the texture coordinates' advection fills next.
    float* smooth[3] = {mChannel[kDisp].data(), mChannel[kDisp + 1].data(), mChannel[kDisp + 2].data()};
    parallelFor(g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                float u[3];
                cellVelocity(vel, i, j, k, u);
                const size_t n = stoke_linear_index(i, j, k, g.nx, g.ny);
                for (int a = 0; a < 3; ++a) smooth[a][n] = u[a];
            }
    });
    for (int a = 0; a < 3; ++a) binomialFilter(smooth[a], g.nx, g.ny, g.nz);
    mMaxAmplitude = float(parallelMax(g.nz, [&](int k) {
        float most = 0.f;
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                float u[3];
                cellVelocity(vel, i, j, k, u);
                const size_t n = stoke_linear_index(i, j, k, g.nx, g.ny);
                float e = 0.f;
                for (int a = 0; a < 3; ++a) e += (u[a] - smooth[a][n]) * (u[a] - smooth[a][n]);
                const float amp = std::sqrt(e / 3.f);
                mChannel[kAmp][n] = amp;
                most = std::max(most, amp);
            }
        return double(most);
    }));
}

void WaveletTurbulence::regenerate(double timeMid)
{
    const float factor = float(mSettings.factor);
    for (int s = 0; s < 2; ++s) {
        const int64_t gen = int64_t(std::floor(timeMid / period() + 0.5 * s));
        if (gen == mGeneration[s]) continue;
        mGeneration[s] = gen;
        // A new offset into the tile (whose period is 16 * scale fine cells) each generation.
        const float period16 = 16.f * mSettings.scale;
        float offset[3];
        for (int a = 0; a < 3; ++a)
            offset[a] = period16 * stoke_uniform(uint32_t(gen) * 2u + uint32_t(s), uint32_t(a), mSettings.seed);
        const GridSpec& g = mCoarse;
        parallelFor(g.nz, [&](int k) {
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    const int c[3] = {i, j, k};
                    for (int a = 0; a < 3; ++a)
                        mChannel[kTex + 3 * s + a](i, j, k) = (float(c[a]) + 0.5f) * factor + offset[a];
                }
        });
    }
}

void WaveletTurbulence::advectTextureCoordinates(const MacVelocity& vel, float dt)
{
    const GridSpec& g = mCoarse;
    const float s = dt / g.dx;  // m/s to coarse cells
    // The RK2 displacement of every coarse cell centre (coarse cells), then the coordinates
    // carried back along it in place, through a ring of slabs (slab_ring.h).
    std::vector<float> most(size_t(g.nz), 0.f), mostZ(size_t(g.nz), 0.f);
    parallelFor(g.nz, [&](int k) {
        alignas(32) float gx[kSpan], gy[kSpan], gz[kSpan];
        for (int j = 0; j < g.ny; ++j)
            for (int i0 = 0; i0 < g.nx; i0 += kSpan) {
                const int n = std::min(kSpan, g.nx - i0);
                departureRow(mKernels, vel, s, j, k, i0, n, gx, gy, gz);
                const size_t at = stoke_linear_index(i0, j, k, g.nx, g.ny);
                for (int m = 0; m < n; ++m) {
                    const float d[3] = {float(i0 + m) - gx[m], float(j) - gy[m], float(k) - gz[m]};
                    for (int c = 0; c < 3; ++c) mChannel[kDisp + c][at + size_t(m)] = d[c];
                    most[size_t(k)] = std::max(most[size_t(k)], d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                    mostZ[size_t(k)] = std::max(mostZ[size_t(k)], std::fabs(d[2]));
                }
            }
    });
    mMaxDisplacement = std::sqrt(*std::max_element(most.begin(), most.end()));
    const int reach = int(std::ceil(*std::max_element(mostZ.begin(), mostZ.end()))) + 1;
    const size_t slab = size_t(g.nx) * size_t(g.ny);
    const int slots = ringSlots(g.nz, reach, kRingBatch);
    mRing.resize(std::max(mRing.size(), size_t(6 * slots) * slab));
    const Array3f* tex[6];
    for (int c = 0; c < 6; ++c) tex[c] = &mChannel[kTex + c];
    ringSweep(
        g.nz, reach, kRingBatch,
        [&](int k, int slot) {
            alignas(32) float gx[kSpan], gy[kSpan], gz[kSpan];
            for (int j = 0; j < g.ny; ++j)
                for (int i0 = 0; i0 < g.nx; i0 += kSpan) {
                    const int n = std::min(kSpan, g.nx - i0);
                    const size_t at = stoke_linear_index(i0, j, k, g.nx, g.ny);
                    for (int m = 0; m < n; ++m) {
                        gx[m] = float(i0 + m) - mChannel[kDisp][at + size_t(m)];
                        gy[m] = float(j) - mChannel[kDisp + 1][at + size_t(m)];
                        gz[m] = float(k) - mChannel[kDisp + 2][at + size_t(m)];
                    }
                    float* out[6];
                    for (int c = 0; c < 6; ++c)
                        out[c] =
                            mRing.data() + (size_t(c) * size_t(slots) + size_t(slot)) * slab + (at - slab * size_t(k));
                    sampleRow(mKernels, tex, 6, gx, gy, gz, n, out);
                }
        },
        [&](int k, int slot) {
            for (int c = 0; c < 6; ++c)
                std::memcpy(mChannel[kTex + c].data() + slab * size_t(k),
                            mRing.data() + (size_t(c) * size_t(slots) + size_t(slot)) * slab, slab * sizeof(float));
        });
}

void WaveletTurbulence::markReached(float dt)
{
    const GridSpec& g = mCoarse;
    const int f = mSettings.factor;
    const float ambient = mAmbient;
    // Coarse cells holding any fine sample away from rest (tolerances a tenth of the cache's).
    const bool fire = burns();
    const size_t fnx = size_t(mFine.nx), fslab = fnx * size_t(mFine.ny);
    mReached.resize(g.nx, g.ny, g.nz, 0);
    mReached.fill(0);
    // Fine rows scanned whole (contiguous, branch-free), each away-from-rest sample marking its
    // coarse cell.
    // (32-bit flags, not bytes: byte stores may alias the fields' floats and would keep the
    // compiler from vectorising the tests.)
    parallelFor(g.nz, [&](int k) {
        std::vector<uint32_t> heldRow(fnx);
        uint32_t* __restrict held = heldRow.data();
        for (int c = 0; c < f; ++c)
            for (int j = 0; j < mFine.ny; ++j) {
                const size_t row = fslab * size_t(k * f + c) + fnx * size_t(j);
                const float* __restrict d = mFields[0].data() + row;
                const float* __restrict t = mFields[1].data() + row;
                for (size_t i = 0; i < fnx; ++i)
                    held[i] = uint32_t(std::fabs(d[i]) > 1e-6f) | uint32_t(std::fabs(t[i] - ambient) > 1e-4f);
                if (fire) {
                    const float* __restrict fu = mFields[2].data() + row;
                    const float* __restrict fl = mFields[3].data() + row;
                    for (size_t i = 0; i < fnx; ++i)
                        held[i] |= uint32_t(std::fabs(fu[i]) > 1e-6f) | uint32_t(std::fabs(fl[i]) > 1e-6f);
                }
                uint8_t* mark = &mReached(0, j / f, k);
                for (int x = 0; x < g.nx; ++x) {
                    uint32_t any = 0;
                    for (int a = 0; a < f; ++a) any |= held[size_t(x * f + a)];
                    mark[x] = uint8_t(mark[x] | any);
                }
            }
    });
    // Grown by the largest displacement of the substep (the coarse RK2 displacement, which the
    // fine cells interpolate, plus the turbulence's bound), in coarse cells, plus one for the
    // interpolation's reach. The sweep's normalisation by sqrt(w0^2 + w1^2) gains at most sqrt(2).
    const double turbulence = double(mSettings.strength) * double(mMaxAmplitude) * mGainSum *
                              mNoise.maxMagnitude() * 1.4143 * double(dt) / g.dx;
    const int reach = int(std::ceil(double(mMaxDisplacement) + turbulence)) + 1;
    dilate(&mReached, reach);
    const double swept = deterministicSum(g.nz, [&](int k) {
        const uint8_t* p = &mReached(0, 0, k);
        return double(std::count(p, p + size_t(g.nx) * size_t(g.ny), uint8_t(1)));
    });
    mSwept = swept / double(g.cellCount());
}

void WaveletTurbulence::advect(const MacVelocity& vel, float dt, double timeEnd)
{
    const double timeMid = timeEnd - 0.5 * double(dt);
    computeAmplitude(vel);
    regenerate(timeMid);
    advectTextureCoordinates(vel, dt);
    markReached(dt);
    float weights[2];
    for (int s = 0; s < 2; ++s) {
        const double phase = timeMid / period() + 0.5 * s;
        const double w = std::sin(3.14159265358979 * (phase - std::floor(phase)));
        weights[s] = float(w * w);
    }
    sweep(weights, dt);
}

void WaveletTurbulence::write(std::ostream& os) const
{
    for (const Array3f& a : mFields) binary::putArray(os, a);
    for (int c = 0; c < 6; ++c) binary::putArray(os, mChannel[kTex + c]);  // set by set, axis by axis
    put(os, mGeneration[0]);
    put(os, mGeneration[1]);
}

void WaveletTurbulence::read(std::istream& is, const std::string& path)
{
    for (Array3f& a : mFields) binary::getArray(is, path, &a);
    for (int c = 0; c < 6; ++c) binary::getArray(is, path, &mChannel[kTex + c]);
    get(is, &mGeneration[0]);
    get(is, &mGeneration[1]);
    if (!is) throw IoError(path + ": checkpoint is truncated (the up-res fields)");
}

size_t WaveletTurbulence::heldBytes() const
{
    size_t floats = mRing.capacity();
    for (const Array3f& a : mFields) floats += a.size();
    for (const Array3f& a : mChannel) floats += a.size();
    return floats * sizeof(float) + mReached.size() + mNoise.bytes();
}

size_t WaveletTurbulence::estimateBytes(const GridSpec& coarse, const UpresSettings& settings, bool fire,
                                        AdvectionScheme scheme, float cfl)
{
    const size_t fine = upresGrid(coarse, settings.factor).cellCount();
    const size_t lattice = size_t(2 * kNoiseTile);  // the potential's nodes a side (wavelet_noise.h)
    const size_t tile = (lattice + 1) * lattice * lattice * 4 * sizeof(float);
    // The fields (fine), the channels (coarse), the noise tile and the rings, sized as sweep() sizes
    // them for a substep at the scene's CFL number (coarse cells a substep; one capped by
    // max_substeps moves further and grows them): the reach is that displacement in fine cells
    // plus the turbulence's cap of `scale` fine cells plus one.
    const GridSpec f = upresGrid(coarse, settings.factor);
    const size_t fields = fire ? 4 : 2;
    const int reach = int(std::ceil(double(cfl) * settings.factor + settings.scale)) + 1;
    size_t slabs = 0;
    if (scheme == AdvectionScheme::MacCormack) {
        int slots = 1;
        while (slots < std::min(2 * reach + 4, 2 * f.nz)) slots *= 2;
        slabs = size_t(slots) * (fields + 3);
    } else {
        slabs = size_t(ringSlots(f.nz, reach, kRingBatch)) * fields;
    }
    const size_t ring = slabs * size_t(f.nx) * size_t(f.ny);
    return (fine * fields + ring) * sizeof(float) + coarse.cellCount() * (kChannels * sizeof(float) + 1) + tile;
}

}  // namespace stoke
