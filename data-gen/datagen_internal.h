/*
 * datagen_internal.h - pieces shared by the data-gen sources (not public).
 *
 * Randomness: SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom
 * number generators", OOPSLA 2014), the generator zstd's datagen and Java's
 * SplittableRandom use.  Its state is one uint64_t and its output a fixed
 * sequence of integer operations, so it is identical everywhere.  Independent
 * streams are derived from a seed by hashing (seed, tag) with its finaliser.
 */
#ifndef VT_DATAGEN_INTERNAL_H
#define VT_DATAGEN_INTERNAL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "vt_datagen.h"

/* Defensive checks that should never fire (STYLE.md rule 7): they assert in
 * debug builds and are plain tests in release builds. */
#if defined(NDEBUG)
#define VT__DG_ALWAYS(x) (x)
#define VT__DG_NEVER(x) (x)
#else
#include <assert.h>
#define VT__DG_ALWAYS(x) ((x) ? 1 : (assert(0), 0))
#define VT__DG_NEVER(x) ((x) ? (assert(0), 1) : 0)
#endif

/* Stream tags, so that two uses of one seed never share a sequence. */
enum {
    VT__DG_TAG_NOISE = 1,
    VT__DG_TAG_CALDERA = 2,
    VT__DG_TAG_DS = 3,
    VT__DG_TAG_HOLES = 4,
    VT__DG_TAG_POINTS = 5,
    VT__DG_TAG_COLLINEAR = 6,
    VT__DG_TAG_DUPLICATES = 7,
    VT__DG_TAG_SELECT = 8
};

/* The SplitMix64 finaliser (Stafford's "Mix13"): a bijection on 64 bits. */
static inline uint64_t vt__dg_mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

/* Hash of a seed and two signed lattice coordinates. */
static inline uint64_t vt__dg_hash2(uint64_t seed, int64_t i, int64_t j)
{
    uint64_t h = vt__dg_mix64(seed + (uint64_t)i * UINT64_C(0x9E3779B97F4A7C15));
    return vt__dg_mix64(h ^ ((uint64_t)j * UINT64_C(0xC2B2AE3D27D4EB4F)));
}

/* Top 53 bits of a hash as a double in [0, 1): exact conversion. */
static inline double vt__dg_unit(uint64_t h)
{
    return (double)(h >> 11) * 0x1p-53;
}

struct vt__dg_rng {
    uint64_t state;
};

static inline void vt__dg_rng_init(struct vt__dg_rng *r, uint64_t seed, uint64_t tag)
{
    r->state = vt__dg_mix64(seed ^ vt__dg_mix64(tag * UINT64_C(0x9E3779B97F4A7C15)));
}

static inline uint64_t vt__dg_rng_next(struct vt__dg_rng *r)
{
    r->state += UINT64_C(0x9E3779B97F4A7C15);
    return vt__dg_mix64(r->state);
}

/* Uniform double in [0, 1). */
static inline double vt__dg_rng_unit(struct vt__dg_rng *r)
{
    return vt__dg_unit(vt__dg_rng_next(r));
}

/* Uniform integer in [0, n), n >= 1, without modulo bias (rejection). */
static inline uint64_t vt__dg_rng_below(struct vt__dg_rng *r, uint64_t n)
{
    uint64_t threshold = (0 - n) % n; /* 2^64 mod n */
    for (;;) {
        uint64_t x = vt__dg_rng_next(r);
        if (x >= threshold)
            return x % n;
    }
}

/* ---- noise (datagen_noise.c) ---- */

/* 2-D gradient noise, about [-1, 1]; |x|, |y| < 2^52. */
double vt__dg_noise2(uint64_t seed, double x, double y);

/* fBm of vt__dg_noise2, normalised by the sum of the octave weights. */
double vt__dg_fbm(uint64_t seed, double x, double y, int octaves, double lacunarity, double gain);

/* Ridged multifractal, normalised by the sum of the octave weights. */
double vt__dg_ridged(uint64_t seed, double x, double y, int octaves, double lacunarity, double h,
                     double offset, double gain);

/* ---- diamond-square (datagen_ds.c) ---- */

/* Pointwise diamond-square, params as in vt_datagen.h; no allocation. */
double vt__dg_ds_eval(const struct vt_datagen_field *f, double u, double v);

/* A whole (2^levels+1)^2 lattice, for batches of evaluations. */
struct vt__dg_ds_lattice {
    double *node;  /* [(side+1)^2], row j = v index */
    uint32_t side; /* 2^levels */
};
int vt__dg_ds_lattice_build(const struct vt_datagen_field *f, struct vt__dg_ds_lattice *lat);
double vt__dg_ds_lattice_eval(const struct vt_datagen_field *f, const struct vt__dg_ds_lattice *lat,
                              double u, double v);
void vt__dg_ds_lattice_free(struct vt__dg_ds_lattice *lat);

/* ---- fields (datagen_field.c) ---- */

/* Whether value lies in the inclusive bounds of *pi (and is integral if
 * required); NaN never does. */
bool vt__dg_value_ok(const struct vt_datagen_param_info *pi, double value);

/* Evaluation of a field already checked by vt_datagen_field_check(). */
double vt__dg_eval_checked(const struct vt_datagen_field *f, double u, double v);

/* Caldera model (datagen_caldera.c), field already checked. */
double vt__dg_caldera(const struct vt_datagen_field *f, double u, double v);

/*
 * Batch evaluator: a checked field plus whatever cache makes many
 * evaluations cheap (the diamond-square lattice).  Results are bit-identical
 * to vt__dg_eval_checked().
 */
struct vt__dg_evaluator {
    const struct vt_datagen_field *field;
    struct vt__dg_ds_lattice lattice; /* node == NULL: evaluate pointwise */
};
int vt__dg_evaluator_init(struct vt__dg_evaluator *ev, const struct vt_datagen_field *f,
                          size_t expected_evals);
double vt__dg_evaluator_eval(const struct vt__dg_evaluator *ev, double u, double v);
void vt__dg_evaluator_fini(struct vt__dg_evaluator *ev);

#endif /* VT_DATAGEN_INTERNAL_H */
