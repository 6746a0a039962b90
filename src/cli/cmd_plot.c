/*
 * cmd_plot.c - `voroterra plot`: draw columns of a CSV table as a line chart (SVG or
 * PNG), one series per distinct value of a series column - the rate-distortion plot of
 * the results script ("E2 vs bits per sample, all codecs") and the like.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/plot.h"
#include "voroterra/io.h"

static const char *cmd = "plot";

#define MAX_SERIES 32
#define MAX_YCOLS 8

static void plot_usage(FILE *f)
{
    fprintf(f,
            "usage: voroterra plot DATA.csv -o OUT.svg|OUT.png [--x COL] [--y COL[,COL...]]\n"
            "                      [--series COL] [--logx] [--logy] [--title TEXT]\n"
            "                      [--xlabel TEXT] [--ylabel TEXT] [--size WxH] [--quiet]\n"
            "\n"
            "Draw a line chart of a CSV table ('-' = stdin): its first line names the\n"
            "columns; fields are separated by commas and may be \"quoted\"; blank lines and\n"
            "lines starting with '#' are skipped.  Points are joined in file order.\n"
            "\n"
            "  --x COL         the x column (default: the first numeric column)\n"
            "  --y COL,...     the y column(s), up to %d (default: the next numeric column)\n"
            "  --series COL    one series per distinct value of COL, in order of appearance\n"
            "                  (at most %d); default: one series per y column\n"
            "  --logx, --logy  logarithmic axes (decade ticks); points <= 0 are not drawn\n"
            "  --title TEXT    chart title (default none); --xlabel/--ylabel default to the\n"
            "                  column names\n"
            "  --size WxH      canvas in pixels (default 800x500; at least %ux%u)\n"
            "  -o OUT          OUT.svg (text) or OUT.png, written atomically\n"
            "  --quiet         no summary line or notes on stderr\n"
            "\n"
            "Empty cells and nan, NA or - are missing values: that point is skipped (counted\n"
            "on stderr).  Exit status: 0 ok, 1 usage (a named column that the file lacks\n"
            "included), 2 data or I/O error (malformed CSV, a non-numeric value, nothing to\n"
            "draw); on failure no file is written.\n",
            MAX_YCOLS, MAX_SERIES, VT_CLI_CHART_MIN_W, VT_CLI_CHART_MIN_H);
}

struct table {
    char **cell;  /* [nrows * ncols], row 0 = the header; each malloc'd */
    size_t *line; /* [nrows] line numbers */
    size_t ncols, nrows, cap;
};

static void table_free(struct table *t)
{
    size_t i;
    for (i = 0; i < t->nrows * t->ncols; i++)
        free(t->cell[i]);
    free(t->cell), free(t->line);
    memset(t, 0, sizeof *t);
}

static char *trimmed(const char *s, size_t n)
{
    char *p;
    while (n && (*s == ' ' || *s == '\t'))
        s++, n--;
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        n--;
    p = malloc(n + 1);
    if (p) {
        memcpy(p, s, n);
        p[n] = 0;
    }
    return p;
}

/* Split one line (without its end of line) into fields.  @return the field count, or
 * -1 (out of memory), -2 (unterminated quote). */
static long split_line(const char *s, size_t n, char ***out)
{
    char **f = NULL, *buf;
    size_t i = 0, nf = 0, cap = 0, k;
    buf = malloc(n + 1);
    if (!buf)
        return -1;
    for (;;) {
        size_t bl = 0;
        int quoted = 0;
        char *field, **nfp;
        while (i < n && (s[i] == ' ' || s[i] == '\t'))
            i++;
        if (i < n && s[i] == '"') {
            quoted = 1;
            for (i++;; i++) {
                if (i >= n)
                    goto unterminated;
                if (s[i] == '"') {
                    if (i + 1 < n && s[i + 1] == '"') {
                        buf[bl++] = '"', i++;
                        continue;
                    }
                    i++;
                    break;
                }
                buf[bl++] = s[i];
            }
            while (i < n && s[i] != ',')
                i++; /* anything after the closing quote is ignored */
        } else {
            while (i < n && s[i] != ',')
                buf[bl++] = s[i++];
        }
        if (quoted) { /* verbatim between the quotes */
            field = malloc(bl + 1);
            if (field) {
                memcpy(field, buf, bl);
                field[bl] = 0;
            }
        } else {
            field = trimmed(buf, bl);
        }
        if (!field)
            goto nomem;
        if (nf == cap) {
            cap = cap ? 2 * cap : 16;
            nfp = realloc(f, cap * sizeof *f);
            if (!nfp) {
                free(field);
                goto nomem;
            }
            f = nfp;
        }
        f[nf++] = field;
        if (i >= n)
            break;
        i++; /* the comma */
    }
    free(buf);
    *out = f;
    return (long)nf;
unterminated:
    for (k = 0; k < nf; k++)
        free(f[k]);
    free(f), free(buf);
    return -2;
nomem:
    for (k = 0; k < nf; k++)
        free(f[k]);
    free(f), free(buf);
    return -1;
}

static int read_csv(const char *path, struct table *t)
{
    uint8_t *data = NULL;
    size_t len = 0, pos = 0, lineno = 0;
    const char *name = strcmp(path, "-") ? path : "stdin";
    char err[1024];
    int code = VT_EXIT_OK;
    if (vt_cli_read_file(path, &data, &len, err, sizeof err) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
    if (len >= 3 && !memcmp(data, "\xef\xbb\xbf", 3))
        pos = 3; /* a UTF-8 byte order mark */
    while (pos < len) {
        const char *s = (const char *)data + pos;
        size_t n = 0, k;
        char **f = NULL;
        long nf;
        while (pos + n < len && s[n] != '\n')
            n++;
        pos += n + 1;
        lineno++;
        if (n && s[n - 1] == '\r')
            n--;
        for (k = 0; k < n && (s[k] == ' ' || s[k] == '\t'); k++)
            ;
        if (k == n || s[k] == '#')
            continue;
        nf = split_line(s, n, &f);
        if (nf == -2) {
            code =
                vt_cli_fail(VT_EXIT_DATA, cmd, "%s:%zu: unterminated quoted field", name, lineno);
            goto out;
        }
        if (nf < 0) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", name);
            goto out;
        }
        if (t->nrows == 0) {
            t->ncols = (size_t)nf;
        } else if ((size_t)nf != t->ncols) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s:%zu: %ld field%s, but the header has %zu",
                               name, lineno, nf, nf == 1 ? "" : "s", t->ncols);
            for (k = 0; k < (size_t)nf; k++)
                free(f[k]);
            free(f);
            goto out;
        }
        if (t->nrows == t->cap) {
            size_t nc = t->cap ? 2 * t->cap : 64;
            char **ncell = realloc(t->cell, nc * t->ncols * sizeof *ncell);
            size_t *nline;
            if (ncell)
                t->cell = ncell;
            nline = ncell ? realloc(t->line, nc * sizeof *nline) : NULL;
            if (!nline) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", name);
                for (k = 0; k < (size_t)nf; k++)
                    free(f[k]);
                free(f);
                goto out;
            }
            t->line = nline, t->cap = nc;
        }
        memcpy(t->cell + t->nrows * t->ncols, f, t->ncols * sizeof *f);
        t->line[t->nrows++] = lineno;
        free(f);
    }
    if (t->nrows == 0)
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: empty: no header line", name);
    else if (t->nrows == 1)
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no data rows after the header", name);
out:
    free(data);
    return code;
}

static int is_missing(const char *s)
{
    return !*s || !strcmp(s, "-") || !strcmp(s, "nan") || !strcmp(s, "NaN") || !strcmp(s, "NA") ||
           !strcmp(s, "null");
}

/* 0: number (NaN for a missing value), -1: not a number. */
static int cell_value(const char *s, double *v)
{
    char *end;
    if (is_missing(s)) {
        *v = NAN;
        return 0;
    }
    *v = strtod(s, &end);
    return *end || end == s ? -1 : 0;
}

static int numeric_column(const struct table *t, size_t c)
{
    size_t r, have = 0;
    for (r = 1; r < t->nrows; r++) {
        double v;
        if (cell_value(t->cell[r * t->ncols + c], &v))
            return 0;
        have += !isnan(v);
    }
    return have > 0;
}

static long find_column(const struct table *t, const char *name)
{
    size_t c;
    for (c = 0; c < t->ncols; c++)
        if (!strcmp(t->cell[c], name))
            return (long)c;
    return -1;
}

int vt_cmd_plot(int argc, char **argv)
{
    const char *input = NULL, *out = NULL, *xname = NULL, *yarg = NULL, *sname = NULL;
    const char *title = NULL, *xlabel = NULL, *ylabel = NULL;
    unsigned long cw = 0, ch = 0;
    int a, logx = 0, logy = 0, quiet = 0, code = VT_EXIT_OK, st;
    struct table t;
    long xc = -1, yc[MAX_YCOLS], sc = -1;
    size_t ny = 0, nvals = 0, nser, s, r, k, skipped = 0, missing = 0, len = 0;
    const char *vals[MAX_SERIES];
    struct vt_cli_series ser[MAX_SERIES * MAX_YCOLS];
    char *names[MAX_SERIES * MAX_YCOLS];
    double *xs = NULL, *ys = NULL;
    char yl[512] = "", err[1024];
    struct vt_cli_chart c;
    uint8_t *bytes = NULL;

    memset(&t, 0, sizeof t);
    memset(names, 0, sizeof names);
    for (a = 1; a < argc; a++) {
        const char *o = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            plot_usage(stdout);
            return VT_EXIT_OK;
        } else if (!strcmp(o, "-o") || !strcmp(o, "--output")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "-o needs OUT.svg or OUT.png");
            out = v, a++;
        } else if (!strcmp(o, "--x") || !strcmp(o, "--y") || !strcmp(o, "--series") ||
                   !strcmp(o, "--title") || !strcmp(o, "--xlabel") || !strcmp(o, "--ylabel")) {
            if (!v ||
                (!*v && strcmp(o, "--title") && strcmp(o, "--xlabel") && strcmp(o, "--ylabel")))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s needs %s", o,
                                   o[2] == 'x' && !o[3]   ? "a column name"
                                   : o[2] == 'y' && !o[3] ? "a column name (or several, a,b)"
                                   : o[2] == 's'          ? "a column name"
                                                          : "a text");
            if (!strcmp(o, "--x"))
                xname = v;
            else if (!strcmp(o, "--y"))
                yarg = v;
            else if (!strcmp(o, "--series"))
                sname = v;
            else if (!strcmp(o, "--title"))
                title = v;
            else if (!strcmp(o, "--xlabel"))
                xlabel = v;
            else
                ylabel = v;
            a++;
        } else if (!strcmp(o, "--logx")) {
            logx = 1;
        } else if (!strcmp(o, "--logy")) {
            logy = 1;
        } else if (!strcmp(o, "--size")) {
            if (vt_cli_parse_wxh(v, VT_CLI_CHART_MAX_SIDE, &cw, &ch) || cw < VT_CLI_CHART_MIN_W ||
                ch < VT_CLI_CHART_MIN_H)
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--size needs WxH from %ux%u to %ux%u, e.g. 800x500",
                                   VT_CLI_CHART_MIN_W, VT_CLI_CHART_MIN_H, VT_CLI_CHART_MAX_SIDE,
                                   VT_CLI_CHART_MAX_SIDE);
            a++;
        } else if (!strcmp(o, "--quiet") || !strcmp(o, "-q")) {
            quiet = 1;
        } else if (o[0] == '-' && o[1]) {
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", o);
            plot_usage(stderr);
            return VT_EXIT_USAGE;
        } else if (!input) {
            input = o;
        } else {
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "more than one input ('%s', '%s')", input, o);
        }
    }
    if (!input) {
        vt_cli_fail(VT_EXIT_USAGE, cmd, "no input table");
        plot_usage(stderr);
        return VT_EXIT_USAGE;
    }
    if (!out)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "no output: give -o OUT.svg or -o OUT.png");
    if (!vt_cli_chart_path_ok(out))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s: unknown plot format (want .svg or .png)", out);

    if ((code = read_csv(input, &t)) != VT_EXIT_OK)
        goto out;
    if (!strcmp(input, "-"))
        input = "stdin";

    /* the columns */
    if (xname && (xc = find_column(&t, xname)) < 0) {
        code = vt_cli_fail(VT_EXIT_USAGE, cmd, "%s has no column '%s'", input, xname);
        goto out;
    }
    if (sname && (sc = find_column(&t, sname)) < 0) {
        code = vt_cli_fail(VT_EXIT_USAGE, cmd, "%s has no column '%s'", input, sname);
        goto out;
    }
    if (yarg) {
        const char *p = yarg;
        while (*p) {
            char nm[256];
            size_t n = strcspn(p, ",");
            if (n == 0 || n >= sizeof nm) {
                code = vt_cli_fail(VT_EXIT_USAGE, cmd, "--y needs column names separated by ','");
                goto out;
            }
            memcpy(nm, p, n);
            nm[n] = 0;
            if (ny == MAX_YCOLS) {
                code = vt_cli_fail(VT_EXIT_USAGE, cmd, "--y: at most %d columns", MAX_YCOLS);
                goto out;
            }
            if ((yc[ny] = find_column(&t, nm)) < 0) {
                code = vt_cli_fail(VT_EXIT_USAGE, cmd, "%s has no column '%s'", input, nm);
                goto out;
            }
            ny++;
            p += n + (p[n] == ',');
        }
    }
    if (xc < 0 || ny == 0) {
        /* defaults: the first numeric column, then the next one */
        for (k = 0; k < t.ncols; k++) {
            if ((long)k == sc || !numeric_column(&t, k))
                continue;
            if (xc < 0) {
                xc = (long)k;
            } else if (ny == 0 && (long)k != xc) {
                yc[ny++] = (long)k;
                break;
            }
        }
        if (xc < 0 || ny == 0) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd,
                               "%s: no two numeric columns to plot: give --x and --y", input);
            goto out;
        }
    }
    for (k = 0; k < ny; k++) {
        if (k)
            strncat(yl, ", ", sizeof yl - strlen(yl) - 1);
        strncat(yl, t.cell[yc[k]], sizeof yl - strlen(yl) - 1);
    }

    /* the series values, in order of first appearance */
    if (sc >= 0) {
        for (r = 1; r < t.nrows; r++) {
            const char *v = t.cell[r * t.ncols + (size_t)sc];
            for (k = 0; k < nvals && strcmp(vals[k], v); k++)
                ;
            if (k < nvals)
                continue;
            if (nvals == MAX_SERIES) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd,
                                   "%s: column '%s' has more than %d distinct values (one series "
                                   "each)",
                                   input, t.cell[sc], MAX_SERIES);
                goto out;
            }
            vals[nvals++] = v;
        }
    } else {
        nvals = 1;
    }

    /* the points: numbers parsed once, series by series */
    nser = nvals * ny;
    xs = malloc(nser * t.nrows * sizeof *xs + 1);
    ys = malloc(nser * t.nrows * sizeof *ys + 1);
    if (!xs || !ys) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", input);
        goto out;
    }
    for (s = 0; s < nser; s++) {
        size_t vi = s / ny, yi = s % ny, n = 0;
        double *sx = xs + s * t.nrows, *sy = ys + s * t.nrows;
        char nm[512];
        for (r = 1; r < t.nrows; r++) {
            const char *cx = t.cell[r * t.ncols + (size_t)xc];
            const char *cy = t.cell[r * t.ncols + (size_t)yc[yi]];
            if (sc >= 0 && strcmp(t.cell[r * t.ncols + (size_t)sc], vals[vi]))
                continue;
            if (cell_value(cx, &sx[n]) || cell_value(cy, &sy[n])) {
                const char *bad = cell_value(cx, &sx[n]) ? cx : cy;
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s:%zu: column '%s': '%s' is not a number",
                                   input, t.line[r],
                                   t.cell[bad == cx ? (size_t)xc : (size_t)yc[yi]], bad);
                goto out;
            }
            if (isnan(sx[n]) || isnan(sy[n])) {
                missing++;
                continue;
            }
            n++;
        }
        if (sc >= 0 && ny > 1)
            snprintf(nm, sizeof nm, "%s: %s", vals[vi], t.cell[yc[yi]]);
        else if (sc >= 0)
            snprintf(nm, sizeof nm, "%s", vals[vi]);
        else
            snprintf(nm, sizeof nm, "%s", t.cell[yc[yi]]);
        names[s] = malloc(strlen(nm) + 1);
        if (!names[s]) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", input);
            goto out;
        }
        strcpy(names[s], nm);
        ser[s].name = names[s], ser[s].n = n, ser[s].x = sx, ser[s].y = sy;
    }

    memset(&c, 0, sizeof c);
    c.title = title;
    c.xlabel = xlabel ? xlabel : t.cell[xc];
    c.ylabel = ylabel ? ylabel : yl;
    c.logx = logx, c.logy = logy;
    c.width = (uint32_t)cw, c.height = (uint32_t)ch;
    c.nseries = nser, c.series = ser;
    st = vt_cli_chart_encode(&c, out, &bytes, &len, &skipped, err, sizeof err);
    if (st != VT_OK) {
        code = vt_cli_fail(st == VT_E_INVALID && !vt_cli_chart_path_ok(out) ? VT_EXIT_USAGE
                                                                            : VT_EXIT_DATA,
                           cmd, "%s", err);
        goto out;
    }
    if ((st = vt_io_write_atomic(out, bytes, len, err, sizeof err)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        goto out;
    }
    if (!quiet) {
        size_t drawn = 0;
        for (s = 0; s < nser; s++)
            drawn += ser[s].n;
        fprintf(stderr, "voroterra plot: %s -> %s: %zu series, %zu point%s\n", input, out, nser,
                drawn - skipped, drawn - skipped == 1 ? "" : "s");
    }
    if (!quiet && missing)
        vt_cli_fail(0, cmd, "note: %s: %zu row(s) with a missing value not drawn", input, missing);
    if (!quiet && skipped)
        vt_cli_fail(0, cmd, "note: %s: %zu point(s) %s not drawn", input, skipped,
                    logx || logy ? "non-finite or <= 0 on a log axis" : "with non-finite values");
out:
    for (s = 0; s < sizeof names / sizeof names[0]; s++)
        free(names[s]);
    free(xs), free(ys), free(bytes);
    table_free(&t);
    return code;
}
