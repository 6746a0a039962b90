/*
 * test_alloc.c - every module survives the failure of any one allocation: for
 * N = 0, 1, 2, ... the Nth allocation fails, the call reports VT_E_NOMEM (or
 * succeeds if it did not need that allocation), nothing leaks (ASan/LSan in CI), and
 * whatever was built is still valid.  The loop ends when a whole run needs no
 * failing allocation.
 */
#include "voroterra/decoder.h"
#include "voroterra/delaunay.h"
#include "voroterra/hierarchy.h"
#include "voroterra/sibson.h"
#include "voroterra/stream.h"
#include "voroterra/voronoi.h"
#include "test_util.h"

#include <stdatomic.h>

/* Atomic: the hierarchy's pool threads allocate through the same allocator. */
struct failing {
    _Atomic long countdown;
    _Atomic long live;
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

/* One scenario through every module; returns 1 when it ran without any failure. */
static int scenario(struct vt_allocator *al, struct failing *f, int with_realloc)
{
    static int32_t xy[2 * 600];
    static float z[40 * 30];
    vt_delaunay *dt = NULL;
    vt_voronoi *vor = NULL;
    vt_sibson *sb = NULL;
    vt_samples *S = NULL;
    vt_hierarchy *h = NULL;
    struct vt_hierarchy_params prm;
    double vals[700], v;
    size_t i, nv;
    int r, ok = 1;

    al->realloc = with_realloc ? f_realloc : NULL;
    gen_uniform(xy, 600, 1000, 17);
    for (i = 0; i < 40 * 30; i++)
        z[i] = (float)((i % 40) * (i / 40) % 97);
    r = vt_delaunay_create(0, al, &dt);
    if (r != VT_OK) {
        CHECK(r == VT_E_NOMEM && !dt, "delaunay create: %d", r);
        return 0;
    }
    r = vt_delaunay_insert_batch(dt, 300, xy, NULL, NULL);
    CHECK(r == VT_OK || r == VT_E_NOMEM, "batch: %d", r);
    ok &= r == VT_OK;
    for (i = 300; i < 600 && ok; i++) {
        r = vt_delaunay_insert(dt, xy[2 * i], xy[2 * i + 1], VT_NO_SITE, NULL);
        CHECK(r == VT_OK || r == VT_E_NOMEM || r == VT_E_DUPLICATE, "insert: %d", r);
        ok &= r != VT_E_NOMEM;
    }
    CHECK(vt_delaunay_check(dt) == VT_OK, "mesh broken after a failed allocation: %s",
          vt_delaunay_errmsg(dt));
    if (ok) {
        r = vt_voronoi_create(dt, al, &vor);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "voronoi: %d", r);
        ok &= r == VT_OK;
        if (ok) {
            double xyv[64];
            r = vt_voronoi_cell(vor, 5, xyv, 32, &nv, &v);
            CHECK(r == VT_OK || r == VT_E_NOMEM, "cell: %d", r);
            ok &= r == VT_OK;
        }
    }
    if (ok) {
        for (i = 0; i < vt_delaunay_site_count(dt); i++)
            vals[i] = (double)i;
        r = vt_sibson_create(dt, al, &sb);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "sibson create: %d", r);
        ok &= r == VT_OK;
        for (i = 0; ok && i < 50; i++) {
            r = vt_sibson_value(sb, vals, 1, 100 + 15.3 * i, 400 + 3.1 * i, &v);
            CHECK(r == VT_OK || r == VT_E_NOMEM || r == VT_E_OUTSIDE, "sibson value: %d", r);
            ok &= r != VT_E_NOMEM;
        }
    }
    if (ok) {
        double pts[2 * 200];
        for (i = 0; i < 200; i++)
            pts[2 * i] = 200 + 3 * (double)i, pts[2 * i + 1] = 300 + 2 * (double)i;
        r = vt_samples_create(dt, 200, pts, NULL, al, &S);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "samples: %d", r);
        ok &= r == VT_OK;
        if (ok) {
            uint32_t id;
            const uint32_t *ch, *mv, *pv;
            size_t nch, nmv;
            if (vt_delaunay_insert(dt, 455, 612, VT_NO_SITE, &id) == VT_OK) {
                r = vt_samples_update(S, dt, id, &ch, &nch, &mv, &pv, &nmv);
                CHECK(r == VT_OK || r == VT_E_NOMEM, "samples update: %d", r);
                ok &= r == VT_OK;
            } else {
                ok = 0;
            }
        }
    }
    if (ok) {
        vt_hierarchy_params_default(&prm);
        prm.max_tiles = 60;
        prm.threads = 2;
        prm.quant_step = 0.5;
        r = vt_hierarchy_create_grid(z, 40, 30, &prm, al, &h);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "hierarchy create: %d", r);
        ok &= r == VT_OK;
        if (ok) {
            r = vt_hierarchy_run(h, NULL, NULL);
            CHECK(r == VT_OK || r == VT_E_NOMEM, "hierarchy run: %d", r);
            ok &= r == VT_OK;
        }
    }
    if (ok) {
        /* the stream, encoded and decoded (in pieces) with the failing allocator */
        struct vt_stream_geometry geo = { 0, 0, 1, 1, -100, "alloc", NULL };
        uint8_t *buf = NULL;
        size_t len = 0, at;
        vt_decoder *d = NULL;
        r = vt_stream_encode(h, &geo, al, &buf, &len, NULL);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "stream encode: %d", r);
        ok &= r == VT_OK;
        if (ok) {
            r = vt_decoder_create(al, &d);
            for (at = 0; r == VT_OK && at < len; at += 37)
                r = vt_decoder_feed(d, buf + at, len - at < 37 ? len - at : 37);
            if (r == VT_OK)
                r = vt_decoder_finish(d);
            if (r == VT_OK) {
                static double out[40 * 30];
                r = vt_decoder_eval_samples(d, out);
            }
            CHECK(r == VT_OK || r == VT_E_NOMEM, "decode: %d (%s)", r, vt_decoder_errmsg(d));
            ok &= r == VT_OK;
            vt_decoder_destroy(d);
        }
        al->free(al->opaque, buf);
    }
    vt_hierarchy_destroy(h);
    vt_samples_destroy(S);
    vt_sibson_destroy(sb);
    vt_voronoi_destroy(vor);
    vt_delaunay_destroy(dt);
    CHECK(f->live == 0, "%ld blocks leaked", f->live);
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
            /* done when a whole run needed no failing allocation (a run that absorbed
             * its failure, e.g. a thread pool falling back to one thread, goes on) */
            done = scenario(&al, &f, pass) && f.countdown >= 0;
        }
        CHECK(done, "pass %d never completed", pass);
        printf("allocation failures (%s realloc): %ld failure points survived\n",
               pass ? "with" : "without", k);
    }
    return t_report("test_alloc");
}
