// WaveletTurbulence::sweep (wavelet_turbulence.h): the fine fields carried along the coarse
// displacement plus the turbulence, in place through rings of slabs (slab_ring.h), semi-Lagrangian
// or MacCormack, over the runs of reached cells only.
#include "solver/step/wavelet_turbulence.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "solver/core/parallel.h"
#include "solver/step/advection.h"
#include "solver/step/interp_trilinear.h"
#include "solver/step/slab_ring.h"

namespace stoke {
namespace {

// fn(begin, end) for each run of consecutive reached coarse cells of a row of nx, in fine cells
// (factor of them per coarse cell).
template <typename Fn>
void forEachRun(const uint8_t* reached, int nx, int factor, const Fn& fn)
{
    for (int x = 0; x < nx;) {
        if (!reached[x]) {
            ++x;
            continue;
        }
        int e = x;
        while (e < nx && reached[e]) ++e;
        fn(x * factor, e * factor);
        x = e;
    }
}

}  // namespace

void WaveletTurbulence::sweep(const float weights[2], float dt)
{
    const GridSpec& f = mFine;
    const GridSpec& g = mCoarse;
    const int factor = mSettings.factor;
    const float toFine = dt / f.dx;  // m/s to fine cells over the substep
    const float norm = 1.f / std::sqrt(weights[0] * weights[0] + weights[1] * weights[1]);
    const int fields = int(mFields[2].size() != 0 ? 4 : 2);
    const bool macCormack = mScheme == AdvectionScheme::MacCormack;
    const Array3f* src[4];
    for (int c = 0; c < fields; ++c) src[c] = &mFields[size_t(c)];
    const size_t slab = size_t(f.nx) * size_t(f.ny);
    const size_t cy = size_t(g.nx), cz = cy * size_t(g.ny);
    const size_t stepY = g.ny > 1 ? cy : 0, stepZ = g.nz > 1 ? cz : 0;
    const int stepX = g.nx > 1 ? 1 : 0;
    const float scale = mSettings.strength * norm * toFine;  // A to fine cells over the substep, per unit noise
    const float toFineCells = float(factor);                  // the displacement's channels hold coarse cells
    // The farthest a departure point lies from its cell along z (fine cells): the coarse
    // displacement's largest plus the turbulence's bound, plus the interpolation's cell.
    // The turbulence moves a cell at most one noise wavelength (`scale` fine cells) a substep:
    // further, it would scramble its own pattern rather than carry it, and it would set the rings'
    // size by the noise's loose bound at a single cell (a source's edge).
    const float cap = mSettings.scale;
    const double turbulence =
        std::min(double(cap), double(scale) * double(mMaxAmplitude) * mGainSum * mNoise.maxMagnitude());
    const int reach = int(std::ceil(double(mMaxDisplacement) * factor + turbulence)) + 1;
    // The rings: semi-Lagrangian, the results (slab_ring.h); MacCormack, the forward results and
    // the displacements, in power-of-two rings over the window the two passes span (below).
    int batch = macCormack ? kMacCormackBatch : kRingBatch;
    int slots = ringSlots(f.nz, reach, batch);
    if (macCormack) {
        // The smallest power of two that holds a wave of one slab each way (2 + 2 reach + 2), and
        // in it the largest wave up to kMacCormackBatch; a ring of nz slabs or more never repeats a
        // slot, whatever the wave.
        int whole = 1;
        while (whole < f.nz) whole *= 2;
        slots = 1;
        while (slots < std::min(2 * reach + 4, whole)) slots *= 2;
        if (slots < whole) batch = std::max(1, std::min(kMacCormackBatch, (slots - 2 * reach - 2) / 2));
    }
    const size_t ringFloats = size_t(fields + (macCormack ? 3 : 0)) * size_t(slots) * slab;
    mRing.resize(std::max(mRing.size(), ringFloats));
    auto ring = [&](int c, int slot) { return mRing.data() + (size_t(c) * size_t(slots) + size_t(slot)) * slab; };

    // Departure points of fine cells i0 .. i0 + n - 1 of row (j, k), all in reached coarse cells,
    // from the row's channels (interpolated in y and z); `most` takes the largest squared
    // turbulent displacement.
    auto departSpan = [&](const float* row, int j, int k, int i0, int n, CurlNoiseTile::Row* noise, float* most,
                          float* gx, float* gy, float* gz) {
        alignas(32) float rec[kChannels][kSpan];
        const int padded = (n + 7) / 8 * 8;
        const int* lower = mLowerX.data() + i0;
        const float* wx = mWeightX.data() + i0;
        for (int c = 0; c < kChannels; ++c) {
            const float* r = row + size_t(c) * size_t(g.nx);
            float* out = rec[c];
            for (int m = 0; m < n; ++m) out[m] = interp::lerp(r[lower[m]], r[lower[m] + stepX], wx[m]);
            for (int m = n; m < padded; ++m) out[m] = 0.f;
        }
        for (int m = 0; m < padded; ++m) rec[kAmp][m] *= scale;
        if (scale > 0.f) {  // the turbulence first
            noise->amplitude = rec[kAmp];
            noise->n = padded;
            for (int set = 0; set < 2; ++set)
                for (int c = 0; c < 3; ++c) noise->tex[set][c] = rec[kTex + 3 * set + c];
            noise->out[0] = gx;
            noise->out[1] = gy;
            noise->out[2] = gz;
            mNoise.sampleRow(*noise);
        } else {
            std::fill(gx, gx + padded, 0.f);
            std::fill(gy, gy + padded, 0.f);
            std::fill(gz, gz + padded, 0.f);
        }
        for (int m = 0; m < n; ++m) {
            const float t2 = gx[m] * gx[m] + gy[m] * gy[m] + gz[m] * gz[m];
            const float keep = t2 > cap * cap ? cap / std::sqrt(t2) : 1.f;
            gx[m] *= keep;
            gy[m] *= keep;
            gz[m] *= keep;
        }
        // The coarse RK2 displacement plus the turbulence, held over the substep.
        for (int m = 0; m < n; ++m) {
            *most = std::max(*most, gx[m] * gx[m] + gy[m] * gy[m] + gz[m] * gz[m]);
            gx[m] = float(i0 + m) - (rec[kDisp][m] * toFineCells + gx[m]);
            gy[m] = float(j) - (rec[kDisp + 1][m] * toFineCells + gy[m]);
            gz[m] = float(k) - (rec[kDisp + 2][m] * toFineCells + gz[m]);
            // Within the ring's reach whatever the noise's sampled bound: a slab past it may be
            // being written by another thread.
            // (In this order a NaN lands on the upper bound, inside the ring too.)
            gz[m] = std::max(float(k - reach + 1), std::min(float(k + reach - 1), gz[m]));
        }
    };
    // The forward (semi-Lagrangian) sweep of slab k: the fields sampled at the departure points
    // into out[c] (slab bases); with `disp`, the displacements (x - departure) kept there too.
    // Cells of coarse cells nothing away from rest can reach are not written.
    std::vector<float> fastest(size_t(f.nz), 0.f);
    auto forwardSlab = [&](int k, float* const* out, float* const* disp) {
        float most = 0.f;
        CurlNoiseTile::Row noise;
        for (int s = 0; s < 2; ++s) noise.weight[s] = weights[s];
        noise.octaves = mOctaves;
        for (int o = 0; o < mOctaves; ++o) {
            noise.frequency[o] = mFrequency[o];
            noise.gain[o] = mGain[o];
        }
        // A fine row's channels: the coarse row's, interpolated in y and z to the fine row, so
        // that each fine cell interpolates in x only.
        std::vector<float> row(size_t(g.nx) * kChannels);
        const float tz = mWeightZ[size_t(k)];
        for (int j = 0; j < f.ny; ++j) {
            const uint8_t* reached = &mReached(0, j / factor, k / factor);
            int lo = 0, hi = g.nx;  // the coarse cells the row's reached runs interpolate from
            while (lo < g.nx && !reached[lo]) ++lo;
            if (lo == g.nx) continue;  // nothing reaches the row: it stays as it is
            while (!reached[hi - 1]) --hi;
            lo = std::max(0, lo - 1);
            hi = std::min(g.nx, hi + 1);
            const float ty = mWeightY[size_t(j)];
            const size_t base = cz * size_t(mLowerZ[size_t(k)]) + cy * size_t(mLowerY[size_t(j)]);
            for (int c = 0; c < kChannels; ++c) {
                const float* p = mChannel[c].data() + base;
                float* r = row.data() + size_t(c) * size_t(g.nx);
                for (int x = lo; x < hi; ++x)
                    r[x] = interp::lerp(interp::lerp(p[x], p[x + stepY], ty),
                                        interp::lerp(p[x + stepZ], p[x + stepZ + stepY], ty), tz);
            }
            // Run by run of reached cells, span by span: the departure points (the turbulence
            // vectorised, wavelet_noise.h), and the fields sampled there by the advection's row
            // kernel.
            forEachRun(reached, g.nx, factor, [&](int begin, int end) {
                for (int i0 = begin; i0 < end; i0 += kSpan) {
                    const int n = std::min(kSpan, end - i0);
                    alignas(32) float gx[kSpan], gy[kSpan], gz[kSpan];
                    departSpan(row.data(), j, k, i0, n, &noise, &most, gx, gy, gz);
                    const size_t at = size_t(f.nx) * size_t(j) + size_t(i0);
                    float* o[4];
                    for (int c = 0; c < fields; ++c) o[c] = out[c] + at;
                    sampleRow(mKernels, src, fields, gx, gy, gz, n, o);
                    if (!disp) continue;
                    for (int m = 0; m < n; ++m) {
                        disp[0][at + size_t(m)] = float(i0 + m) - gx[m];
                        disp[1][at + size_t(m)] = float(j) - gy[m];
                        disp[2][at + size_t(m)] = float(k) - gz[m];
                    }
                }
            });
        }
        fastest[size_t(k)] = most;
    };
    if (!macCormack) {
        ringSweep(
            f.nz, reach, batch,
            [&](int k, int slot) {
                float* out[4];
                for (int c = 0; c < fields; ++c) out[c] = ring(c, slot);
                forwardSlab(k, out, nullptr);
            },
            [&](int k, int slot) {
                for (int j = 0; j < f.ny; ++j) {
                    const uint8_t* reached = &mReached(0, j / factor, k / factor);
                    const size_t at = slab * size_t(k) + size_t(f.nx) * size_t(j);
                    forEachRun(reached, g.nx, factor, [&](int begin, int end) {
                        for (int c = 0; c < fields; ++c)
                            std::memcpy(mFields[size_t(c)].data() + at + size_t(begin),
                                        ring(c, slot) + (at - slab * size_t(k)) + size_t(begin),
                                        size_t(end - begin) * sizeof(float));
                    });
                }
            });
    } else {
        // MacCormack (Selle et al. 2008) in place, in waves: the forward sweep of slabs [a, a + B)
        // into the ring (phi^ = phi at x - D, with phi^ = phi where nothing reaches), and beside it
        // the backward sweep of the slabs whose every read of phi^ is done (k + reach < a):
        // phi~ = phi^ at x + D, then phi = phi^ + (phi - phi~) / 2, kept to the range of phi^
        // over the cell and its six neighbours (else phi^), written over phi itself, which no
        // forward sweep still to run reads (they read from a - reach up).
        const int mask = slots - 1;
        const float* fwdRings[4] = {};
        for (int c = 0; c < fields; ++c) fwdRings[c] = ring(c, 0);
        auto forward = [&](int k) {
            const int slot = k & mask;
            float* out[4];
            float* disp[3];
            for (int c = 0; c < fields; ++c) {
                out[c] = ring(c, slot);
                std::memcpy(out[c], mFields[size_t(c)].data() + slab * size_t(k), slab * sizeof(float));
            }
            for (int a = 0; a < 3; ++a) disp[a] = ring(fields + a, slot);
            forwardSlab(k, out, disp);
        };
        auto backward = [&](int k) {
            const int slot = k & mask;
            const int below = std::max(k - 1, 0) & mask, above = std::min(k + 1, f.nz - 1) & mask;
            for (int j = 0; j < f.ny; ++j) {
                const uint8_t* reached = &mReached(0, j / factor, k / factor);
                const size_t row = size_t(f.nx) * size_t(j);
                const size_t rowS = size_t(f.nx) * size_t(std::max(j - 1, 0));
                const size_t rowN = size_t(f.nx) * size_t(std::min(j + 1, f.ny - 1));
                forEachRun(reached, g.nx, factor, [&](int begin, int end) {
                    for (int i0 = begin; i0 < end; i0 += kSpan) {
                        const int n = std::min(kSpan, end - i0);
                        const size_t at = row + size_t(i0);
                        alignas(32) float gx[kSpan], gy[kSpan], gz[kSpan];
                        const float *dx = ring(fields, slot) + at, *dy = ring(fields + 1, slot) + at,
                                    *dz = ring(fields + 2, slot) + at;
                        for (int m = 0; m < n; ++m) {
                            gx[m] = float(i0 + m) + dx[m];
                            gy[m] = float(j) + dy[m];
                            gz[m] = std::max(float(k - reach + 1), std::min(float(k + reach - 1), float(k) + dz[m]));
                        }
                        alignas(32) float back[4][kSpan], lo[4][kSpan], hi[4][kSpan];
                        float* b[4] = {back[0], back[1], back[2], back[3]};
                        sampleRingRow(mKernels, fwdRings, fields, f.nx, f.ny, f.nz, slots, gx, gy, gz, n, b);
                        for (int c = 0; c < fields; ++c) {
                            const float* p = ring(c, slot);
                            const float *pz0 = ring(c, below), *pz1 = ring(c, above);
                            for (int m = 0; m < n; ++m) {
                                const size_t i = size_t(i0 + m);
                                const size_t w = i > 0 ? i - 1 : i, e = i + 1 < size_t(f.nx) ? i + 1 : i;
                                const float v[7] = {p[row + i],  p[row + w],   p[row + e],  p[rowS + i],
                                                    p[rowN + i], pz0[row + i], pz1[row + i]};
                                float l = v[0], h = v[0];
                                for (int q = 1; q < 7; ++q) {
                                    l = std::min(l, v[q]);
                                    h = std::max(h, v[q]);
                                }
                                lo[c][m] = l;
                                hi[c][m] = h;
                            }
                            // Into a buffer, then over the field: the row kernel's last vector may
                            // overlap the one before it, so its output must not be an input.
                            float* phi = mFields[size_t(c)].data() + slab * size_t(k) + at;
                            alignas(32) float out[kSpan];
                            correctRow(mKernels, p + at, phi, back[c], lo[c], hi[c], n, out);
                            std::memcpy(phi, out, size_t(n) * sizeof(float));
                        }
                    }
                });
            }
        };
        pipelinedSweep(f.nz, reach, batch, forward, backward);
    }
    mMaxTurbulence = float(std::sqrt(double(*std::max_element(fastest.begin(), fastest.end()))) / double(toFine));
}

}  // namespace stoke
