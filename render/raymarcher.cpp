// The volume integrator (see raymarcher.h).
#include "render/raymarcher.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "render/phase.h"
#include "render/sampling.h"
#include "solver/core/parallel.h"

namespace stoke {
namespace {

constexpr int kMaxChannels = 64;
// Surfaces crossed by one camera ray before it gives up (each ember it passes is one).
constexpr int kMaxSurfaceHits = 32;

Vec3 mul(const Vec3& a, const Vec3& b) { return Vec3(a.x * b.x, a.y * b.y, a.z * b.z); }

// What a camera ray has gathered so far.
struct RayState {
    float transmittance = 1.f;
    Vec3 emission, scatter, points;
    float depth = std::numeric_limits<float>::infinity();
    bool done() const { return transmittance < Raymarcher::kMinTransmittance; }
};

}  // namespace

Raymarcher::Raymarcher(const VolumeGrid& grid, const ShadingVolume& volume, const EnvironmentSettings& environment,
                       const Camera& camera, const MarchSettings& settings, const SurfaceShader* surface)
    : mGrid(grid), mVolume(volume), mEnvironment(environment), mCamera(camera), mSettings(settings), mSurface(surface)
{
    if (volume.blocks.channels > kMaxChannels)
        throw std::invalid_argument("too many lights: the renderer takes at most " +
                                    std::to_string(kMaxChannels - 7) + " lights");
}

int Raymarcher::tileCount() const
{
    const int tx = (mCamera.width() + kTileSize - 1) / kTileSize, ty = (mCamera.height() + kTileSize - 1) / kTileSize;
    return tx * ty;
}

namespace {

// Marches one ray segment [0, tMaxWorld) through the volume (world ray, unit direction).
// recordDepth: the segment continues the camera ray unbent, `depthOffset` metres from the camera.
void marchVolume(const VolumeGrid& grid, const ShadingVolume& vol, const Ray& ray, float tMaxWorld, float jitter,
                 float stepVoxels, const Vec3& cameraForward, bool recordDepth, float depthOffset, float time,
                 VolumeGrid::SpanMarcher* marcher, RayState* st)
{
    const Vec3 rawDir = grid.worldToIndexDirection(ray.dir);
    const float indexPerMetre = length(rawDir);
    const Vec3 o = grid.worldToIndex(ray.origin), d = rawDir / indexPerMetre;
    if (!marcher->start(o, d)) return;
    const double tMax = double(tMaxWorld) * double(indexPerMetre);
    const double dt = double(stepVoxels);
    const float dtMetres = stepVoxels / indexPerMetre;
    const VoxelBlocks& blocks = vol.blocks;
    const int em = vol.emissionChannel, amb = vol.ambientChannel;
    const bool blurred = vol.blurred() && time != 0.f;

    // A directional light's phase term is the same all along the ray.
    float dirPhase[kMaxChannels];
    for (size_t l = 0; l < vol.lights.size(); ++l)
        if (vol.lights[l].kind == ShadingLight::Kind::Directional)
            dirPhase[l] = henyeyGreenstein(dot(vol.lights[l].travelWorld, -ray.dir), vol.anisotropy);

    float ch[kMaxChannels];
    double t0 = 0.0, t1 = 0.0, anchor = 0.0;
    bool anchored = false;
    while (marcher->next(&t0, &t1)) {
        if (t0 >= tMax) break;
        t1 = std::min(t1, tMax);
        // One lattice of sample points per ray, offset by the ray's jitter, across all spans.
        if (!anchored) {
            anchor = t0;
            anchored = true;
        }
        for (double k = std::max(0.0, std::ceil((t0 - anchor) / dt - double(jitter)));; k += 1.0) {
            const double t = anchor + (k + double(jitter)) * dt;
            if (t > t1) break;
            const Vec3 p = o + d * float(t);
            if (blurred) {
                // What is at p at `time` was at p - v time at the frame's time (to first order). The
                // velocity of the nearest voxel: it moves the lookup by about a voxel, so a voxel's
                // worth of velocity detail is below what the blur shows, at a third of a sample's cost.
                const float* v =
                    vol.velocity.voxel(int(std::lround(p.x)), int(std::lround(p.y)), int(std::lround(p.z)));
                blocks.sample(p - Vec3(v[0], v[1], v[2]) * time, ch);
            } else {
                blocks.sample(p, ch);
            }
            const float sigma = ch[ShadingVolume::kSigma];
            const bool emits = em >= 0 && (ch[em] > 0.f || ch[em + 1] > 0.f || ch[em + 2] > 0.f);
            if (!(sigma > 0.f) && !emits) continue;
            const float segmentT = std::exp(-sigma * dtMetres);
            const float absorbed = 1.f - segmentT;
            if (sigma > 0.f) {
                Vec3 in;
                for (size_t l = 0; l < vol.lights.size(); ++l) {
                    const ShadingLight& light = vol.lights[l];
                    const float shadow = ch[light.channel];
                    if (light.kind == ShadingLight::Kind::Directional) {
                        in += light.radiance * (dirPhase[l] * shadow);
                    } else {
                        const Vec3 toLight = light.positionIndex - p;
                        const float r = std::max(0.5f, length(toLight));
                        const float rMetres = r / indexPerMetre;
                        const float phase = henyeyGreenstein(dot(toLight / r, d), vol.anisotropy);
                        in += light.radiance * (phase * shadow / (rMetres * rMetres));
                    }
                }
                if (amb >= 0) in += Vec3(ch[amb], ch[amb + 1], ch[amb + 2]);
                st->scatter += mul(vol.albedo, in) * (st->transmittance * absorbed);
            }
            if (emits) {
                // Emission per metre integrated over the segment: (1 - e^{-sigma dt}) / sigma.
                const float w = sigma * dtMetres > 1e-4f ? absorbed / sigma : dtMetres;
                st->emission += Vec3(ch[em], ch[em + 1], ch[em + 2]) * (st->transmittance * w);
            }
            const float after = st->transmittance * segmentT;
            if (recordDepth && std::isinf(st->depth) && 1.f - after >= Raymarcher::kDepthOpacity)
                st->depth = (depthOffset + float(t / double(indexPerMetre))) * dot(ray.dir, cameraForward);
            st->transmittance = after;
            if (st->done()) return;
        }
    }
}

}  // namespace

PixelValue Raymarcher::traceRay(const Ray& ray, float jitter, VolumeGrid::SpanMarcher* marcher, float time) const
{
    RayState st;
    Ray cur = ray;
    // The ray stays the camera's, unbent, across points (they only pass light on); `travelled` is
    // how far along it the current segment starts.
    bool unbent = true;
    float travelled = 0.f;
    for (int hit = 0; hit <= kMaxSurfaceHits; ++hit) {
        SurfaceHit surface;
        const bool hitSurface =
            mSurface && hit < kMaxSurfaceHits &&
            mSurface->intersect(cur, std::numeric_limits<float>::infinity(), &surface);
        const float tMax = hitSurface ? surface.t : std::numeric_limits<float>::infinity();
        marchVolume(mGrid, mVolume, cur, tMax, jitter, mSettings.stepVoxels, mCamera.forward(), unbent, travelled,
                    time, marcher, &st);
        if (!hitSurface || st.done()) break;
        const SurfaceResponse r = mSurface->shade(cur, surface);
        (r.pointsLayer ? st.points : st.scatter) += r.radiance * st.transmittance;
        // A surface marks the depth; a point only where it covers the ray enough (not a faint
        // streak's tail).
        const bool marks = !r.pointsLayer || 1.f - r.transmission >= kDepthOpacity;
        if (unbent && marks && std::isinf(st.depth))
            st.depth = (travelled + surface.t) * dot(cur.dir, mCamera.forward());
        st.transmittance *= r.transmission;
        if (r.pointsLayer)
            travelled += length(r.continuation.origin - cur.origin);
        else
            unbent = false;
        cur = r.continuation;
        if (st.done() || r.ends) break;
    }
    PixelValue px;
    px.emission = st.emission;
    px.scatter = st.scatter;
    px.points = st.points;
    px.alpha = 1.f - st.transmittance;
    px.depth = st.depth;
    px.background = mEnvironment.radiance(cur.dir, mSettings.skyUp);
    return px;
}

void Raymarcher::renderTile(int tile, Film* film, VolumeGrid::SpanMarcher* marcher) const
{
    const int tilesX = (mCamera.width() + kTileSize - 1) / kTileSize;
    const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
    const int x1 = std::min(mCamera.width(), x0 + kTileSize), y1 = std::min(mCamera.height(), y0 + kTileSize);
    const float inv = 1.f / float(mSettings.samples);
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            Pcg32 rng = pixelRng(mSettings.seed, mSettings.frame, x, y);
            PixelValue sum;
            Vec3 firstBackground, backgroundOffsets;
            for (int s = 0; s < mSettings.samples; ++s) {
                const float sx = rng.uniform(), sy = rng.uniform(), jitter = rng.uniform();
                // Drawn only under motion blur (so that unblurred images keep their samples), one
                // stratum of the shutter per sample.
                const float time = mSettings.shutterSeconds > 0.f
                                       ? ((float(s) + rng.uniform()) * inv - 0.5f) * mSettings.shutterSeconds
                                       : 0.f;
                const PixelValue v = traceRay(mCamera.ray(float(x) + sx, float(y) + sy), jitter, marcher, time);
                sum.emission += v.emission;
                sum.scatter += v.scatter;
                sum.points += v.points;
                sum.alpha += v.alpha;
                // The background's mean as the first sample plus the mean offset from it, so that a
                // constant sky comes out exactly that colour at any sample count.
                if (s == 0) firstBackground = v.background;
                backgroundOffsets += v.background - firstBackground;
                sum.depth = std::min(sum.depth, v.depth);
            }
            PixelValue& out = film->at(x, y);
            out.emission = sum.emission * inv;
            out.scatter = sum.scatter * inv;
            out.points = sum.points * inv;
            out.alpha = sum.alpha * inv;
            out.background = firstBackground + backgroundOffsets * inv;
            out.depth = sum.depth;
        }
    }
}

void Raymarcher::render(Film* film, const std::function<void(int, int)>& onTile) const
{
    if (film->width() != mCamera.width() || film->height() != mCamera.height())
        throw std::invalid_argument("the film's size differs from the camera's resolution");
    const int tiles = tileCount();
    std::atomic<int> done{0};
    const VolumeGrid::SpanMarcher master = mGrid.spanMarcher();
    parallelFor(tiles, [&](int tile) {
        VolumeGrid::SpanMarcher marcher(master);
        renderTile(tile, film, &marcher);
        const int n = ++done;
        if (onTile) onTile(n, tiles);
    });
}

}  // namespace stoke
