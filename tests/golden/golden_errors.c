/*
 * golden_errors.c - the decoder against the conformance streams of tests/golden-errors/
 * (made by tests/golden-errors/make.py):  golden_errors DIR
 *
 * DIR/EXPECTED lists, per stream, the status vt_decoder_finish must return, the
 * number of levels that must be complete, and optionally a piece of text the error
 * message must contain (where the problem is: a chunk, a byte offset).  Each stream is
 * decoded three ways - in one piece, one byte at a time, and in pieces of 7 bytes -
 * and every way must give the same, expected, outcome; the message must be "ok" on
 * success and a non-empty description otherwise.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "voroterra/decoder.h"

static const struct {
    const char *name;
    int status;
} statuses[] = {
    { "VT_OK", VT_OK },
    { "VT_E_NOMEM", VT_E_NOMEM },
    { "VT_E_CORRUPT", VT_E_CORRUPT },
    { "VT_E_UNSUPPORTED", VT_E_UNSUPPORTED },
    { "VT_E_TRUNCATED", VT_E_TRUNCATED },
};

static int status_of(const char *s, int *out)
{
    size_t i;
    for (i = 0; i < sizeof statuses / sizeof *statuses; i++)
        if (!strcmp(s, statuses[i].name)) {
            *out = statuses[i].status;
            return 0;
        }
    return -1;
}

static const char *name_of(int st)
{
    size_t i;
    for (i = 0; i < sizeof statuses / sizeof *statuses; i++)
        if (statuses[i].status == st)
            return statuses[i].name;
    return "(another status)";
}

static uint8_t *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    uint8_t *p = NULL;
    size_t cap = 0, n = 0, got;
    if (!f)
        return NULL;
    do {
        if (n == cap) {
            uint8_t *q = realloc(p, cap = cap ? 2 * cap : 4096);
            if (!q) {
                free(p);
                fclose(f);
                return NULL;
            }
            p = q;
        }
        got = fread(p + n, 1, cap - n, f);
        n += got;
    } while (got > 0);
    fclose(f);
    *len = n;
    return p;
}

/* Decode data in pieces of `piece` bytes (0 = one piece); 0 if all is as expected. */
static int check(const char *name, const uint8_t *data, size_t len, size_t piece, int want,
                 size_t want_levels, const char *text)
{
    vt_decoder *d;
    const char *msg;
    size_t pos = 0, levels;
    int st = VT_OK, fin, bad = 0;
    char how[48];
    if (piece)
        snprintf(how, sizeof how, "%zu-byte pieces", piece);
    else
        snprintf(how, sizeof how, "one piece");
    if (vt_decoder_create(NULL, &d) != VT_OK) {
        fprintf(stderr, "golden_errors: cannot create a decoder\n");
        return 1;
    }
    while (pos < len && st == VT_OK) {
        size_t m = piece && piece < len - pos ? piece : len - pos;
        st = vt_decoder_feed(d, data + pos, m);
        pos += m;
    }
    fin = vt_decoder_finish(d);
    levels = vt_decoder_levels_done(d);
    msg = vt_decoder_errmsg(d);
    if (st != VT_OK && fin != st) {
        fprintf(stderr, "FAIL %s (%s): feed said %s, finish %s\n", name, how, name_of(st),
                name_of(fin));
        bad = 1;
    }
    if (fin != want) {
        fprintf(stderr, "FAIL %s (%s): status %s (%d), expected %s; message: %s\n", name, how,
                name_of(fin), fin, name_of(want), msg);
        bad = 1;
    }
    if (levels != want_levels) {
        fprintf(stderr, "FAIL %s (%s): %zu levels complete, expected %zu\n", name, how, levels,
                want_levels);
        bad = 1;
    }
    if (want == VT_OK && fin == VT_OK && strcmp(msg, "ok")) {
        fprintf(stderr, "FAIL %s (%s): success with the message '%s'\n", name, how, msg);
        bad = 1;
    }
    if (fin != VT_OK && (!msg[0] || !strcmp(msg, "ok"))) {
        fprintf(stderr, "FAIL %s (%s): failure %s without a message\n", name, how, name_of(fin));
        bad = 1;
    }
    if (text[0] && fin != VT_OK && !strstr(msg, text)) {
        fprintf(stderr, "FAIL %s (%s): the message '%s' does not say '%s'\n", name, how, msg, text);
        bad = 1;
    }
    if (!bad && piece == 0)
        printf("ok   %-26s %-16s %zu levels  %s\n", name, name_of(fin), levels, msg);
    vt_decoder_destroy(d);
    return bad;
}

int main(int argc, char **argv)
{
    char path[4096], line[1024];
    FILE *f;
    int fails = 0, cases = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: golden_errors DIR (tests/golden-errors)\n");
        return 2;
    }
    snprintf(path, sizeof path, "%s/EXPECTED", argv[1]);
    if (!(f = fopen(path, "r"))) {
        fprintf(stderr, "golden_errors: cannot open %s\n", path);
        return 2;
    }
    while (fgets(line, sizeof line, f)) {
        char name[256], sname[64], *text;
        unsigned long levels;
        int want, off = 0;
        uint8_t *data;
        size_t len = 0, n;
        static const size_t pieces[] = { 0, 1, 7 };
        line[strcspn(line, "\r\n")] = 0;
        if (line[0] == '#' || line[0] == 0)
            continue;
        if (sscanf(line, "%255s %63s %lu %n", name, sname, &levels, &off) < 3 ||
            status_of(sname, &want)) {
            fprintf(stderr, "golden_errors: %s: bad line '%s'\n", path, line);
            fails++;
            continue;
        }
        text = off ? line + off : line + strlen(line);
        snprintf(path, sizeof path, "%s/%s.vtz", argv[1], name);
        if (!(data = read_all(path, &len))) {
            fprintf(stderr, "FAIL %s: cannot read %s\n", name, path);
            fails++;
            continue;
        }
        for (n = 0; n < sizeof pieces / sizeof *pieces; n++)
            fails += check(name, data, len, pieces[n], want, levels, text);
        free(data);
        cases++;
    }
    fclose(f);
    printf("golden_errors: %d streams, %d failures\n", cases, fails);
    return fails || cases == 0;
}
