/*
 * vt_datagen.h - synthetic terrain and point sets for tests and benchmarks.
 *
 * The vt_datagen static library generates height fields and samplings of
 * them.  Every output is a pure function of its arguments (parameters and a
 * 64-bit seed): identical arguments give byte-identical results on any
 * machine with IEEE-754 binary64 arithmetic and FLT_EVAL_METHOD == 0 (every
 * x86-64 and AArch64 compiler; not x87).  To make that true the generators
 *   - draw randomness only from SplitMix64 (Steele, Lea & Flood 2014) and
 *     from hashes of integer lattice coordinates, never from rand();
 *   - use only + - * / and sqrt, which IEEE-754 rounds correctly, plus exact
 *     operations (floor, fabs, comparisons, conversions).  exp, log and the
 *     sine and cosine are computed by private polynomial code
 *     (datagen_math.c) instead of libm, whose results differ by an ulp
 *     between libm versions;
 *   - are compiled with -ffp-contract=off, so no compiler fuses a*b+c.
 *
 * Coordinates.  A field is defined on the unit square: u runs west to east,
 * v runs south to north, both in [0, 1].  Grids are row-major with row 0 at
 * the north edge (v = 1) and column 0 at the west edge (u = 0), the layout
 * of ../shared/data.
 *
 * Status codes are the project's (voroterra/status.h): VT_OK, VT_E_INVALID
 * for an argument outside its documented bounds, VT_E_NOMEM when scratch
 * memory (plain malloc) runs out, VT_E_NOT_FOUND for an unknown name.
 *
 * Thread safety: the library has no global state; every function may be
 * called from any number of threads at once, on distinct output buffers.
 */
#ifndef VT_DATAGEN_H
#define VT_DATAGEN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <voroterra/status.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------ */
/* Height fields                                                             */
/* ------------------------------------------------------------------------ */

/*
 * The generators.  Parameters are listed as  index name (default) [min, max];
 * "int" marks a parameter that must hold an integer value.  All bounds are
 * inclusive and can also be queried with vt_datagen_param_info().
 *
 * VT_DATAGEN_PLANE           z = z0 + slope_u*u + slope_v*v, evaluated in that order.
 *     0 z0 (0) [-1e9, 1e9]   1 slope_u (1) [-1e9, 1e9]   2 slope_v (0.5) [-1e9, 1e9]
 * VT_DATAGEN_STEP            a straight cliff: high where
 *                            (u-0.5)*cos(angle) + (v-0.5)*sin(angle) >= offset, else low.
 *     0 angle (0) [-360, 360] degrees, direction of the uphill normal (0 = east side high)
 *     1 offset (0) [-1, 1]   2 low (0) [-1e9, 1e9]   3 high (1) [-1e9, 1e9]
 * VT_DATAGEN_FRANKE          base + amplitude * F(u, v), F the test function of
 *                            Franke (1979); on the square its range is
 *                            [0.0011153, 1.2200326] (maximum near (0.2060, 0.2081),
 *                            minimum near (0.4557, 0.7842)).
 *     0 amplitude (1) [-1e9, 1e9]   1 base (0) [-1e9, 1e9]
 * VT_DATAGEN_FBM             fractional Brownian motion: a sum of octaves of 2-D
 *                            gradient noise (Perlin 2002), each octave rotated
 *                            by atan(3/4) and scaled by lacunarity; the sum is
 *                            divided by the sum of the octave weights, so the
 *                            raw value lies in [-1, 1] (typically within +-0.6).
 *     0 octaves (6) [1, 16] int   1 lacunarity (2) [1.25, 4]   2 gain (0.5) [0, 1]
 *     3 frequency (4) [0.0625, 1024] cycles across the square
 *     4 amplitude (1) [-1e9, 1e9]   5 base (0) [-1e9, 1e9]
 * VT_DATAGEN_RIDGED          Musgrave's ridged multifractal (Ebert et al.,
 *                            "Texturing and Modeling", ch. 16): octave weights
 *                            lacunarity^(-h*i), each octave damped by
 *                            clamp(gain * previous signal); normalised by the
 *                            sum of the weights, raw value in about [0, offset^2].
 *     0 octaves (6) [1, 16] int   1 lacunarity (2) [1.25, 4]   2 h (1) [0, 2]
 *     3 offset (1) [0, 2]   4 gain (2) [0, 8]   5 frequency (3) [0.0625, 1024]
 *     6 amplitude (1) [-1e9, 1e9]   7 base (0) [-1e9, 1e9]
 * VT_DATAGEN_DIAMOND_SQUARE  Fournier, Fussell & Carpenter (1982) on a
 *                            (2^levels + 1)^2 lattice spanning the square; the
 *                            displacement range shrinks by 2^-roughness per
 *                            level, each node's displacement is a hash of
 *                            (seed, node), and values between nodes are
 *                            bilinear.  A grid of exactly (2^levels+1)^2
 *                            samples reproduces the lattice; other sizes
 *                            resample it.  vt_datagen_eval() is cheap (it
 *                            computes only the O(levels) nodes a point depends
 *                            on) and agrees bit for bit with grids, so
 *                            scattered samplings see the same surface.
 *     0 levels (9) [1, 16] int   1 roughness (0.8) [0, 2]
 *     2 amplitude (1) [-1e9, 1e9]   3 base (0) [-1e9, 1e9]
 * VT_DATAGEN_CALDERA         a synthetic Crater Lake: outer flanks falling from
 *                            the rim crest towards base_height, a steep inner
 *                            wall, a lake whose surface is exactly lake_level
 *                            (every submerged sample has that value), and a
 *                            cinder cone with a summit crater west of the centre
 *                            (Wizard Island).  The seed perturbs the rim outline
 *                            and crest heights and drives the fBm roughness and
 *                            the radial gullies of the flanks.
 *                            Heights in metres; distances in units of the
 *                            square's shorter side (see aspect).
 *     0 rim_radius (0.36) [0.05, 0.5]   1 rim_height (2300) [-1e5, 1e5]
 *     2 lake_level (1883) [-1e5, 1e5]   3 base_height (1520) [-1e5, 1e5]
 *     4 cone_height (2113) [-1e5, 1e5]  5 cone_radius (0.06) [0, 0.25] (0 = no cone)
 *     6 roughness (30) [0, 1e4] metres of fBm   7 aspect (1) [0.1, 10] width/height
 *       of the area the square maps to, so the caldera stays round on a
 *       non-square grid (336/459 for the Crater Lake cut)
 */
enum vt_datagen_kind {
    VT_DATAGEN_PLANE = 0,
    VT_DATAGEN_STEP = 1,
    VT_DATAGEN_FRANKE = 2,
    VT_DATAGEN_FBM = 3,
    VT_DATAGEN_RIDGED = 4,
    VT_DATAGEN_DIAMOND_SQUARE = 5,
    VT_DATAGEN_CALDERA = 6
};
#define VT_DATAGEN_KIND_COUNT 7

/* Room for the parameters of any generator; unused slots are ignored. */
#define VT_DATAGEN_MAX_PARAMS 8

/* A height field: plain data, copy it freely.  Fill it with
 * vt_datagen_field_default(), then change seed or params[]. */
struct vt_datagen_field {
    enum vt_datagen_kind kind;
    uint64_t seed;
    double params[VT_DATAGEN_MAX_PARAMS];
};

/* Description of one parameter; the strings are static. */
struct vt_datagen_param_info {
    const char *name; /* lowercase identifier, as used by --param name=value */
    const char *doc;  /* one-line description */
    double def;       /* default */
    double min, max;  /* inclusive bounds */
    bool integer;     /* the value must be integral */
};

/*
 * Name of a generator ("plane", "step", "franke", "fbm", "ridged",
 * "diamond-square", "caldera").
 * @return a static string, or NULL for a value outside the enum.  Thread-safe.
 */
const char *vt_datagen_kind_name(enum vt_datagen_kind kind);

/*
 * Looks a generator up by the name vt_datagen_kind_name() gives it
 * (also accepts "ds" for diamond-square).
 *   name IN  NUL-terminated, borrowed.     kind OUT  set on success only.
 * @return VT_OK, VT_E_INVALID (a NULL pointer) or VT_E_NOT_FOUND.  Thread-safe.
 */
int vt_datagen_kind_from_name(const char *name, enum vt_datagen_kind *kind);

/* Number of parameters of a generator (0 for an unknown kind).  Thread-safe. */
unsigned vt_datagen_param_count(enum vt_datagen_kind kind);

/*
 * Describes parameter `index` of `kind`.
 *   info OUT  set on success only.
 * @return VT_OK, VT_E_INVALID (unknown kind or NULL info) or VT_E_NOT_FOUND
 *         (index >= vt_datagen_param_count(kind)).  Thread-safe.
 */
int vt_datagen_param_info(enum vt_datagen_kind kind, unsigned index,
                          struct vt_datagen_param_info *info);

/*
 * Describes the parameter called `name` of `kind`.
 *   name IN  borrowed.    info OUT  set on success only.
 * @return VT_OK, VT_E_INVALID (unknown kind, NULL pointer) or VT_E_NOT_FOUND.
 */
int vt_datagen_param_lookup(enum vt_datagen_kind kind, const char *name,
                            struct vt_datagen_param_info *info);

/*
 * Fills *field with `kind`, seed 0 and the default of every parameter
 * (unused slots are 0).
 * @return VT_OK or VT_E_INVALID (unknown kind, NULL field).  Thread-safe.
 */
int vt_datagen_field_default(enum vt_datagen_kind kind, struct vt_datagen_field *field);

/*
 * Sets the parameter called `name` of field->kind to `value`.
 *   field INOUT  left unchanged on failure.    name IN  borrowed.
 * @return VT_OK; VT_E_NOT_FOUND if the generator has no such parameter;
 *         VT_E_INVALID for a NULL pointer, an unknown kind, or a value that is
 *         not finite, outside the bounds, or not integral where required.
 */
int vt_datagen_field_set(struct vt_datagen_field *field, const char *name, double value);

/*
 * Checks that field->kind is known and every parameter lies in its bounds.
 * @return VT_OK or VT_E_INVALID.  Thread-safe.
 */
int vt_datagen_field_check(const struct vt_datagen_field *field);

/*
 * Height of the field at (u, v), u west->east and v south->north in [0, 1].
 * Points up to one unit outside the square extrapolate (diamond-square
 * clamps to the square).
 * @return the height, or NaN if the field fails vt_datagen_field_check(), if
 *         u or v is NaN, or if u or v lies outside [-1, 2].  Thread-safe;
 *         allocates nothing.
 */
double vt_datagen_eval(const struct vt_datagen_field *field, double u, double v);

/*
 * Samples the field on a w x h grid: out[r*w + c] = (float)eval(u, v) with
 * u = c/(w-1), v = (h-1-r)/(h-1) (u = 0.5 when w == 1, v = 0.5 when h == 1),
 * so row 0 is the north edge and the grid's corners are the square's.
 *   out OUT  [w*h], caller-allocated, borrowed.
 * @return VT_OK; VT_E_INVALID (NULL pointer, w or h zero, w*h not
 *         representable in size_t, or a bad field); VT_E_NOMEM (only
 *         diamond-square allocates: a lattice of (2^levels+1)^2 doubles when
 *         that is cheaper than pointwise evaluation).  Thread-safe.
 */
int vt_datagen_grid(const struct vt_datagen_field *field, uint32_t w, uint32_t h, float *out);

/*
 * Punches no-data holes into a grid: sets cells to NaN (the bit pattern
 * 0x7fc00000, so the bytes are reproducible) until exactly
 * round(fraction * w * h) cells are NaN, counting NaNs already present
 * (a grid that has more already is left as it is).
 * Holes are blobs: discs of radius (0.5..1.5) * radius with an outline
 * wobbled by random 2nd and 3rd harmonics, each centred on a cell that is
 * not yet a hole; the last blob is cut short when the target is met.
 *   grid     INOUT  [w*h], borrowed.
 *   fraction IN     [0, 1].
 *   radius   IN     mean blob radius in cells, [0, 1e6]; 0 selects
 *                   max(1, min(w, h) / 20).
 *   seed     IN     any value.
 *   nodata   OUT    optional (may be NULL): the number of NaN cells after the call.
 * @return VT_OK or VT_E_INVALID (NULL grid, w or h zero, w*h not
 *         representable in size_t, fraction or radius out of bounds).  The
 *         result depends on the grid only through which cells are NaN.
 *         Thread-safe; allocates nothing.
 */
int vt_datagen_holes(float *grid, uint32_t w, uint32_t h, double fraction, double radius,
                     uint64_t seed, size_t *nodata);

/* ------------------------------------------------------------------------ */
/* Scattered samplings                                                       */
/* ------------------------------------------------------------------------ */

/*
 * How scattered points are placed in the box.  Sampling parameters (in
 * vt_datagen_points_params.params[], same notation as above):
 *
 * VT_DATAGEN_SAMPLING_UNIFORM    independent uniform points.  No parameters.
 * VT_DATAGEN_SAMPLING_POISSON    Poisson-disk by dart throwing (Cook 1986) with a
 *                                background grid (Bridson 2007): no two points
 *                                closer than min_dist (distance^2 >= min_dist^2
 *                                in double arithmetic).
 *     0 min_dist (0) [0, 1e300]  0 selects sqrt(0.45 * area / count), about
 *       65% of the densest random packing.  Fails with VT_E_INVALID if
 *       `count` points do not fit after 100*count + 10000 darts.
 * VT_DATAGEN_SAMPLING_CLUSTERED  a Thomas process: `clusters` uniform centres;
 *                                each point is either uniform (probability
 *                                background) or a centre plus a Gaussian offset
 *                                (Marsaglia's polar method) redrawn until it
 *                                falls inside the box.
 *     0 clusters (16) [1, 1e6] int   1 sigma (0.03) [1e-6, 1] of the box's shorter side
 *     2 background (0.1) [0, 1]
 * VT_DATAGEN_SAMPLING_SCANLINES   airborne-lidar-like: parallel scan lines at
 *                                heading degrees (0 = lines run east-west), points
 *                                `ratio` times denser along a line than across
 *                                lines, each position jittered by jitter times
 *                                its spacing; the pattern is laid out about 15%
 *                                denser than needed and exactly `count` points
 *                                are kept by uniform selection (dropouts), in
 *                                scan order.
 *     0 heading (30) [-360, 360]   1 ratio (4) [1, 100]   2 jitter (0.1) [0, 0.5]
 */
enum vt_datagen_sampling {
    VT_DATAGEN_SAMPLING_UNIFORM = 0,
    VT_DATAGEN_SAMPLING_POISSON = 1,
    VT_DATAGEN_SAMPLING_CLUSTERED = 2,
    VT_DATAGEN_SAMPLING_SCANLINES = 3
};
#define VT_DATAGEN_SAMPLING_COUNT 4
#define VT_DATAGEN_MAX_SAMPLING_PARAMS 4

/*
 * A scattered sampling: plain data; fill it with vt_datagen_points_default().
 *
 * Degenerate configurations for robustness tests are applied after the
 * sampling, in this order, and override its guarantees (a Poisson-disk set
 * with duplicates has pairs at distance 0):
 *   collinear_fraction  about this fraction of the points, in runs of
 *                       run_length consecutive indices (whole runs, at most
 *                       count / run_length of them), is replaced by runs that
 *                       are exactly collinear: run_length points at a
 *                       power-of-two spacing near min(w, h) / (8 run_length)
 *                       along a horizontal, vertical or 45-degree line.  All
 *                       coordinates are integers times powers of two, so they
 *                       and every orientation determinant of a run are exact
 *                       (orient2d == 0 in exact arithmetic).  Fails with
 *                       VT_E_INVALID if the box is too narrow for its distance
 *                       from 0 (|xmin| / w above about 2^50).
 *   duplicate_fraction  round(fraction * count) points (never index 0) are
 *                       replaced by exact copies of the (x, y) of a point with
 *                       a smaller index.
 */
struct vt_datagen_points_params {
    enum vt_datagen_sampling kind;
    uint64_t seed;
    double xmin, ymin, xmax,
        ymax;                  /* the box, finite, xmin < xmax, ymin < ymax (default unit square) */
    double duplicate_fraction; /* [0, 0.9], default 0 */
    double collinear_fraction; /* [0, 1], default 0 */
    uint32_t run_length;       /* [3, 1e6], default 8 */
    double params[VT_DATAGEN_MAX_SAMPLING_PARAMS];
};

/* Name of a sampling ("uniform", "poisson", "clustered", "scanlines"), or NULL. */
const char *vt_datagen_sampling_name(enum vt_datagen_sampling kind);

/* Looks a sampling up by name (also "poisson-disk", "lidar").
 * @return VT_OK, VT_E_INVALID (NULL pointer) or VT_E_NOT_FOUND. */
int vt_datagen_sampling_from_name(const char *name, enum vt_datagen_sampling *kind);

/* Parameter count and descriptions of a sampling, as for fields.
 * @return (info) VT_OK, VT_E_INVALID or VT_E_NOT_FOUND. */
unsigned vt_datagen_sampling_param_count(enum vt_datagen_sampling kind);
int vt_datagen_sampling_param_info(enum vt_datagen_sampling kind, unsigned index,
                                   struct vt_datagen_param_info *info);

/*
 * Describes the sampling parameter called `name`: one of the kind's, or
 * "duplicates", "collinear", "run_length" (the members of the same names).
 * @return VT_OK, VT_E_INVALID (unknown kind, NULL pointer) or VT_E_NOT_FOUND.
 */
int vt_datagen_sampling_param_lookup(enum vt_datagen_sampling kind, const char *name,
                                     struct vt_datagen_param_info *info);

/*
 * Fills *params with `kind`, seed 0, the unit box, no degeneracies,
 * run_length 8 and the default of every sampling parameter.
 * @return VT_OK or VT_E_INVALID.  Thread-safe.
 */
int vt_datagen_points_default(enum vt_datagen_sampling kind,
                              struct vt_datagen_points_params *params);

/*
 * Sets the sampling parameter `name` (one of the kind's parameters, or
 * "duplicates", "collinear", "run_length").
 * @return VT_OK, VT_E_NOT_FOUND or VT_E_INVALID (as vt_datagen_field_set).
 */
int vt_datagen_points_set(struct vt_datagen_points_params *params, const char *name, double value);

/* Checks every member of *params against its bounds.  @return VT_OK or VT_E_INVALID. */
int vt_datagen_points_check(const struct vt_datagen_points_params *params);

/*
 * Generates `count` points in the box and their heights:
 * xyz[3i], xyz[3i+1] = x, y with xmin <= x <= xmax, ymin <= y <= ymax, and
 * xyz[3i+2] = vt_datagen_eval(field, (x-xmin)/(xmax-xmin), (y-ymin)/(ymax-ymin)).
 *   field  IN   borrowed; NULL gives z = 0.
 *   params IN   borrowed.
 *   count  IN   number of points, [0, SIZE_MAX/24].
 *   xyz    OUT  [3*count], caller-allocated, borrowed.  Unspecified on failure.
 * @return VT_OK; VT_E_INVALID (NULL params or xyz with count > 0, bad
 *         params or field, count too large, or a Poisson-disk min_dist too
 *         large for count); VT_E_NOMEM (scratch memory).  Thread-safe.
 */
int vt_datagen_points(const struct vt_datagen_field *field,
                      const struct vt_datagen_points_params *params, size_t count, double *xyz);

/* ------------------------------------------------------------------------ */
/* The embedded default input                                                */
/* ------------------------------------------------------------------------ */

#define VT_DATAGEN_DEFAULT_WIDTH 336u
#define VT_DATAGEN_DEFAULT_HEIGHT 459u

/*
 * The field behind the project's default input: the caldera model with
 * aspect 336/459, seed 1883 and otherwise default parameters.
 * @return VT_OK or VT_E_INVALID (NULL field).  Thread-safe.
 */
int vt_datagen_default_field(struct vt_datagen_field *field);

/*
 * The project's embedded default input, needing no file: the default field
 * on a 336 x 459 grid (the size of Garland's Crater Lake cut in
 * ../shared/data/crater), heights rounded to whole metres like the USGS
 * DEM (about 1600..2400 m), row 0 north.
 * vt_datagen_default_grid() writes it into a caller buffer;
 * vt_datagen_default_input() allocates one, to be released with
 * vt_datagen_free().
 *   out OUT  [336*459] floats (default_grid), or *out = new array (default_input).
 *   w, h OUT  336 and 459 (default_input; both required).
 * @return VT_OK, VT_E_INVALID (NULL pointer) or VT_E_NOMEM; on failure
 *         *out is NULL.  Thread-safe.
 */
int vt_datagen_default_grid(float *out);
int vt_datagen_default_input(float **out, uint32_t *w, uint32_t *h);

/* Frees memory allocated by vt_datagen_default_input().  Accepts NULL. */
void vt_datagen_free(void *p);

#ifdef __cplusplus
}
#endif
#endif /* VT_DATAGEN_H */
