/* The right-hand side of the pressure system (solver/step/pressure.cpp): b = -dx div u* in fluid
 * cells (the net inflow of the cell, m/s), plus dx times a prescribed divergence (fire's expansion)
 * where one is given; 0 in cells without an unknown. Defines: STOKE_NX, STOKE_NY, STOKE_NZ. */

__kernel void pressure_rhs(__global const float* u, __global const float* v, __global const float* w,
                           __global const uchar* type, __global const float* target, int hasTarget,
                           float targetToFlux, __global float* b)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t n = stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
    const float du =
        u[stoke_face_index(0, i + 1, j, k, STOKE_NX, STOKE_NY)] - u[stoke_face_index(0, i, j, k, STOKE_NX, STOKE_NY)];
    const float dv =
        v[stoke_face_index(1, i, j + 1, k, STOKE_NX, STOKE_NY)] - v[stoke_face_index(1, i, j, k, STOKE_NX, STOKE_NY)];
    const float dw =
        w[stoke_face_index(2, i, j, k + 1, STOKE_NX, STOKE_NY)] - w[stoke_face_index(2, i, j, k, STOKE_NX, STOKE_NY)];
    float rhs = -((du + dv) + dw);
    if (hasTarget) rhs += target[n] * targetToFlux;
    b[n] = (type[n] & STOKE_POISSON_UNKNOWN) ? rhs : 0.f;
}
