/*
 * test_alloc3.c - the 3-D modules survive the failure of any one allocation: for
 * N = 0, 1, 2, ... the Nth allocation fails, the call reports VT_E_NOMEM (or succeeds
 * if it did not need that allocation), nothing leaks (ASan/LSan in CI), and whatever
 * was built still passes its self-check.  Through the coplanar start and its promotion,
 * batch and single insertion, neighbours, nearest sites, the self-check, Voronoi cells
 * and Sibson coordinates, with and without a realloc hook.  The loop ends when a whole
 * run needs no failing allocation.
 */
#include "voroterra/delaunay3.h"
#include "voroterra/sibson3.h"
#include "voroterra/voronoi3.h"
#include "test_util.h"

struct failing {
    long countdown;
    long live;
};

static void *f_alloc(void *o, size_t n)
{
    struct failing *f = o;
    if (f->countdown-- == 0)
        return NULL;
    f->live++;
    return malloc(n);
}

static void f_free(void *o, void *p)
{
    struct failing *f = o;
    if (p)
        f->live--;
    free(p);
}

static void *f_realloc(void *o, void *p, size_t n)
{
    struct failing *f = o;
    if (f->countdown-- == 0)
        return NULL;
    if (!p)
        f->live++;
    return realloc(p, n);
}

/* One scenario; returns 1 when it ran without any failure. */
static int scenario(struct vt_allocator *al, struct failing *f, int with_realloc)
{
    static int32_t xyz[3 * 400];
    vt_delaunay3 *dt = NULL;
    vt_voronoi3 *vor = NULL;
    vt_sibson3 *sb = NULL;
    double vals[400], v;
    size_t i, n = 0;
    uint64_t s = 3;
    int r, ok = 1;

    al->realloc = with_realloc ? f_realloc : NULL;
    /* a coplanar start (pending sites, then promotion), random points, duplicates */
    for (i = 0; i < 40; i++, n++)
        xyz[3 * n] = (int32_t)(i % 8) * 50, xyz[3 * n + 1] = (int32_t)(i / 8) * 50,
                xyz[3 * n + 2] = 100;
    for (i = 0; i < 320; i++, n++) {
        xyz[3 * n] = t_randint(&s, 500);
        xyz[3 * n + 1] = t_randint(&s, 500);
        xyz[3 * n + 2] = t_randint(&s, 500);
    }
    for (i = 0; i < 20; i++, n++)
        memcpy(xyz + 3 * n, xyz + 3 * (5 * i), 3 * sizeof *xyz);
    r = vt_delaunay3_create(0, al, &dt);
    if (r != VT_OK) {
        CHECK(r == VT_E_NOMEM && !dt, "create: %d", r);
        return 0;
    }
    /* one at a time through the coplanar start and its promotion */
    for (i = 0; i < 60 && ok; i++) {
        r = vt_delaunay3_insert(dt, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], VT_NO_SITE3, NULL);
        CHECK(r == VT_OK || r == VT_E_NOMEM || r == VT_E_DUPLICATE, "insert: %d", r);
        ok &= r != VT_E_NOMEM;
    }
    if (ok) {
        r = vt_delaunay3_insert_batch(dt, 250, xyz + 3 * 60, NULL, NULL);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "batch: %d", r);
        ok &= r == VT_OK;
    }
    for (i = 310; i < n && ok; i++) {
        uint32_t hint = (uint32_t)(i % vt_delaunay3_site_count(dt));
        r = vt_delaunay3_insert(dt, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], hint, NULL);
        CHECK(r == VT_OK || r == VT_E_NOMEM || r == VT_E_DUPLICATE, "insert: %d", r);
        ok &= r != VT_E_NOMEM;
    }
    r = vt_delaunay3_check(dt);
    CHECK(r == VT_OK || r == VT_E_NOMEM, "mesh broken after a failed allocation: %s",
          vt_delaunay3_errmsg(dt));
    ok &= r == VT_OK;
    if (ok && vt_delaunay3_is_3d(dt)) {
        uint32_t nb[256], site;
        size_t nn;
        r = vt_delaunay3_neighbors(dt, 7, nb, 256, &nn);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "neighbors: %d", r);
        ok &= r == VT_OK;
        if (ok) {
            r = vt_delaunay3_nearest(dt, 123.4, 234.5, 345.6, VT_NO_SITE3, &site);
            CHECK(r == VT_OK || r == VT_E_NOMEM, "nearest: %d", r);
            ok &= r == VT_OK;
        }
    }
    if (ok) {
        r = vt_voronoi3_create(dt, al, &vor);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "voronoi: %d", r);
        ok &= r == VT_OK;
        for (i = 0; ok && i < 30; i++) {
            struct vt_cell3 c;
            r = vt_voronoi3_cell(vor, (uint32_t)(i * 13 % vt_delaunay3_site_count(dt)),
                                 i % 2 ? VT_CELL3_HULL : VT_CELL3_UNCLIPPED, &c);
            CHECK(r == VT_OK || r == VT_E_NOMEM || r == VT_E_OUTSIDE, "cell: %d", r);
            ok &= r != VT_E_NOMEM;
        }
    }
    if (ok) {
        for (i = 0; i < vt_delaunay3_site_count(dt); i++)
            vals[i] = (double)i;
        r = vt_sibson3_create(dt, al, &sb);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "sibson create: %d", r);
        ok &= r == VT_OK;
        for (i = 0; ok && i < 20; i++) {
            r = vt_sibson3_value(sb, vals, 1, 100 + 13.3 * (double)i, 150 + 7.1 * (double)i,
                                 200 + 5.7 * (double)i, &v);
            CHECK(r == VT_OK || r == VT_E_NOMEM || r == VT_E_OUTSIDE, "sibson value: %d", r);
            ok &= r != VT_E_NOMEM;
        }
    }
    vt_sibson3_destroy(sb);
    vt_voronoi3_destroy(vor);
    vt_delaunay3_destroy(dt);
    CHECK(f->live == 0, "%ld blocks leaked", f->live);
    (void)f;
    return ok;
}

int main(void)
{
    int pass;
    for (pass = 0; pass < 2; pass++) {
        long k, done = 0;
        for (k = 0; k < 100000 && !done; k++) {
            struct failing f = { k, 0 };
            struct vt_allocator al = { f_alloc, f_free, &f, NULL };
            done = scenario(&al, &f, pass) && f.countdown >= 0;
        }
        CHECK(done, "pass %d never completed", pass);
        printf("allocation failures (%s realloc): %ld failure points survived\n",
               pass ? "with" : "without", k);
    }
    return t_report("test_alloc3");
}
