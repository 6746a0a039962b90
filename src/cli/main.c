/*
 * main.c - the voroterra command-line tool: dispatch to one file per command.
 * Only src/cli prints or exits; every command returns 0 (ok), 1 (usage) or 2 (data
 * or I/O error) and reports errors as one line on stderr.
 */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli/cli.h"
#include "voroterra.h"
#include "voroterra/io.h"

int vt_cli_fail(int code, const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "voroterra%s%s: ", cmd ? " " : "", cmd ? cmd : "");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return code;
}

int vt_cli_parse_size(const char *s, unsigned long long lo, unsigned long long hi,
                      unsigned long long *out)
{
    char *end;
    unsigned long long v;
    if (!s || !*s || *s == '-' || *s == '+')
        return -1;
    v = strtoull(s, &end, 10);
    if (*end || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

int vt_cli_parse_wxh(const char *s, unsigned long hi, unsigned long *w, unsigned long *h)
{
    char buf[64], *x;
    unsigned long long a, b;
    if (!s || strlen(s) >= sizeof buf)
        return -1;
    strcpy(buf, s);
    x = strchr(buf, 'x');
    if (!x)
        return -1;
    *x = 0;
    if (vt_cli_parse_size(buf, 1, hi, &a) || vt_cli_parse_size(x + 1, 1, hi, &b))
        return -1;
    *w = (unsigned long)a, *h = (unsigned long)b;
    return 0;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: voroterra [--version] [--help] COMMAND [ARGS]\n"
               "\n"
               "Terrain multiresolution compression with Voronoi hierarchies.\n"
               "\n"
               "commands:\n"
               "  compress      build the Voronoi hierarchy of a height field and report the\n"
               "                error per level (the paper's Crater Lake table)\n"
               "  decode        decode a progressive stream (.vtz) to a chosen level: float32\n"
               "                grid + json sidecar, or x y z text; optionally its sites\n"
               "  demo          triangulate the embedded default terrain and print statistics\n"
               "  export        one level of a stream as VTK files for ParaView\n"
               "  info          print a stream's header and level table, and how many levels\n"
               "                are complete\n"
               "  plot          draw columns of a CSV table as a line chart (SVG or PNG)\n"
               "  report        recompute a stream's error table per level against the\n"
               "                original input (tiles, errors, bytes, bits/sample, ratio)\n"
               "  render        hillshaded PNG preview of a stream level or an original\n"
               "                raster, optionally with its Voronoi tiles\n"
               "  tetra         3-D Delaunay tetrahedra and Voronoi cells of x y z points (VTK)\n"
               "  triangulate   build a Delaunay triangulation of a generated point set,\n"
               "                self-check it and print statistics\n"
               "  help          this text\n"
               "\n"
               "'voroterra COMMAND --help' describes a command.\n");
}

int main(int argc, char **argv)
{
    const char *cmd;
#if defined(__GLIBC__)
    /* A fixed mmap threshold.  By default glibc raises it to the size of each large
     * block that is freed (the input raster once the hierarchy has copied it, a
     * sidecar, a scratch array); the arrays that grow past their size afterwards are
     * then copied within the heap instead of remapped, and every old copy stays a
     * resident hole.  Lossless westus (943,865 sites): peak 257 -> 211 MB, time +2 %. */
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
    if (argc < 2) {
        usage(stderr);
        return VT_EXIT_USAGE;
    }
    cmd = argv[1];
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "version")) {
        const char *f = vt_io_features();
        printf("voroterra %s (stream format %d.%d; optional formats: %s)\n", vt_version_string(),
               VT_STREAM_VERSION_MAJOR, VT_STREAM_VERSION_MINOR, *f ? f : "none");
        return VT_EXIT_OK;
    }
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        usage(stdout);
        return VT_EXIT_OK;
    }
    if (!strcmp(cmd, "triangulate"))
        return vt_cmd_triangulate(argc - 1, argv + 1);
    if (!strcmp(cmd, "compress"))
        return vt_cmd_compress(argc - 1, argv + 1);
    if (!strcmp(cmd, "decode"))
        return vt_cmd_decode(argc - 1, argv + 1);
    if (!strcmp(cmd, "info"))
        return vt_cmd_info(argc - 1, argv + 1);
    if (!strcmp(cmd, "report"))
        return vt_cmd_report(argc - 1, argv + 1);
    if (!strcmp(cmd, "demo"))
        return vt_cmd_demo(argc - 1, argv + 1);
    if (!strcmp(cmd, "render"))
        return vt_cmd_render(argc - 1, argv + 1);
    if (!strcmp(cmd, "plot"))
        return vt_cmd_plot(argc - 1, argv + 1);
    if (!strcmp(cmd, "export"))
        return vt_cmd_export(argc - 1, argv + 1);
    if (!strcmp(cmd, "tetra"))
        return vt_cmd_tetra(argc - 1, argv + 1);
    vt_cli_fail(VT_EXIT_USAGE, NULL, "unknown command '%s'", cmd);
    usage(stderr);
    return VT_EXIT_USAGE;
}
