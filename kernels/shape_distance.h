/* The exact signed distance (m, negative inside) of a scene's analytic shapes, shared by the host
 * (Shape::signedDistance, solver/core/shape.cpp) and the kernels (the sources' kernels/sources.cl,
 * the liquid's emitters and colliders in kernels/flip.cl): Quilez's distance functions, the box's
 * interior term making it exact inside as well as outside, the capsule's the distance to its axis
 * segment less the radius. Evaluated in double (on a device without fp64, in float), so a point a
 * few metres from the origin gets the float nearest its exact distance; the same operations in the
 * same order everywhere, no contraction. Valid C99, C++17 and OpenCL C; kernels/layout.h and
 * kernels/params.h (StokeShape) come first on the device. */
#ifndef STOKE_KERNELS_SHAPE_DISTANCE_H
#define STOKE_KERNELS_SHAPE_DISTANCE_H

#ifdef __OPENCL_VERSION__
#pragma OPENCL FP_CONTRACT OFF
#ifdef STOKE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double stoke_shape_real;
#else
typedef float stoke_shape_real;
#endif
#else
#include <math.h>

#include "layout.h"
#include "params.h"
typedef double stoke_shape_real;
#endif

STOKE_FN float stoke_shape_distance(const StokeShape* s, float px, float py, float pz)
{
    typedef stoke_shape_real R;
    if (s->type == 0) {
        const R dx = (R)px - (R)s->cx, dy = (R)py - (R)s->cy, dz = (R)pz - (R)s->cz;
        return (float)(sqrt(dx * dx + dy * dy + dz * dz) - (R)s->radius);
    }
    const float p[3] = {px, py, pz};
    if (s->type == 2) {
        const float a[3] = {s->minx, s->miny, s->minz};
        const float b[3] = {s->maxx, s->maxy, s->maxz};
        R ab[3], ap[3], ab2 = 0, apab = 0;
        for (int c = 0; c < 3; ++c) {
            ab[c] = (R)b[c] - (R)a[c];
            ap[c] = (R)p[c] - (R)a[c];
            ab2 += ab[c] * ab[c];
            apab += ap[c] * ab[c];
        }
        R t = ab2 > 0 ? apab / ab2 : 0;
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        R d2 = 0;
        for (int c = 0; c < 3; ++c) d2 += (ap[c] - t * ab[c]) * (ap[c] - t * ab[c]);
        return (float)(sqrt(d2) - (R)s->radius);
    }
    /* q: per-axis distance outside the box's slab (negative inside the slab). */
    const float mn[3] = {s->minx, s->miny, s->minz};
    const float mx[3] = {s->maxx, s->maxy, s->maxz};
    R q[3];
    for (int c = 0; c < 3; ++c) {
        const R centre = (R)0.5 * ((R)mn[c] + (R)mx[c]);
        const R halfWidth = (R)0.5 * ((R)mx[c] - (R)mn[c]);
        q[c] = fabs((R)p[c] - centre) - halfWidth;
    }
    R outside = 0;
    for (int c = 0; c < 3; ++c) {
        const R o = q[c] < 0 ? 0 : q[c];
        outside += o * o;
    }
    const R m12 = q[1] < q[2] ? q[2] : q[1];
    const R m = q[0] < m12 ? m12 : q[0];
    const R inside = 0 < m ? 0 : m;
    return (float)(sqrt(outside) + inside);
}

#endif
