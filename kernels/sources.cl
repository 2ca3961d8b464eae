/* Sources (solver/sim/emitter.cpp on the device): inside a source's shape, with a one-voxel soft
 * edge, density and fuel grow by rate dt, temperature rises to at least the source's, and faces are
 * blended towards the source velocity; value noise (kernels/noise.h, the host's) varies the rates.
 * Signed distances are in double where the device has it, as on the host. The source's block is
 * StokeSource (kernels/params.h); params.h, noise.h and shape_distance.h come first.
 * One launch per source over the index box of its cells (offset lo). */

/* Shape::signedDistance (kernels/shape_distance.h) of the source's shape. */
inline float stoke_signed_distance(__constant const StokeSource* s, float px, float py, float pz)
{
    const StokeShape shape = s->shape;
    return stoke_shape_distance(&shape, px, py, pz);
}

inline float stoke_emit_coverage(__constant const StokeSource* s, float px, float py, float pz)
{
    const float d = stoke_signed_distance(s, px, py, pz);
    if (!s->surface) return stoke_clamp(0.5f - d / s->dx, 0.f, 1.f);
    return stoke_clamp(0.5f - d / s->dx, 0.f, 1.f) * (1.f - stoke_clamp(0.5f - (d + s->dx) / s->dx, 0.f, 1.f));
}

inline float stoke_modulation(__constant const StokeSource* s, float px, float py, float pz)
{
    if (s->amplitude <= 0.f) return 1.f;
    return stoke_max(0.f, 1.f + s->amplitude * stoke_value_noise(px / s->scale, py / s->scale, pz / s->scale,
                                                                  s->noiseTime, s->seed));
}

__kernel void source_cells(__constant const StokeSource* s, int i0, int j0, int k0, int nx, int ny,
                           __global float* density, __global float* temperature, __global float* fuel)
{
    const int i = i0 + get_global_id(0), j = j0 + get_global_id(1), k = k0 + get_global_id(2);
    const float px = s->ox + ((float)i + 0.5f) * s->dx;
    const float py = s->oy + ((float)j + 0.5f) * s->dx;
    const float pz = s->oz + ((float)k + 0.5f) * s->dx;
    const float w = stoke_emit_coverage(s, px, py, pz);
    if (w <= 0.f) return;
    const float m = stoke_modulation(s, px, py, pz);
    const size_t n = stoke_linear_index(i, j, k, nx, ny);
    density[n] += s->density * s->dt * w * m;
    if (s->hasFuel) fuel[n] += s->fuel * s->dt * w * m;
    if (s->hasTemperature) {
        const float target = s->ambient + (s->temperature - s->ambient) * w * stoke_min(m, 1.f);
        const float t = temperature[n];
        temperature[n] = stoke_max(t, target);
    }
}

/* Faces of component `axis` in the box, blended towards `target` by their coverage. */
__kernel void source_faces(__constant const StokeSource* s, int axis, float target, int i0, int j0, int k0,
                           int nx, int ny, __global float* vel)
{
    const int i = i0 + get_global_id(0), j = j0 + get_global_id(1), k = k0 + get_global_id(2);
    float fx = (float)i + 0.5f, fy = (float)j + 0.5f, fz = (float)k + 0.5f;
    if (axis == 0) fx -= 0.5f;
    if (axis == 1) fy -= 0.5f;
    if (axis == 2) fz -= 0.5f;
    const float w = stoke_emit_coverage(s, s->ox + fx * s->dx, s->oy + fy * s->dx, s->oz + fz * s->dx);
    if (w <= 0.f) return;
    const size_t n = stoke_face_index(axis, i, j, k, nx, ny);
    const float u = vel[n];
    vel[n] = u + (target - u) * w;
}
