/*
 * datagen_field.c - the generator table, parameter handling, evaluation of
 * fields on points and grids, and the embedded default input.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "datagen_internal.h"
#include "datagen_math.h"

#define BIG 1e9

struct kind_desc {
    const char *name;
    unsigned nparams;
    struct vt_datagen_param_info param[VT_DATAGEN_MAX_PARAMS];
};

/* One row per enum value, in enum order; vt_datagen.h documents the same
 * table (keep them in step). */
static const struct kind_desc KINDS[VT_DATAGEN_KIND_COUNT] = {
    { "plane",
      3,
      { { "z0", "height at u = v = 0", 0, -BIG, BIG, false },
        { "slope_u", "height change from west to east edge", 1, -BIG, BIG, false },
        { "slope_v", "height change from south to north edge", 0.5, -BIG, BIG, false } } },
    { "step",
      4,
      { { "angle", "direction of the uphill normal, degrees (0 = east side high)", 0, -360, 360,
          false },
        { "offset", "signed distance of the cliff line from the centre", 0, -1, 1, false },
        { "low", "height on the low side", 0, -BIG, BIG, false },
        { "high", "height on the high side (and on the line)", 1, -BIG, BIG, false } } },
    { "franke",
      2,
      { { "amplitude", "multiplier of Franke's function", 1, -BIG, BIG, false },
        { "base", "added height", 0, -BIG, BIG, false } } },
    { "fbm",
      6,
      { { "octaves", "number of noise octaves", 6, 1, 16, true },
        { "lacunarity", "frequency ratio of successive octaves", 2, 1.25, 4, false },
        { "gain", "amplitude ratio of successive octaves", 0.5, 0, 1, false },
        { "frequency", "cycles of the first octave across the square", 4, 0.0625, 1024, false },
        { "amplitude", "multiplier of the normalised sum (about [-1, 1])", 1, -BIG, BIG, false },
        { "base", "added height", 0, -BIG, BIG, false } } },
    { "ridged",
      8,
      { { "octaves", "number of noise octaves", 6, 1, 16, true },
        { "lacunarity", "frequency ratio of successive octaves", 2, 1.25, 4, false },
        { "h", "spectral exponent: octave i weighs lacunarity^(-h i)", 1, 0, 2, false },
        { "offset", "ridge sharpness: signal = (offset - |noise|)^2", 1, 0, 2, false },
        { "gain", "damping of an octave by the previous signal", 2, 0, 8, false },
        { "frequency", "cycles of the first octave across the square", 3, 0.0625, 1024, false },
        { "amplitude", "multiplier of the normalised sum (about [0, offset^2])", 1, -BIG, BIG,
          false },
        { "base", "added height", 0, -BIG, BIG, false } } },
    { "diamond-square",
      4,
      { { "levels", "lattice of (2^levels + 1)^2 nodes", 9, 1, 16, true },
        { "roughness", "displacement range shrinks by 2^-roughness per level", 0.8, 0, 2, false },
        { "amplitude", "multiplier of the lattice values", 1, -BIG, BIG, false },
        { "base", "added height", 0, -BIG, BIG, false } } },
    { "caldera",
      8,
      { { "rim_radius", "rim crest radius, in units of the shorter side", 0.36, 0.05, 0.5, false },
        { "rim_height", "mean rim crest height (m)", 2300, -1e5, 1e5, false },
        { "lake_level", "height of the flat lake surface (m)", 1883, -1e5, 1e5, false },
        { "base_height", "height the outer flanks fall towards (m)", 1520, -1e5, 1e5, false },
        { "cone_height", "height of the cinder cone's summit rim (m)", 2113, -1e5, 1e5, false },
        { "cone_radius", "radius of the cone at lake level, shorter-side units (0 = none)", 0.06, 0,
          0.25, false },
        { "roughness", "amplitude of the fBm roughness (m)", 30, 0, 1e4, false },
        { "aspect", "width/height of the area the square maps to", 1, 0.1, 10, false } } },
};

const char *vt_datagen_kind_name(enum vt_datagen_kind kind)
{
    if ((unsigned)kind >= VT_DATAGEN_KIND_COUNT)
        return NULL;
    return KINDS[kind].name;
}

int vt_datagen_kind_from_name(const char *name, enum vt_datagen_kind *kind)
{
    unsigned k;
    if (name == NULL || kind == NULL)
        return VT_E_INVALID;
    for (k = 0; k < VT_DATAGEN_KIND_COUNT; k++)
        if (strcmp(name, KINDS[k].name) == 0) {
            *kind = (enum vt_datagen_kind)k;
            return VT_OK;
        }
    if (strcmp(name, "ds") == 0) {
        *kind = VT_DATAGEN_DIAMOND_SQUARE;
        return VT_OK;
    }
    return VT_E_NOT_FOUND;
}

unsigned vt_datagen_param_count(enum vt_datagen_kind kind)
{
    if ((unsigned)kind >= VT_DATAGEN_KIND_COUNT)
        return 0;
    return KINDS[kind].nparams;
}

int vt_datagen_param_info(enum vt_datagen_kind kind, unsigned index,
                          struct vt_datagen_param_info *info)
{
    if ((unsigned)kind >= VT_DATAGEN_KIND_COUNT || info == NULL)
        return VT_E_INVALID;
    if (index >= KINDS[kind].nparams)
        return VT_E_NOT_FOUND;
    *info = KINDS[kind].param[index];
    return VT_OK;
}

int vt_datagen_param_lookup(enum vt_datagen_kind kind, const char *name,
                            struct vt_datagen_param_info *info)
{
    unsigned k;
    if ((unsigned)kind >= VT_DATAGEN_KIND_COUNT || name == NULL || info == NULL)
        return VT_E_INVALID;
    for (k = 0; k < KINDS[kind].nparams; k++)
        if (strcmp(name, KINDS[kind].param[k].name) == 0) {
            *info = KINDS[kind].param[k];
            return VT_OK;
        }
    return VT_E_NOT_FOUND;
}

int vt_datagen_field_default(enum vt_datagen_kind kind, struct vt_datagen_field *field)
{
    unsigned k;
    if ((unsigned)kind >= VT_DATAGEN_KIND_COUNT || field == NULL)
        return VT_E_INVALID;
    memset(field, 0, sizeof *field);
    field->kind = kind;
    field->seed = 0;
    for (k = 0; k < VT_DATAGEN_MAX_PARAMS; k++)
        field->params[k] = k < KINDS[kind].nparams ? KINDS[kind].param[k].def : 0.0;
    return VT_OK;
}

bool vt__dg_value_ok(const struct vt_datagen_param_info *pi, double value)
{
    if (!(value >= pi->min && value <= pi->max)) /* also rejects NaN */
        return false;
    if (pi->integer && floor(value) != value)
        return false;
    return true;
}

int vt_datagen_field_set(struct vt_datagen_field *field, const char *name, double value)
{
    unsigned k;
    const struct kind_desc *kd;
    if (field == NULL || name == NULL || (unsigned)field->kind >= VT_DATAGEN_KIND_COUNT)
        return VT_E_INVALID;
    kd = &KINDS[field->kind];
    for (k = 0; k < kd->nparams; k++)
        if (strcmp(name, kd->param[k].name) == 0) {
            if (!vt__dg_value_ok(&kd->param[k], value))
                return VT_E_INVALID;
            field->params[k] = value;
            return VT_OK;
        }
    return VT_E_NOT_FOUND;
}

int vt_datagen_field_check(const struct vt_datagen_field *field)
{
    unsigned k;
    const struct kind_desc *kd;
    if (field == NULL || (unsigned)field->kind >= VT_DATAGEN_KIND_COUNT)
        return VT_E_INVALID;
    kd = &KINDS[field->kind];
    for (k = 0; k < kd->nparams; k++)
        if (!vt__dg_value_ok(&kd->param[k], field->params[k]))
            return VT_E_INVALID;
    return VT_OK;
}

/*
 * Franke, "A critical comparison of some methods for interpolation of
 * scattered data", NPS-53-79-003, Naval Postgraduate School, 1979:
 *   F = 3/4 exp(-((9x-2)^2 + (9y-2)^2)/4) + 3/4 exp(-(9x+1)^2/49 - (9y+1)/10)
 *     + 1/2 exp(-((9x-7)^2 + (9y-3)^2)/4) - 1/5 exp(-(9x-4)^2 - (9y-7)^2).
 */
static double franke(double x, double y)
{
    double a = 9.0 * x, b = 9.0 * y;
    double t1 = 0.75 * vt__dg_exp(-((a - 2.0) * (a - 2.0) + (b - 2.0) * (b - 2.0)) / 4.0);
    double t2 = 0.75 * vt__dg_exp(-((a + 1.0) * (a + 1.0)) / 49.0 - (b + 1.0) / 10.0);
    double t3 = 0.5 * vt__dg_exp(-((a - 7.0) * (a - 7.0) + (b - 3.0) * (b - 3.0)) / 4.0);
    double t4 = 0.2 * vt__dg_exp(-(a - 4.0) * (a - 4.0) - (b - 7.0) * (b - 7.0));
    return ((t1 + t2) + t3) - t4;
}

/* Noise coordinates: frequency cycles across the square, shifted by a
 * seed-dependent offset in [0, 64) so that the lattice origin (where every
 * octave's noise is 0) is not at a corner of the square. */
static void noise_coords(uint64_t seed, double freq, double u, double v, double *x, double *y)
{
    struct vt__dg_rng rng;
    vt__dg_rng_init(&rng, seed, VT__DG_TAG_NOISE);
    *x = u * freq + 64.0 * vt__dg_rng_unit(&rng);
    *y = v * freq + 64.0 * vt__dg_rng_unit(&rng);
}

double vt__dg_eval_checked(const struct vt_datagen_field *f, double u, double v)
{
    const double *p = f->params;
    double x, y, s, c;
    switch (f->kind) {
    case VT_DATAGEN_PLANE: return (p[0] + p[1] * u) + p[2] * v;
    case VT_DATAGEN_STEP:
        vt__dg_sincos_deg(p[0], &s, &c);
        return (u - 0.5) * c + (v - 0.5) * s >= p[1] ? p[3] : p[2];
    case VT_DATAGEN_FRANKE: return p[1] + p[0] * franke(u, v);
    case VT_DATAGEN_FBM:
        noise_coords(f->seed, p[3], u, v, &x, &y);
        return p[5] + p[4] * vt__dg_fbm(f->seed, x, y, (int)p[0], p[1], p[2]);
    case VT_DATAGEN_RIDGED:
        noise_coords(f->seed, p[5], u, v, &x, &y);
        return p[7] + p[6] * vt__dg_ridged(f->seed, x, y, (int)p[0], p[1], p[2], p[3], p[4]);
    case VT_DATAGEN_DIAMOND_SQUARE: return vt__dg_ds_eval(f, u, v);
    case VT_DATAGEN_CALDERA: return vt__dg_caldera(f, u, v);
    }
    return NAN;
}

double vt_datagen_eval(const struct vt_datagen_field *field, double u, double v)
{
    if (vt_datagen_field_check(field) != VT_OK)
        return NAN;
    if (!(u >= -1.0 && u <= 2.0 && v >= -1.0 && v <= 2.0))
        return NAN;
    return vt__dg_eval_checked(field, u, v);
}

/* ---- batches ---- */

/* Largest lattice worth building: 2049^2 doubles = 32 MiB. */
#define DS_LATTICE_MAX_LEVELS 11

int vt__dg_evaluator_init(struct vt__dg_evaluator *ev, const struct vt_datagen_field *f,
                          size_t expected_evals)
{
    ev->field = f;
    ev->lattice.node = NULL;
    ev->lattice.side = 0;
    if (f->kind == VT_DATAGEN_DIAMOND_SQUARE && f->params[0] <= DS_LATTICE_MAX_LEVELS) {
        /* Pointwise evaluation costs some hundreds of node computations per
         * point, the lattice one per node: build it when it has fewer than
         * about 64 nodes per expected evaluation. */
        size_t n1 = ((size_t)1 << (unsigned)f->params[0]) + 1;
        if (n1 * n1 / 64 <= expected_evals)
            return vt__dg_ds_lattice_build(f, &ev->lattice);
    }
    return VT_OK;
}

double vt__dg_evaluator_eval(const struct vt__dg_evaluator *ev, double u, double v)
{
    if (ev->lattice.node != NULL)
        return vt__dg_ds_lattice_eval(ev->field, &ev->lattice, u, v);
    return vt__dg_eval_checked(ev->field, u, v);
}

void vt__dg_evaluator_fini(struct vt__dg_evaluator *ev)
{
    if (ev->lattice.node != NULL)
        vt__dg_ds_lattice_free(&ev->lattice);
}

int vt_datagen_grid(const struct vt_datagen_field *field, uint32_t w, uint32_t h, float *out)
{
    struct vt__dg_evaluator ev;
    uint32_t r, c;
    int rc;
    if (field == NULL || out == NULL || w == 0 || h == 0 || w > SIZE_MAX / h)
        return VT_E_INVALID;
    rc = vt_datagen_field_check(field);
    if (rc != VT_OK)
        return rc;
    rc = vt__dg_evaluator_init(&ev, field, (size_t)w * h);
    if (rc != VT_OK)
        return rc;
    for (r = 0; r < h; r++) {
        double v = h == 1 ? 0.5 : (double)(h - 1 - r) / (double)(h - 1);
        float *row = out + (size_t)r * w;
        for (c = 0; c < w; c++) {
            double u = w == 1 ? 0.5 : (double)c / (double)(w - 1);
            row[c] = (float)vt__dg_evaluator_eval(&ev, u, v);
        }
    }
    vt__dg_evaluator_fini(&ev);
    return VT_OK;
}

/* ---- the default input ---- */

int vt_datagen_default_field(struct vt_datagen_field *field)
{
    int rc = vt_datagen_field_default(VT_DATAGEN_CALDERA, field);
    if (rc != VT_OK)
        return rc;
    field->seed = 1883;
    field->params[7] = (double)VT_DATAGEN_DEFAULT_WIDTH / (double)VT_DATAGEN_DEFAULT_HEIGHT;
    return VT_OK;
}

int vt_datagen_default_grid(float *out)
{
    struct vt_datagen_field f;
    size_t k, n = (size_t)VT_DATAGEN_DEFAULT_WIDTH * VT_DATAGEN_DEFAULT_HEIGHT;
    int rc;
    if (out == NULL)
        return VT_E_INVALID;
    rc = vt_datagen_default_field(&f);
    if (rc == VT_OK)
        rc = vt_datagen_grid(&f, VT_DATAGEN_DEFAULT_WIDTH, VT_DATAGEN_DEFAULT_HEIGHT, out);
    if (rc != VT_OK)
        return rc;
    /* Whole metres, like the uint16 USGS DEM the real cut comes from. */
    for (k = 0; k < n; k++)
        out[k] = (float)floor((double)out[k] + 0.5);
    return VT_OK;
}

int vt_datagen_default_input(float **out, uint32_t *w, uint32_t *h)
{
    float *grid;
    int rc;
    if (out == NULL)
        return VT_E_INVALID;
    *out = NULL;
    if (w == NULL || h == NULL)
        return VT_E_INVALID;
    grid = malloc((size_t)VT_DATAGEN_DEFAULT_WIDTH * VT_DATAGEN_DEFAULT_HEIGHT * sizeof *grid);
    if (grid == NULL)
        return VT_E_NOMEM;
    rc = vt_datagen_default_grid(grid);
    if (rc != VT_OK) {
        free(grid);
        return rc;
    }
    *out = grid;
    *w = VT_DATAGEN_DEFAULT_WIDTH;
    *h = VT_DATAGEN_DEFAULT_HEIGHT;
    return VT_OK;
}

void vt_datagen_free(void *p)
{
    free(p);
}
