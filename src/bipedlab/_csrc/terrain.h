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

/* terrain.riser_near: 1 when a stair riser lies within tol of x. */
int bl_riser_near(const double *T, double x, double tol);

#endif
