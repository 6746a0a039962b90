/*
 * test_rangecoder.c - the stream's entropy coder and checksum (CRC-32 against its check
 * values and a bit-by-bit reference); round trips of skewed bits, raw
 * bits and integers over their whole range; compression close to the entropy of a
 * known source; byte-identical output; truncation detected, never a crash.
 */
#include "common/crc32.h"
#include "stream/rangecoder.h"
#include "test_util.h"

/* CRC-32 against the standard check values and a bit-by-bit reference. */
static void test_crc32(void)
{
    static unsigned char buf[4096];
    uint64_t seed = 9;
    size_t i, n;
    CHECK(vt__crc32(0, "123456789", 9) == 0xCBF43926u, "crc32 check value %08lx",
          (unsigned long)vt__crc32(0, "123456789", 9));
    CHECK(vt__crc32(0, "", 0) == 0, "crc32 of nothing");
    CHECK(vt__crc32(0, "The quick brown fox jumps over the lazy dog", 43) == 0x414FA339u,
          "crc32 of the fox");
    for (i = 0; i < sizeof buf; i++)
        buf[i] = (unsigned char)t_rand(&seed);
    for (n = 0; n < sizeof buf; n += 1 + n / 3) {
        uint32_t ref = 0xFFFFFFFFu;
        size_t k;
        int b;
        for (k = 0; k < n; k++) {
            ref ^= buf[k];
            for (b = 0; b < 8; b++)
                ref = (ref >> 1) ^ ((ref & 1u) ? 0xEDB88320u : 0u);
        }
        ref = ~ref;
        CHECK(vt__crc32(0, buf, n) == ref, "crc32 of %zu bytes", n);
        /* continuing over two parts gives the same */
        CHECK(vt__crc32(vt__crc32(0, buf, n / 2), buf + n / 2, n - n / 2) == ref,
              "crc32 continued over %zu bytes", n);
    }
}

static double entropy(double p)
{
    return p <= 0 || p >= 1 ? 0 : -(p * log2(p) + (1 - p) * log2(1 - p));
}

static void test_bits(double p1, size_t n, uint64_t seed)
{
    struct vt_allocator al;
    struct vt__rc_enc e;
    struct vt__rc_dec d;
    vt__prob pe = VT__RC_PROB_INIT, pd = VT__RC_PROB_INIT;
    unsigned char *bits = malloc(n);
    size_t i, bad = 0;
    double rate;
    vt__allocator_init(&al, NULL);
    vt__rc_enc_init(&e, &al);
    for (i = 0; i < n; i++) {
        bits[i] = t_unif(&seed) < p1;
        vt__rc_put_bit(&e, &pe, bits[i]);
    }
    CHECK(vt__rc_enc_finish(&e) == VT_OK, "finish");
    vt__rc_dec_init(&d, e.buf, e.len);
    for (i = 0; i < n; i++)
        bad += vt__rc_get_bit(&d, &pd) != bits[i];
    CHECK(bad == 0, "p=%g: %zu of %zu bits differ", p1, bad, n);
    CHECK(!d.overrun, "p=%g: decoder overran", p1);
    rate = 8.0 * (double)e.len / (double)n;
    /* adaptive 12-bit estimates cost up to ~0.01 bit per decision near p = 0 or 1; the
     * flush and the warm-up cost ~100 bits once */
    CHECK(rate <= entropy(p1) * 1.03 + 0.01 + 120.0 / (double)n,
          "p=%g: %.4f bits per bit, entropy %.4f", p1, rate, entropy(p1));
    printf("bits p=%.3f: %.4f bits/bit (entropy %.4f)\n", p1, rate, entropy(p1));
    vt__free(&al, e.buf);
    free(bits);
}

static void test_ints(uint64_t seed)
{
    struct vt_allocator al;
    struct vt__rc_enc e, e2;
    struct vt__rc_dec d;
    struct vt__rc_uint_model mu, ms, mu2, ms2;
    static uint32_t u[20000];
    static int32_t s[20000];
    static uint32_t raw[20000];
    size_t i, n = 20000;
    vt__allocator_init(&al, NULL);
    for (i = 0; i < n; i++) {
        int bits = (int)(t_rand(&seed) % 33);
        u[i] =
            bits == 32 ? (uint32_t)t_rand(&seed) : (uint32_t)(t_rand(&seed) & ((1ull << bits) - 1));
        if (i % 97 == 0)
            u[i] = UINT32_MAX;
        if (i % 89 == 0)
            u[i] = 0;
        s[i] = (int32_t)(t_rand(&seed) % 2001) - 1000;
        if (i % 101 == 0)
            s[i] = i % 2 ? INT32_MIN : INT32_MAX;
        raw[i] = (uint32_t)t_rand(&seed) & 0x1FFFF;
    }
    for (int pass = 0; pass < 2; pass++) {
        struct vt__rc_enc *ep = pass ? &e2 : &e;
        vt__rc_uint_model_init(pass ? &mu2 : &mu);
        vt__rc_uint_model_init(pass ? &ms2 : &ms);
        vt__rc_enc_init(ep, &al);
        for (i = 0; i < n; i++) {
            vt__rc_put_uint(ep, pass ? &mu2 : &mu, u[i]);
            vt__rc_put_sint(ep, pass ? &ms2 : &ms, s[i]);
            vt__rc_put_raw(ep, raw[i], 17);
        }
        CHECK(vt__rc_enc_finish(ep) == VT_OK, "finish");
    }
    CHECK(e.len == e2.len && memcmp(e.buf, e2.buf, e.len) == 0, "output not deterministic");
    vt__rc_uint_model_init(&mu);
    vt__rc_uint_model_init(&ms);
    vt__rc_dec_init(&d, e.buf, e.len);
    for (i = 0; i < n; i++) {
        uint32_t gu = vt__rc_get_uint(&d, &mu);
        int32_t gs = vt__rc_get_sint(&d, &ms);
        uint32_t gr = vt__rc_get_raw(&d, 17);
        CHECK(gu == u[i] && gs == s[i] && gr == raw[i], "integer %zu: %lu %ld %lu vs %lu %ld %lu",
              i, (unsigned long)gu, (long)gs, (unsigned long)gr, (unsigned long)u[i], (long)s[i],
              (unsigned long)raw[i]);
        if (gu != u[i] || gs != s[i] || gr != raw[i])
            break;
    }
    CHECK(!d.overrun, "overrun on valid input");
    /* every truncation: decoding runs to the end without crashing and notices */
    for (i = 0; i + 1 < e.len && i < 3000; i += 1 + i / 50) {
        size_t k, noticed = 0;
        vt__rc_uint_model_init(&mu);
        vt__rc_uint_model_init(&ms);
        vt__rc_dec_init(&d, e.buf, i);
        for (k = 0; k < n; k++) {
            vt__rc_get_uint(&d, &mu);
            vt__rc_get_sint(&d, &ms);
            vt__rc_get_raw(&d, 17);
            if (d.overrun)
                noticed = 1;
        }
        CHECK(noticed, "truncation to %zu bytes not noticed", i);
    }
    vt__free(&al, e.buf);
    vt__free(&al, e2.buf);
}

int main(void)
{
    test_crc32();
    test_bits(0.5, 200000, 1);
    test_bits(0.1, 200000, 2);
    test_bits(0.01, 200000, 3);
    test_bits(0.999, 200000, 4);
    test_bits(0.0, 1000, 5);
    test_ints(6);
    return t_report("test_rangecoder");
}
