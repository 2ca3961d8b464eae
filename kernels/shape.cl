/* The scene's analytic shapes on the device: Shape::signedDistance (solver/sim/scene.cpp) with the
 * same operations, in double where the device has it as on the host, so a point gets the float
 * nearest its exact distance on both. Used by the sources and by the liquid's emitters and static
 * colliders. The shape's block is StokeShape (kernels/params.h, which comes first). */

#ifdef STOKE_HAS_FP64
typedef double stoke_real;
#else
typedef float stoke_real;
#endif

inline float stoke_shape_distance(const StokeShape* s, float px, float py, float pz)
{
    if (s->type == 0) {
        const stoke_real dx = (stoke_real)px - s->cx, dy = (stoke_real)py - s->cy, dz = (stoke_real)pz - s->cz;
        return (float)(sqrt(dx * dx + dy * dy + dz * dz) - (stoke_real)s->radius);
    }
    const float p[3] = {px, py, pz};
    if (s->type == 2) {
        const float a[3] = {s->minx, s->miny, s->minz};
        const float b[3] = {s->maxx, s->maxy, s->maxz};
        stoke_real ab[3], ap[3], ab2 = 0, apab = 0;
        for (int c = 0; c < 3; ++c) {
            ab[c] = (stoke_real)b[c] - (stoke_real)a[c];
            ap[c] = (stoke_real)p[c] - (stoke_real)a[c];
            ab2 += ab[c] * ab[c];
            apab += ap[c] * ab[c];
        }
        stoke_real t = ab2 > 0 ? apab / ab2 : 0;
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        stoke_real d2 = 0;
        for (int c = 0; c < 3; ++c) d2 += (ap[c] - t * ab[c]) * (ap[c] - t * ab[c]);
        return (float)(sqrt(d2) - (stoke_real)s->radius);
    }
    const float mn[3] = {s->minx, s->miny, s->minz};
    const float mx[3] = {s->maxx, s->maxy, s->maxz};
    stoke_real q[3];
    for (int a = 0; a < 3; ++a) {
        const stoke_real c = (stoke_real)0.5 * ((stoke_real)mn[a] + (stoke_real)mx[a]);
        const stoke_real h = (stoke_real)0.5 * ((stoke_real)mx[a] - (stoke_real)mn[a]);
        q[a] = fabs((stoke_real)p[a] - c) - h;
    }
    stoke_real outside = 0;
    for (int a = 0; a < 3; ++a) {
        const stoke_real o = q[a] < 0 ? 0 : q[a]; /* std::max(qa, 0.0) */
        outside += o * o;
    }
    const stoke_real m12 = q[1] < q[2] ? q[2] : q[1];
    const stoke_real m = q[0] < m12 ? m12 : q[0];
    const stoke_real inside = 0 < m ? 0 : m; /* std::min(max, 0.0) */
    return (float)(sqrt(outside) + inside);
}
