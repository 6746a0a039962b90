/* cli.h - shared pieces of the voroterra command-line tool (src/cli only). */
#ifndef VT_CLI_H
#define VT_CLI_H

#include <stdio.h>

/* Exit codes of every command. */
enum { VT_EXIT_OK = 0, VT_EXIT_USAGE = 1, VT_EXIT_DATA = 2 };

/* Print "voroterra CMD: message" to stderr (one line) and return `code`. */
int vt_cli_fail(int code, const char *cmd, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Parse an unsigned decimal integer in [lo, hi]; returns 0 on success. */
int vt_cli_parse_size(const char *s, unsigned long long lo, unsigned long long hi,
                      unsigned long long *out);
/* Parse "WxH" with both in [1, hi]; returns 0 on success. */
int vt_cli_parse_wxh(const char *s, unsigned long hi, unsigned long *w, unsigned long *h);

int vt_cmd_triangulate(int argc, char **argv);
int vt_cmd_demo(int argc, char **argv);
int vt_cmd_compress(int argc, char **argv);

#endif
