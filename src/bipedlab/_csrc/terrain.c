/* Packed terrains: a line-by-line port of terrain.py's compiled `terrain_height`,
 * `terrain_slope` and `riser_near`.
 *
 * Packed forms (terrain.py, each class's `packed`):
 *   FLAT      [0, level]
 *   STAIRS    [1, start, signed rise, tread, count]
 *   TABLE     [2, x_min, resolution, count, heights (count)]
 *   STAIRCASE [3, start, tread, count, tread heights (count)]
 *   SLOPE     [4, start, slope]
 *
 * numba's math.floor returns an integer (int64); the C code converts the same way. Where
 * numba's conversion of a NaN would be undefined (and index out of the array), the C code
 * returns NaN instead of reading past the array: the only place the two may differ.
 */
#include <math.h>
#include <stdint.h>

#include "terrain.h"

/* H(x) of a packed terrain (Tzafestas et al. 1996, §4.3: stairs; treads horizontal). */
double bl_terrain_height(const double *T, double x) {
    int kind = (int)T[0];
    if (kind == BL_FLAT) return T[1];
    if (kind == BL_STAIRS) {
        double x0 = T[1], rise = T[2], tread = T[3], count = T[4];
        if (x < x0) return 0.0;
        if (isnan(x)) return x;
        double k = (double)(int64_t)floor((x - x0) / tread) + 1.0;
        if (k > count) k = count;
        return k * rise;
    }
    if (kind == BL_STAIRCASE) {
        double x0 = T[1], tread = T[2];
        int64_t count = (int64_t)T[3];
        if (x < x0) return 0.0;
        if (isnan(x)) return x;
        int64_t j = (int64_t)floor((x - x0) / tread);
        if (j > count - 1) j = count - 1;
        return T[4 + j];
    }
    if (kind == BL_SLOPE) return T[2] * (x - T[1]);
    /* TABLE: linear between the grid points, the end heights continued level. */
    double lo = T[1], res = T[2];
    int64_t count = (int64_t)T[3];
    double u = (x - lo) / res;
    if (u <= 0.0) return T[4];
    if (u >= (double)(count - 1)) return T[4 + count - 1];
    if (isnan(u)) return u;
    int64_t i = (int64_t)floor(u);
    double w = u - (double)i;
    return (1.0 - w) * T[4 + i] + w * T[4 + i + 1];
}

/* dH/dx of a packed terrain: 0 on treads, the ramp's slope, the table's right difference quotient. */
double bl_terrain_slope(const double *T, double x) {
    int kind = (int)T[0];
    if (kind == BL_SLOPE) return T[2];
    if (kind != BL_TABLE) return 0.0;
    double lo = T[1], res = T[2];
    int64_t count = (int64_t)T[3];
    double u = (x - lo) / res;
    if (u < 0.0 || u >= (double)(count - 1)) return 0.0;
    if (isnan(u)) return u;
    int64_t i = (int64_t)floor(u);
    return (T[4 + i + 1] - T[4 + i]) / res;
}

/* 1 when a stair riser (a jump of H) lies within tol of x. The nearest riser index is
 * Python's round() of the tread count, which numba computes rounding half to even: C's
 * nearbyint in the default rounding mode, the same. */
int bl_riser_near(const double *T, double x, double tol) {
    int kind = (int)T[0];
    double x0, tread;
    int64_t count;
    if (kind == BL_STAIRCASE) {
        x0 = T[1];
        tread = T[2];
        count = (int64_t)T[3];
    } else if (kind == BL_STAIRS) {
        x0 = T[1];
        tread = T[3];
        count = (int64_t)T[4];
    } else {
        return 0;
    }
    double r = nearbyint((x - x0) / tread);
    if (isnan(r)) return 0; /* numba: an undefined conversion; |NaN - ...| <= tol is false anyway */
    int64_t k = (int64_t)r;
    if (k < 0) k = 0;
    if (k > count - 1) k = count - 1;
    return fabs(x - (x0 + (double)k * tread)) <= tol;
}
