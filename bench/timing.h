/* timing.h -- the one timing loop shared by the C harness (rdm and naive CasADi kernels) and the
 * Pinocchio C++ program, so every ns/call in the report is measured the same way.
 *
 * BENCH(label, name, CALL using the pool index k, SINK expression):
 *   inputs are cycled over POOL pre-generated random sets (k = i & (POOL-1)), so nothing is constant;
 *   one output element per call is accumulated and the sum stored in a volatile sink, so nothing is dead;
 *   the number of calls per repeat is calibrated to ~target_us, the median (and min) of `repeats`
 *   repeats is printed as "label name median_ns min_ns calls_per_repeat".
 */
#ifndef RDM_BENCH_TIMING_H
#define RDM_BENCH_TIMING_H
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define POOL 1024   /* power of two */

static volatile double bench_sink;

static double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int bench_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int bench_repeats = 21;
static double bench_target_us = 2000.0;
static const char *bench_only = 0;       /* comma-separated names to run (NULL: all) */

static int bench_selected(const char *name)
{
    if (!bench_only) return 1;
    size_t n = strlen(name);
    for (const char *p = bench_only; *p;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == n && strncmp(p, name, n) == 0) return 1;
        if (!e) break;
        p = e + 1;
    }
    return 0;
}

/* A pool of POOL*size doubles from <dir>/<name>.bin (written by bench/harness.py). */
static double *bench_pool(const char *dir, const char *name, int size)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.bin", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f) { fprintf(stderr, "bench: cannot open %s\n", path); exit(2); }
    double *p = (double *)malloc(sizeof(double) * (size_t)POOL * (size_t)size);
    size_t got = fread(p, sizeof(double), (size_t)POOL * (size_t)size, f);
    fclose(f);
    if (got != (size_t)POOL * (size_t)size) {
        fprintf(stderr, "bench: %s holds %zu values, expected %d\n", path, got, POOL * size);
        exit(2);
    }
    return p;
}

#define BENCH(label, name, CALL, SINK)                                                          \
    do {                                                                                       \
        if (!bench_selected(name)) break;                                                      \
        double acc_ = 0.0;                                                                     \
        long calls_ = 64, k;                                                                   \
        for (;;) { /* calibrate: double until one repeat takes >= target/4 */                  \
            double t0_ = bench_now();                                                          \
            for (long i_ = 0; i_ < calls_; ++i_) { k = i_ & (POOL - 1); CALL; acc_ += (SINK); } \
            double dt_ = bench_now() - t0_;                                                    \
            if (dt_ * 1e6 >= bench_target_us / 4 || calls_ > (1L << 30)) {                     \
                calls_ = (long)(calls_ * (bench_target_us * 1e-6 / (dt_ > 0 ? dt_ : 1e-9))) + 1; \
                break;                                                                         \
            }                                                                                  \
            calls_ *= 2;                                                                       \
        }                                                                                      \
        double ns_[256];                                                                       \
        int reps_ = bench_repeats < 256 ? bench_repeats : 256;                                 \
        for (int r_ = 0; r_ < reps_; ++r_) {                                                   \
            double t0_ = bench_now();                                                          \
            for (long i_ = 0; i_ < calls_; ++i_) { k = i_ & (POOL - 1); CALL; acc_ += (SINK); } \
            ns_[r_] = (bench_now() - t0_) * 1e9 / (double)calls_;                              \
        }                                                                                      \
        bench_sink = acc_;                                                                     \
        qsort(ns_, (size_t)reps_, sizeof(double), bench_cmp);                                  \
        printf("%s %s %.3f %.3f %ld\n", label, name, ns_[reps_ / 2], ns_[0], calls_);           \
        fflush(stdout);                                                                        \
    } while (0)

/* common command line: <pool dir> [repeats] [target_us] [only] */
static const char *bench_args(int argc, char **argv)
{
    if (argc < 2) { fprintf(stderr, "usage: %s POOLDIR [repeats] [target_us] [name,name,...|all]\n", argv[0]); exit(2); }
    if (argc > 2) bench_repeats = atoi(argv[2]);
    if (argc > 3) bench_target_us = atof(argv[3]);
    if (argc > 4 && strcmp(argv[4], "all") != 0) bench_only = argv[4];
    if (bench_repeats < 1) bench_repeats = 1;
    return argv[1];
}
#endif
