/* bench.h - pieces of vt-bench shared between its source files. */
#ifndef VT_BENCH_H
#define VT_BENCH_H

#include <stddef.h>

double vt_bench_now(void);
void vt_bench_print_meta(void);
/* Run `reps` repetitions of args (a vt-bench --child... command line), each in its own
 * exec'ed process that prints "seconds maxrss_kb extra count status"; print one JSON line. */
int vt_bench_measure_args(const char *bench, const char *name, size_t n, char *const *args,
                          int reps);

struct vt_grid;
/* The CLI's default stop on grid g with value step q (every error <= q/2) as the
 * max_err_pct of vt_hierarchy_params (bench_stream.c). */
double vt_bench_half_step_pct(const struct vt_grid *g, double q);

int vt_bench_stream(int argc, char **argv);
/* vt-bench delaunay3 (bench_delaunay3.c); also its child runs (argv[0] = "--child"). */
int vt_bench_delaunay3(int argc, char **argv);
int vt_bench_stream_child(const char *path);

#endif
