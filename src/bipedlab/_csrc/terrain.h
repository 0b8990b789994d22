/* bipedlab C core, leaf: the packed terrains (a port of terrain.py's compiled functions). */
#ifndef BIPEDLAB_TERRAIN_H
#define BIPEDLAB_TERRAIN_H

/* Terrain kinds (terrain.FLAT ... SLOPE). */
#define BL_FLAT 0
#define BL_STAIRS 1
#define BL_TABLE 2
#define BL_STAIRCASE 3
#define BL_SLOPE 4

/* terrain.terrain_height: H(x) of a packed terrain. */
double bl_terrain_height(const double *T, double x);

/* terrain.terrain_slope: dH/dx of a packed terrain (0 on treads). */
double bl_terrain_slope(const double *T, double x);

/* bl_terrain_height and bl_terrain_slope with flat ground answered inline: the loop's monitors
 * ask for the height five times per substep, and the call (its registers saved and restored
 * around it) cost more than the answer on flat ground (D52). The same numbers. */
static inline double bl_terrain_height_at(const double *T, double x) {
    return (int)T[0] == BL_FLAT ? T[1] : bl_terrain_height(T, x);
}

static inline double bl_terrain_slope_at(const double *T, double x) {
    return (int)T[0] == BL_FLAT ? 0.0 : bl_terrain_slope(T, x);
}

/* terrain.riser_near: 1 when a stair riser lies within tol of x. */
int bl_riser_near(const double *T, double x, double tol);

#endif
