/*
 * datagen_cli.c - the vt-datagen program: writes generated grids as .f32 +
 * .json (the layout of ../shared/data) and point sets as .xyz + .json.
 *
 *   vt-datagen FIELD [--size WxH | --points N [--sampling KIND]] [--seed S]
 *              [--param NAME=VALUE ...] [--holes FRACTION [--hole-radius R]]
 *              [--box XMIN,YMIN,XMAX,YMAX] [--duplicates F] [--collinear F]
 *              [--run-length L] -o OUT.f32|OUT.xyz
 *
 * Exit status: 0 success, 1 usage error, 2 data or I/O error.  Every message
 * is one line on stderr.  Outputs go to OUT.tmp.PID first and are renamed into
 * place only when complete, so a failed run never leaves a half-written file
 * under the final name.
 *
 * Number formatting is reproducible: glibc's printf and strtod are correctly
 * rounded, and each coordinate is printed with the fewest of 15, 16 or 17
 * significant digits (grid heights: of 6 to 9, as floats; json: the fewest
 * digits at all) that read back to the same value, so files round-trip
 * exactly.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "vt_datagen.h"

#define PROG "vt-datagen"
#define EXIT_USAGE 1
#define EXIT_DATA 2
#define MAX_SETTINGS 64
#define MAX_GRID_SIDE UINT64_C(65536)
#define MAX_GRID_SAMPLES (UINT64_C(1) << 28)
#define MAX_POINTS UINT64_C(100000000)
#define DEFAULT_SIDE 257u

/* Numeric options, applied once FIELD and --sampling are known. */
enum setting_kind { SET_PARAM, SET_HOLES, SET_HOLE_RADIUS, SET_POINTS_OPT };

struct setting {
    enum setting_kind kind;
    char name[32];    /* parameter name (SET_PARAM, SET_POINTS_OPT) */
    const char *opt;  /* the option as given, for messages */
    const char *text; /* the value as given */
    double value;
};

static const struct {
    const char *opt;
    enum setting_kind kind;
    const char *name;
} NUMERIC_OPTS[] = {
    { "--holes", SET_HOLES, "" },
    { "--hole-radius", SET_HOLE_RADIUS, "" },
    { "--duplicates", SET_POINTS_OPT, "duplicates" },
    { "--collinear", SET_POINTS_OPT, "collinear" },
    { "--run-length", SET_POINTS_OPT, "run_length" },
};

struct options {
    const char *field_name;
    const char *out;
    bool is_default, out_xyz;
    bool have_size, have_points, have_sampling, have_seed, have_box, have_holes;
    uint32_t w, h;
    uint64_t npoints, seed;
    enum vt_datagen_sampling sampling;
    double box[4];
    double holes, hole_radius;
    struct setting setting[MAX_SETTINGS];
    unsigned nsettings;
    /* resolved */
    struct vt_datagen_field field;
    struct vt_datagen_points_params pts;
};

static void msg(const char *fmt, ...)
{
    va_list ap;
    fputs(PROG ": ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static void usage(FILE *f)
{
    fputs("usage: " PROG " FIELD [--size WxH | --points N [--sampling KIND]] [--seed S]\n"
          "                  [--param NAME=VALUE ...] [--holes FRACTION [--hole-radius R]]\n"
          "                  [--box XMIN,YMIN,XMAX,YMAX] [--duplicates F] [--collinear F]\n"
          "                  [--run-length L] -o OUT.f32|OUT.xyz\n"
          "       " PROG " default [--holes F] -o OUT.f32|OUT.xyz   the embedded default input\n"
          "       " PROG " --list | --help\n"
          "\n"
          "FIELD       plane step franke fbm ridged diamond-square caldera (see --list)\n"
          "--size      a grid of W columns by H rows (default 257x257); row 0 is north\n"
          "--points    N scattered points instead of a grid, placed by --sampling\n"
          "            uniform (default), poisson, clustered or scanlines\n"
          "--seed      64-bit seed, decimal or 0x hex (default 1)\n"
          "--param     a field or sampling parameter (repeatable; see --list)\n"
          "--holes     grids: make this fraction of the samples NaN, in blobs of about\n"
          "            --hole-radius cells (default min(W,H)/20)\n"
          "--box       the points' area (default 0,0,1,1); for a grid, the area its\n"
          "            corner samples span (default x = column, y = -row)\n"
          "--duplicates F  points: this fraction repeats an earlier (x, y) exactly\n"
          "--collinear F   points: this fraction lies on exactly collinear runs\n"
          "--run-length L  points per collinear run (default 8)\n"
          "-o          OUT.f32 (grids) or OUT.xyz ('x y z' per line; grids skip NaN);\n"
          "            OUT.json describes the data in the ../shared/data layout\n"
          "\n"
          "The same arguments give the same bytes on every machine.\n"
          "Exit status: 0 success, 1 usage error, 2 data or I/O error.\n",
          f);
}

static void list_param(const struct vt_datagen_param_info *pi)
{
    printf("    %-12s %-8g [%g, %g]%s  %s\n", pi->name, pi->def, pi->min, pi->max,
           pi->integer ? " int" : "", pi->doc);
}

static void list_all(void)
{
    struct vt_datagen_param_info pi;
    unsigned k, i;
    puts("fields: NAME, then parameters: name default [min, max] description");
    for (k = 0; k < VT_DATAGEN_KIND_COUNT; k++) {
        printf("  %s\n", vt_datagen_kind_name((enum vt_datagen_kind)k));
        for (i = 0; vt_datagen_param_info((enum vt_datagen_kind)k, i, &pi) == VT_OK; i++)
            list_param(&pi);
    }
    puts("  default\n    the embedded default input: caldera, 336x459, seed 1883, whole metres");
    puts("samplings (--points N --sampling NAME):");
    for (k = 0; k < VT_DATAGEN_SAMPLING_COUNT; k++) {
        printf("  %s\n", vt_datagen_sampling_name((enum vt_datagen_sampling)k));
        for (i = 0; vt_datagen_sampling_param_info((enum vt_datagen_sampling)k, i, &pi) == VT_OK;
             i++)
            list_param(&pi);
    }
}

/* ---- argument parsing ---- */

static bool parse_double(const char *s, double *out)
{
    char *end;
    double v;
    if (*s == '\0')
        return false;
    errno = 0;
    v = strtod(s, &end);
    if (*end != '\0' || v - v != 0.0 || (errno == ERANGE && v != 0.0))
        return false;
    *out = v;
    return true;
}

static bool parse_u64(const char *s, uint64_t *out)
{
    char *end;
    unsigned long long v;
    if (*s < '0' || *s > '9')
        return false;
    errno = 0;
    v = strtoull(s, &end, 0);
    if (*end != '\0' || errno == ERANGE)
        return false;
    *out = (uint64_t)v;
    return true;
}

static bool parse_size(const char *s, uint32_t *w, uint32_t *h)
{
    char buf[64], *x;
    uint64_t a, b;
    if (strlen(s) >= sizeof buf)
        return false;
    strcpy(buf, s);
    x = strchr(buf, 'x');
    if (x == NULL)
        return false;
    *x = '\0';
    if (!parse_u64(buf, &a) || !parse_u64(x + 1, &b))
        return false;
    if (a == 0 || b == 0 || a > MAX_GRID_SIDE || b > MAX_GRID_SIDE || a * b > MAX_GRID_SAMPLES)
        return false;
    *w = (uint32_t)a;
    *h = (uint32_t)b;
    return true;
}

static bool parse_box(const char *s, double box[4])
{
    char buf[256], *p = buf, *comma;
    int k;
    double bw, bh;
    if (strlen(s) >= sizeof buf)
        return false;
    strcpy(buf, s);
    for (k = 0; k < 4; k++) {
        comma = strchr(p, ',');
        if ((k < 3) != (comma != NULL))
            return false;
        if (comma != NULL)
            *comma = '\0';
        if (!parse_double(p, &box[k]))
            return false;
        if (comma != NULL)
            p = comma + 1;
    }
    bw = box[2] - box[0];
    bh = box[3] - box[1];
    return bw > 0 && bh > 0 && bw - bw == 0.0 && bh - bh == 0.0;
}

static bool has_suffix(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n > m && strcmp(s + n - m, suffix) == 0;
}

/* Does argv element `arg` name option `opt` ("--opt" or "--opt=value")? */
static bool opt_is(const char *arg, const char *opt)
{
    size_t n = strlen(opt);
    return strncmp(arg, opt, n) == 0 && (arg[n] == '\0' || arg[n] == '=');
}

/* The value of option argv[*i]: "--opt=value" or "--opt value". */
static const char *opt_value(int argc, char **argv, int *i, const char *opt)
{
    const char *a = argv[*i];
    size_t n = strlen(opt);
    if (a[n] == '=')
        return a + n + 1;
    if (*i + 1 >= argc) {
        msg("option %s needs a value", opt);
        return NULL;
    }
    return argv[++*i];
}

static int bad_value(const char *opt, const char *value, const char *what)
{
    msg("invalid %s '%s': %s", opt, value, what);
    return EXIT_USAGE;
}

static struct setting *new_setting(struct options *o)
{
    if (o->nsettings == MAX_SETTINGS) {
        msg("too many --param and numeric options (at most %d)", MAX_SETTINGS);
        return NULL;
    }
    return &o->setting[o->nsettings++];
}

/* Returns -1 to continue, or an exit status (0 after --help and --list). */
static int parse_args(int argc, char **argv, struct options *o)
{
    const char *v;
    int i;
    size_t k;
    memset(o, 0, sizeof *o);
    o->seed = 1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        bool numeric = false;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        }
        if (strcmp(a, "--list") == 0) {
            list_all();
            return 0;
        }
        for (k = 0; k < sizeof NUMERIC_OPTS / sizeof NUMERIC_OPTS[0]; k++)
            if (opt_is(a, NUMERIC_OPTS[k].opt)) {
                struct setting *st;
                if ((v = opt_value(argc, argv, &i, NUMERIC_OPTS[k].opt)) == NULL ||
                    (st = new_setting(o)) == NULL)
                    return EXIT_USAGE;
                st->kind = NUMERIC_OPTS[k].kind;
                strcpy(st->name, NUMERIC_OPTS[k].name);
                st->opt = NUMERIC_OPTS[k].opt;
                st->text = v;
                if (!parse_double(v, &st->value))
                    return bad_value(st->opt, v, "expected a finite number");
                numeric = true;
                break;
            }
        if (numeric)
            continue;
        if (opt_is(a, "--param")) {
            struct setting *st;
            const char *eq;
            if ((v = opt_value(argc, argv, &i, "--param")) == NULL || (st = new_setting(o)) == NULL)
                return EXIT_USAGE;
            eq = strchr(v, '=');
            if (eq == NULL || eq == v || (size_t)(eq - v) >= sizeof st->name)
                return bad_value("--param", v, "expected NAME=VALUE");
            st->kind = SET_PARAM;
            memcpy(st->name, v, (size_t)(eq - v));
            st->name[eq - v] = '\0';
            st->opt = "--param";
            st->text = eq + 1;
            if (!parse_double(eq + 1, &st->value))
                return bad_value("--param", v, "the value is not a finite number");
        } else if (opt_is(a, "--size")) {
            if ((v = opt_value(argc, argv, &i, "--size")) == NULL)
                return EXIT_USAGE;
            if (!parse_size(v, &o->w, &o->h))
                return bad_value("--size", v, "expected WxH with 1 <= W, H <= 65536, W*H <= 2^28");
            o->have_size = true;
        } else if (opt_is(a, "--points")) {
            if ((v = opt_value(argc, argv, &i, "--points")) == NULL)
                return EXIT_USAGE;
            if (!parse_u64(v, &o->npoints) || o->npoints < 1 || o->npoints > MAX_POINTS)
                return bad_value("--points", v, "expected a count from 1 to 100000000");
            o->have_points = true;
        } else if (opt_is(a, "--sampling")) {
            if ((v = opt_value(argc, argv, &i, "--sampling")) == NULL)
                return EXIT_USAGE;
            if (vt_datagen_sampling_from_name(v, &o->sampling) != VT_OK)
                return bad_value("--sampling", v,
                                 "expected uniform, poisson, clustered or scanlines");
            o->have_sampling = true;
        } else if (opt_is(a, "--seed")) {
            if ((v = opt_value(argc, argv, &i, "--seed")) == NULL)
                return EXIT_USAGE;
            if (!parse_u64(v, &o->seed))
                return bad_value("--seed", v, "expected an unsigned 64-bit integer");
            o->have_seed = true;
        } else if (opt_is(a, "--box")) {
            if ((v = opt_value(argc, argv, &i, "--box")) == NULL)
                return EXIT_USAGE;
            if (!parse_box(v, o->box))
                return bad_value("--box", v,
                                 "expected XMIN,YMIN,XMAX,YMAX with XMIN < XMAX, YMIN < YMAX");
            o->have_box = true;
        } else if (strcmp(a, "-o") == 0 || opt_is(a, "--output")) {
            if ((v = opt_value(argc, argv, &i, a[1] == 'o' ? "-o" : "--output")) == NULL)
                return EXIT_USAGE;
            o->out = v;
        } else if (a[0] == '-' && a[1] != '\0') {
            msg("unknown option '%s' (see --help)", a);
            return EXIT_USAGE;
        } else if (o->field_name == NULL) {
            o->field_name = a;
        } else {
            msg("unexpected argument '%s': FIELD is already '%s'", a, o->field_name);
            return EXIT_USAGE;
        }
    }
    return -1;
}

static int out_of_bounds(const struct setting *st, const struct vt_datagen_param_info *pi)
{
    if (st->kind == SET_PARAM)
        msg("--param %s=%s is out of bounds: expected %s[%g, %g]", st->name, st->text,
            pi->integer ? "an integer in " : "", pi->min, pi->max);
    else
        msg("%s %s is out of bounds: expected %s[%g, %g]", st->opt, st->text,
            pi->integer ? "an integer in " : "", pi->min, pi->max);
    return EXIT_USAGE;
}

/* Builds the field and the sampling from the options; returns -1 or EXIT_USAGE. */
static int resolve(struct options *o)
{
    static const struct vt_datagen_param_info HOLES = { "holes", "", 0, 0, 1, false };
    static const struct vt_datagen_param_info RADIUS = { "hole-radius", "", 0, 0, 1e6, false };
    struct vt_datagen_param_info pi;
    enum vt_datagen_kind kind;
    unsigned k;

    if (o->field_name == NULL) {
        msg("missing FIELD (see --help)");
        return EXIT_USAGE;
    }
    if (o->out == NULL) {
        msg("missing -o OUT.f32 or -o OUT.xyz");
        return EXIT_USAGE;
    }
    if (has_suffix(o->out, ".xyz"))
        o->out_xyz = true;
    else if (!has_suffix(o->out, ".f32")) {
        msg("output '%s' must end in .f32 or .xyz", o->out);
        return EXIT_USAGE;
    }
    if (strcmp(o->field_name, "default") == 0) {
        o->is_default = true;
        if (o->have_size || o->have_points || o->have_seed || o->have_box) {
            msg("'default' is the fixed 336x459 input: it takes no --size, --points, --seed "
                "or --box");
            return EXIT_USAGE;
        }
        vt_datagen_default_field(&o->field);
        o->w = VT_DATAGEN_DEFAULT_WIDTH;
        o->h = VT_DATAGEN_DEFAULT_HEIGHT;
    } else {
        if (vt_datagen_kind_from_name(o->field_name, &kind) != VT_OK) {
            msg("unknown field '%s' (see --list)", o->field_name);
            return EXIT_USAGE;
        }
        vt_datagen_field_default(kind, &o->field);
        o->field.seed = o->seed;
    }
    if (o->have_size && o->have_points) {
        msg("--size and --points exclude each other");
        return EXIT_USAGE;
    }
    if (o->have_sampling && !o->have_points) {
        msg("--sampling needs --points N");
        return EXIT_USAGE;
    }
    if (o->have_points && !o->out_xyz) {
        msg("scattered points are written as .xyz, not as '%s'", o->out);
        return EXIT_USAGE;
    }
    if (!o->have_points && !o->is_default && !o->have_size)
        o->w = o->h = DEFAULT_SIDE;
    if (o->have_points) {
        vt_datagen_points_default(o->have_sampling ? o->sampling : VT_DATAGEN_SAMPLING_UNIFORM,
                                  &o->pts);
        o->pts.seed = o->seed;
        if (o->have_box) {
            o->pts.xmin = o->box[0];
            o->pts.ymin = o->box[1];
            o->pts.xmax = o->box[2];
            o->pts.ymax = o->box[3];
        }
    }
    for (k = 0; k < o->nsettings; k++) {
        struct setting *st = &o->setting[k];
        switch (st->kind) {
        case SET_HOLES:
        case SET_HOLE_RADIUS:
            if (o->have_points) {
                msg("%s applies to grids, not to --points", st->opt);
                return EXIT_USAGE;
            }
            pi = st->kind == SET_HOLES ? HOLES : RADIUS;
            if (!(st->value >= pi.min && st->value <= pi.max))
                return out_of_bounds(st, &pi);
            if (st->kind == SET_HOLES) {
                o->holes = st->value;
                o->have_holes = true;
            } else {
                o->hole_radius = st->value;
            }
            break;
        case SET_POINTS_OPT:
            if (!o->have_points) {
                msg("%s applies to --points", st->opt);
                return EXIT_USAGE;
            }
            if (vt_datagen_points_set(&o->pts, st->name, st->value) != VT_OK) {
                vt_datagen_sampling_param_lookup(o->pts.kind, st->name, &pi);
                return out_of_bounds(st, &pi);
            }
            break;
        case SET_PARAM:
            if (vt_datagen_param_lookup(o->field.kind, st->name, &pi) == VT_OK) {
                if (vt_datagen_field_set(&o->field, st->name, st->value) != VT_OK)
                    return out_of_bounds(st, &pi);
                break;
            }
            if (o->have_points &&
                vt_datagen_sampling_param_lookup(o->pts.kind, st->name, &pi) == VT_OK) {
                if (vt_datagen_points_set(&o->pts, st->name, st->value) != VT_OK)
                    return out_of_bounds(st, &pi);
                break;
            }
            if (o->have_points)
                msg("unknown parameter '%s' for field '%s' and sampling '%s' (see --list)",
                    st->name, vt_datagen_kind_name(o->field.kind),
                    vt_datagen_sampling_name(o->pts.kind));
            else
                msg("unknown parameter '%s' for field '%s' (see --list)", st->name,
                    vt_datagen_kind_name(o->field.kind));
            return EXIT_USAGE;
        }
    }
    if (o->hole_radius != 0.0 && !o->have_holes) {
        msg("--hole-radius needs --holes FRACTION");
        return EXIT_USAGE;
    }
    return -1;
}

/* ---- number formatting ---- */

/* Shortest decimal that reads back to x ("null" if not finite), written as
 * Python's json writes floats: positional notation with at least one decimal
 * for 1e-4 <= |x| < 1e16, exponent notation outside. */
static void fmt_json(char buf[48], double x)
{
    double ax = fabs(x);
    int p;
    if (x - x != 0.0) {
        strcpy(buf, "null");
        return;
    }
    if (x == 0.0 || (ax >= 1e-4 && ax < 1e16)) {
        for (p = 1; p <= 24; p++) {
            snprintf(buf, 48, "%.*f", p, x);
            if (strtod(buf, NULL) == x)
                break;
        }
        return;
    }
    for (p = 1; p <= 17; p++) {
        snprintf(buf, 48, "%.*e", p - 1, x);
        if (strtod(buf, NULL) == x)
            break;
    }
}

/* A double for .xyz: 15, 16 or 17 significant digits, the fewest that round-trip. */
static void fmt_coord(char buf[40], double x)
{
    int p;
    for (p = 15; p < 17; p++) {
        snprintf(buf, 40, "%.*g", p, x);
        if (strtod(buf, NULL) == x)
            return;
    }
    snprintf(buf, 40, "%.17g", x);
}

/* A float for .xyz: 6 to 9 significant digits, the fewest that round-trip. */
static void fmt_height(char buf[40], float x)
{
    int p;
    for (p = 6; p < 9; p++) {
        snprintf(buf, 40, "%.*g", p, (double)x);
        if (strtof(buf, NULL) == x)
            return;
    }
    snprintf(buf, 40, "%.9g", (double)x);
}

static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s != '\0'; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c < 0x20)
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
    fputc('"', f);
}

static void json_kv_str(FILE *f, const char *key, const char *value)
{
    fprintf(f, "  \"%s\": ", key);
    json_string(f, value);
    fputs(",\n", f);
}

static void json_kv_num(FILE *f, const char *key, double value)
{
    char buf[48];
    fmt_json(buf, value);
    fprintf(f, "  \"%s\": %s,\n", key, buf);
}

static void json_kv_uint(FILE *f, const char *key, uint64_t value)
{
    fprintf(f, "  \"%s\": %llu,\n", key, (unsigned long long)value);
}

/* ---- output files ---- */

/* A file written under a temporary name and renamed into place by commit(). */
struct outfile {
    const char *path;
    char *tmp;
    FILE *f;
};

static int out_open(struct outfile *of, const char *path)
{
    size_t n = strlen(path) + 32;
    of->path = path;
    of->f = NULL;
    of->tmp = malloc(n);
    if (of->tmp == NULL) {
        msg("cannot write '%s': out of memory", path);
        return EXIT_DATA;
    }
    snprintf(of->tmp, n, "%s.tmp.%ld", path, (long)getpid());
    of->f = fopen(of->tmp, "wbx");
    if (of->f == NULL) {
        msg("cannot create '%s': %s", path, strerror(errno));
        free(of->tmp);
        of->tmp = NULL;
        return EXIT_DATA;
    }
    return 0;
}

/* Closes the temporary file; on any write error removes it. */
static int out_close(struct outfile *of)
{
    int failed = ferror(of->f), err = errno;
    if (fclose(of->f) != 0 && !failed) {
        failed = 1;
        err = errno;
    }
    of->f = NULL;
    if (failed) {
        msg("cannot write '%s': %s", of->path, strerror(err));
        remove(of->tmp);
        return EXIT_DATA;
    }
    return 0;
}

static void out_discard(struct outfile *of)
{
    if (of->f != NULL)
        fclose(of->f);
    of->f = NULL;
    if (of->tmp != NULL)
        remove(of->tmp);
    free(of->tmp);
    of->tmp = NULL;
}

static int out_commit(struct outfile *of)
{
    if (rename(of->tmp, of->path) != 0) {
        msg("cannot rename '%s' to '%s': %s", of->tmp, of->path, strerror(errno));
        remove(of->tmp);
        free(of->tmp);
        of->tmp = NULL;
        return EXIT_DATA;
    }
    free(of->tmp);
    of->tmp = NULL;
    return 0;
}

/* Little-endian float32, whatever the host's byte order. */
static void write_f32(FILE *f, const float *data, size_t n)
{
    unsigned char buf[4096];
    size_t i, fill = 0;
    for (i = 0; i < n; i++) {
        uint32_t b;
        memcpy(&b, &data[i], 4);
        buf[fill++] = (unsigned char)b;
        buf[fill++] = (unsigned char)(b >> 8);
        buf[fill++] = (unsigned char)(b >> 16);
        buf[fill++] = (unsigned char)(b >> 24);
        if (fill == sizeof buf) {
            fwrite(buf, 1, fill, f);
            fill = 0;
        }
    }
    fwrite(buf, 1, fill, f);
}

/* ---- descriptions ---- */

static const char *field_description(const struct options *o)
{
    if (o->is_default)
        return "the embedded default input: a synthetic Crater Lake (caldera model, 336x459, "
               "seed 1883, heights rounded to whole metres)";
    switch (o->field.kind) {
    case VT_DATAGEN_PLANE: return "a plane";
    case VT_DATAGEN_STEP: return "a step (discontinuity along a straight line)";
    case VT_DATAGEN_FRANKE: return "Franke's test function (Franke 1979)";
    case VT_DATAGEN_FBM: return "fBm of 2-D gradient noise";
    case VT_DATAGEN_RIDGED: return "Musgrave's ridged multifractal of 2-D gradient noise";
    case VT_DATAGEN_DIAMOND_SQUARE:
        return "diamond-square midpoint displacement (Fournier, "
               "Fussell & Carpenter 1982)";
    case VT_DATAGEN_CALDERA: return "a synthetic caldera with a crater lake and a cinder cone";
    }
    return "";
}

/* Appends printf-style text to a fixed buffer, truncating safely. */
static void append(char *buf, size_t cap, const char *fmt, ...)
{
    size_t n = strlen(buf);
    va_list ap;
    if (n + 1 >= cap)
        return;
    va_start(ap, fmt);
    vsnprintf(buf + n, cap - n, fmt, ap);
    va_end(ap);
}

/* The command line that regenerates the output, every parameter explicit. */
static void command_line(const struct options *o, const char *file, char *buf, size_t cap)
{
    struct vt_datagen_param_info pi;
    char num[48];
    unsigned k;
    buf[0] = '\0';
    append(buf, cap, PROG " %s", o->is_default ? "default" : vt_datagen_kind_name(o->field.kind));
    if (!o->is_default) {
        if (o->have_points)
            append(buf, cap, " --points %llu --sampling %s", (unsigned long long)o->npoints,
                   vt_datagen_sampling_name(o->pts.kind));
        else
            append(buf, cap, " --size %ux%u", (unsigned)o->w, (unsigned)o->h);
        append(buf, cap, " --seed %llu", (unsigned long long)o->seed);
        for (k = 0; vt_datagen_param_info(o->field.kind, k, &pi) == VT_OK; k++) {
            fmt_coord(num, o->field.params[k]);
            append(buf, cap, " --param %s=%s", pi.name, num);
        }
    }
    if (o->have_points) {
        for (k = 0; vt_datagen_sampling_param_info(o->pts.kind, k, &pi) == VT_OK; k++) {
            fmt_coord(num, o->pts.params[k]);
            append(buf, cap, " --param %s=%s", pi.name, num);
        }
        if (o->have_box)
            append(buf, cap, " --box %.17g,%.17g,%.17g,%.17g", o->box[0], o->box[1], o->box[2],
                   o->box[3]);
        if (o->pts.duplicate_fraction > 0)
            append(buf, cap, " --duplicates %.17g", o->pts.duplicate_fraction);
        if (o->pts.collinear_fraction > 0)
            append(buf, cap, " --collinear %.17g --run-length %u", o->pts.collinear_fraction,
                   (unsigned)o->pts.run_length);
    } else {
        if (o->have_box)
            append(buf, cap, " --box %.17g,%.17g,%.17g,%.17g", o->box[0], o->box[1], o->box[2],
                   o->box[3]);
        if (o->have_holes)
            append(buf, cap, " --holes %.17g --hole-radius %.17g", o->holes, o->hole_radius);
    }
    append(buf, cap, " -o %s", file);
}

/* The json "generator" object: exactly what produced the data. */
static void json_generator(FILE *f, const struct options *o)
{
    struct vt_datagen_param_info pi;
    char num[48];
    unsigned k;
    fputs("  \"generator\": {\n    \"program\": \"" PROG "\",\n    \"field\": ", f);
    json_string(f, o->is_default ? "default" : vt_datagen_kind_name(o->field.kind));
    fprintf(f, ",\n    \"kind\": ");
    json_string(f, vt_datagen_kind_name(o->field.kind));
    fprintf(f, ",\n    \"seed\": %llu,\n    \"params\": {", (unsigned long long)o->field.seed);
    for (k = 0; vt_datagen_param_info(o->field.kind, k, &pi) == VT_OK; k++) {
        if (pi.integer)
            snprintf(num, sizeof num, "%.0f", o->field.params[k]);
        else
            fmt_json(num, o->field.params[k]);
        fprintf(f, "%s\"%s\": %s", k ? ", " : "", pi.name, num);
    }
    fputs("}", f);
    if (o->have_points) {
        fprintf(f, ",\n    \"sampling\": \"%s\",\n    \"sampling_params\": {",
                vt_datagen_sampling_name(o->pts.kind));
        for (k = 0; vt_datagen_sampling_param_info(o->pts.kind, k, &pi) == VT_OK; k++) {
            if (pi.integer)
                snprintf(num, sizeof num, "%.0f", o->pts.params[k]);
            else
                fmt_json(num, o->pts.params[k]);
            fprintf(f, "%s\"%s\": %s", k ? ", " : "", pi.name, num);
        }
        fputs("},\n    \"box\": [", f);
        fmt_json(num, o->pts.xmin);
        fprintf(f, "%s, ", num);
        fmt_json(num, o->pts.ymin);
        fprintf(f, "%s, ", num);
        fmt_json(num, o->pts.xmax);
        fprintf(f, "%s, ", num);
        fmt_json(num, o->pts.ymax);
        fprintf(f, "%s],\n", num);
        fmt_json(num, o->pts.duplicate_fraction);
        fprintf(f, "    \"duplicates\": %s,\n", num);
        fmt_json(num, o->pts.collinear_fraction);
        fprintf(f, "    \"collinear\": %s,\n    \"run_length\": %u\n  }\n", num,
                (unsigned)o->pts.run_length);
    } else {
        fmt_json(num, o->holes);
        fprintf(f, ",\n    \"holes\": %s,\n", num);
        fmt_json(num, o->hole_radius);
        fprintf(f, "    \"hole_radius\": %s\n  }\n", num);
    }
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash != NULL ? slash + 1 : path;
}

/* ---- generation ---- */

struct grid_stats {
    double min, max;
    size_t nodata;
};

static void grid_stats(const float *g, size_t n, struct grid_stats *st)
{
    size_t k;
    st->min = HUGE_VAL;
    st->max = -HUGE_VAL;
    st->nodata = 0;
    for (k = 0; k < n; k++) {
        if (g[k] != g[k]) {
            st->nodata++;
            continue;
        }
        if (g[k] < st->min)
            st->min = g[k];
        if (g[k] > st->max)
            st->max = g[k];
    }
}

static void write_json_common_tail(FILE *f, const struct options *o, const char *file)
{
    char cmd[4096];
    json_kv_str(f, "source", field_description(o));
    json_kv_str(f, "license", "synthetic data generated by voroterra's data-gen; free of rights");
    command_line(o, file, cmd, sizeof cmd);
    json_kv_str(f, "how_obtained", cmd);
    json_generator(f, o);
}

static int run_grid(const struct options *o, const char *json_path, const char *stem)
{
    size_t n = (size_t)o->w * o->h, r, c;
    struct outfile data = { 0 }, meta = { 0 };
    struct grid_stats st;
    double x0 = 0, y0 = 0, dx = 1, dy = 1;
    char file[4096], note[512], a[40], b[40], z[40];
    float *g;
    int rc;
    FILE *f;

    g = malloc(n * sizeof *g);
    if (g == NULL) {
        msg("cannot generate a %ux%u grid: out of memory", (unsigned)o->w, (unsigned)o->h);
        return EXIT_DATA;
    }
    rc = o->is_default ? vt_datagen_default_grid(g) : vt_datagen_grid(&o->field, o->w, o->h, g);
    if (rc == VT_OK && o->have_holes)
        rc = vt_datagen_holes(g, o->w, o->h, o->holes, o->hole_radius, o->seed, NULL);
    if (rc != VT_OK) {
        msg("cannot generate the grid: %s",
            rc == VT_E_NOMEM ? "out of memory" : "invalid arguments");
        free(g);
        return EXIT_DATA;
    }
    grid_stats(g, n, &st);
    if (o->have_box) {
        x0 = o->box[0];
        y0 = o->box[3];
        dx = o->w > 1 ? (o->box[2] - o->box[0]) / (double)(o->w - 1) : o->box[2] - o->box[0];
        dy = o->h > 1 ? (o->box[3] - o->box[1]) / (double)(o->h - 1) : o->box[3] - o->box[1];
    }
    snprintf(file, sizeof file, "%s%s", stem, o->out_xyz ? ".xyz" : ".f32");

    rc = out_open(&data, o->out);
    if (rc != 0)
        goto out_free_buffer;
    f = data.f;
    if (o->out_xyz) {
        for (r = 0; r < o->h; r++)
            for (c = 0; c < o->w; c++) {
                float v = g[r * o->w + c];
                if (v != v)
                    continue;
                fmt_coord(a, x0 + (double)c * dx);
                fmt_coord(b, y0 - (double)r * dy);
                fmt_height(z, v);
                fprintf(f, "%s %s %s\n", a, b, z);
            }
    } else {
        write_f32(f, g, n);
    }
    rc = out_close(&data);
    if (rc != 0)
        goto out_remove_tmp;

    rc = out_open(&meta, json_path);
    if (rc != 0)
        goto out_remove_tmp;
    f = meta.f;
    fputs("{\n", f);
    json_kv_str(f, "name", stem);
    json_kv_uint(f, "width", o->w);
    json_kv_uint(f, "height", o->h);
    json_kv_uint(f, "samples", n);
    json_kv_num(f, "dx", dx);
    json_kv_num(f, "dy", dy);
    snprintf(note, sizeof note, "%s; x/y in %s units",
             o->field.kind == VT_DATAGEN_CALDERA ? "metres (heights)"
                                                 : "heights in generator units",
             o->have_box ? "--box" : "grid");
    json_kv_str(f, "units", note);
    json_kv_num(f, "x0", x0);
    json_kv_num(f, "y0", y0);
    snprintf(note, sizeof note,
             "Synthetic, no georeferencing: sample (row r, col c) is at x = x0 + c*dx, "
             "y = y0 - r*dy%s. Row 0 is the north edge (v = 1 of the generator's unit square).",
             o->have_box ? " (the --box corners)" : " (x = column, y = -row, grid units)");
    json_kv_str(f, "crs_or_note", note);
    json_kv_num(f, "min", st.min);
    json_kv_num(f, "max", st.max);
    json_kv_uint(f, "nodata_count", st.nodata);
    json_kv_str(f, "nodata", "NaN");
    json_kv_str(f, "file", file);
    json_kv_str(f, "format",
                o->out_xyz ? "text, one 'x y z' per line, the grid's samples in row-major order "
                             "(row 0 = north), NaN samples omitted"
                           : "little-endian float32, row-major, width*height values; row 0 = "
                             "north/top, col 0 = west/left; x = x0 + col*dx, y = y0 - row*dy");
    write_json_common_tail(f, o, file);
    fputs("}\n", f);
    rc = out_close(&meta);
    if (rc != 0)
        goto out_remove_tmp;
    rc = out_commit(&data);
    if (rc == 0)
        rc = out_commit(&meta);
out_remove_tmp:
    out_discard(&meta);
    out_discard(&data);
out_free_buffer:
    free(g);
    return rc;
}

static int run_points(const struct options *o, const char *json_path, const char *stem)
{
    size_t n = (size_t)o->npoints, k;
    struct outfile data = { 0 }, meta = { 0 };
    double *xyz, xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
    double zmin = HUGE_VAL, zmax = -HUGE_VAL;
    char file[4096], a[40], b[40], z[40];
    int rc;
    FILE *f;

    xyz = malloc(3 * n * sizeof *xyz);
    if (xyz == NULL) {
        msg("cannot generate %zu points: out of memory", n);
        return EXIT_DATA;
    }
    rc = vt_datagen_points(&o->field, &o->pts, n, xyz);
    if (rc != VT_OK) {
        if (rc == VT_E_NOMEM)
            msg("cannot generate %zu points: out of memory", n);
        else if (o->pts.kind == VT_DATAGEN_SAMPLING_POISSON)
            msg("poisson: %zu points with min_dist %g do not fit in the box", n, o->pts.params[0]);
        else
            msg("cannot generate the points: the box is too narrow for its distance from 0");
        free(xyz);
        return EXIT_DATA;
    }
    for (k = 0; k < n; k++) {
        const double *p = &xyz[3 * k];
        xmin = p[0] < xmin ? p[0] : xmin;
        xmax = p[0] > xmax ? p[0] : xmax;
        ymin = p[1] < ymin ? p[1] : ymin;
        ymax = p[1] > ymax ? p[1] : ymax;
        zmin = p[2] < zmin ? p[2] : zmin;
        zmax = p[2] > zmax ? p[2] : zmax;
    }
    snprintf(file, sizeof file, "%s.xyz", stem);
    rc = out_open(&data, o->out);
    if (rc != 0)
        goto out_free_buffer;
    f = data.f;
    for (k = 0; k < n; k++) {
        fmt_coord(a, xyz[3 * k]);
        fmt_coord(b, xyz[3 * k + 1]);
        fmt_coord(z, xyz[3 * k + 2]);
        fprintf(f, "%s %s %s\n", a, b, z);
    }
    rc = out_close(&data);
    if (rc != 0)
        goto out_remove_tmp;
    rc = out_open(&meta, json_path);
    if (rc != 0)
        goto out_remove_tmp;
    f = meta.f;
    fputs("{\n", f);
    json_kv_str(f, "name", stem);
    json_kv_uint(f, "count", n);
    json_kv_num(f, "xmin", xmin);
    json_kv_num(f, "xmax", xmax);
    json_kv_num(f, "ymin", ymin);
    json_kv_num(f, "ymax", ymax);
    json_kv_num(f, "min", zmin);
    json_kv_num(f, "max", zmax);
    json_kv_str(f, "file", file);
    json_kv_str(f, "format", "text, one 'x y z' per line, scattered (not a grid)");
    json_kv_str(f, "units",
                o->field.kind == VT_DATAGEN_CALDERA ? "metres (z); x, y in box units"
                                                    : "z in generator units; x, y in box units");
    json_kv_str(f, "crs_or_note",
                o->pts.duplicate_fraction > 0
                    ? "Synthetic, no georeferencing; z = field(u, v) with u = (x - xmin)/(xmax - "
                      "xmin), v = (y - ymin)/(ymax - ymin) of the box. Some points share an "
                      "(x, y) on purpose (--duplicates)."
                    : "Synthetic, no georeferencing; z = field(u, v) with u = (x - xmin)/(xmax - "
                      "xmin), v = (y - ymin)/(ymax - ymin) of the box.");
    write_json_common_tail(f, o, file);
    fputs("}\n", f);
    rc = out_close(&meta);
    if (rc != 0)
        goto out_remove_tmp;
    rc = out_commit(&data);
    if (rc == 0)
        rc = out_commit(&meta);
out_remove_tmp:
    out_discard(&meta);
    out_discard(&data);
out_free_buffer:
    free(xyz);
    return rc;
}

int main(int argc, char **argv)
{
    struct options *o;
    char *json_path, *stem;
    const char *ext;
    size_t n;
    int rc;

    o = malloc(sizeof *o);
    if (o == NULL) {
        msg("out of memory");
        return EXIT_DATA;
    }
    rc = parse_args(argc, argv, o);
    if (rc < 0)
        rc = resolve(o);
    if (rc >= 0) {
        free(o);
        return rc;
    }
    /* OUT.f32 -> OUT.json, and the name is OUT's base name without extension */
    ext = strrchr(o->out, '.');
    n = (size_t)(ext - o->out);
    json_path = malloc(n + 6);
    stem = malloc(n + 6);
    if (json_path == NULL || stem == NULL) {
        msg("out of memory");
        rc = EXIT_DATA;
        goto out;
    }
    memcpy(json_path, o->out, n);
    strcpy(json_path + n, ".json");
    strcpy(stem, base_name(json_path));
    stem[strlen(stem) - 5] = '\0';
    rc = o->have_points ? run_points(o, json_path, stem) : run_grid(o, json_path, stem);
out:
    free(stem);
    free(json_path);
    free(o);
    return rc;
}
