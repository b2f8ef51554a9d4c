/* geo_bench.c -- runtime/csrc/geometry.c's geo_closest on the pair sets of bench/coal_cpp.py (the files
 * coal_bench.cpp reads; format there), timed with timing.h's loop: one call = the M pairs of pool entry k.
 *
 *   geo_bench check DIR                      write DIR/<set>.rdm.bin: the distance of every pair
 *   geo_bench time DIR [repeats] [target_us] [set,set,...]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geometry.h"
#include "timing.h"

#define MAX_SETS 16
#define MAX_M 512

typedef struct set {
    char name[64];
    int m;
    geo_shape *a, *b;          /* POOL * m each */
} set;

static int read_sets(const char *dir, set *sets)
{
    char path[4096], line[8192], name[80];
    snprintf(path, sizeof path, "%s/sets.txt", dir);
    FILE *f = fopen(path, "r");
    if (!f) { fprintf(stderr, "geo_bench: cannot open %s\n", path); exit(2); }
    int ns = 0;
    while (fgets(line, sizeof line, f)) {
        set *s = &sets[ns];
        int shared, off, used;
        if (sscanf(line, "%63s %d %d%n", s->name, &s->m, &shared, &off) != 3) continue;
        if (ns == MAX_SETS || s->m < 1 || s->m > MAX_M) {
            fprintf(stderr, "geo_bench: more than %d sets or a set of more than %d pairs\n", MAX_SETS, MAX_M);
            exit(2);
        }
        int ka[MAX_M], kb[MAX_M];
        for (int j = 0; j < s->m; ++j, off += used)
            if (sscanf(line + off, "%d %d%n", &ka[j], &kb[j], &used) != 2) {
                fprintf(stderr, "geo_bench: malformed sets.txt line for %s\n", s->name);
                exit(2);
            }
        snprintf(name, sizeof name, "%s.a", s->name);
        const double *A = bench_pool(dir, name, 7 * s->m);
        snprintf(name, sizeof name, "%s.b", s->name);
        const double *B = bench_pool(dir, name, 7 * s->m);
        s->a = malloc(sizeof(geo_shape) * (size_t)POOL * (size_t)s->m);
        s->b = malloc(sizeof(geo_shape) * (size_t)POOL * (size_t)s->m);
        for (long i = 0; i < (long)POOL * s->m; ++i) {
            int j = (int)(i % s->m);
            s->a[i].kind = ka[j];
            s->b[i].kind = kb[j];
            memcpy(s->a[i].p0, A + 7 * i, 3 * sizeof(double));
            memcpy(s->a[i].p1, A + 7 * i + 3, 3 * sizeof(double));
            s->a[i].r = A[7 * i + 6];
            memcpy(s->b[i].p0, B + 7 * i, 3 * sizeof(double));
            memcpy(s->b[i].p1, B + 7 * i + 3, 3 * sizeof(double));
            s->b[i].r = B[7 * i + 6];
        }
        ++ns;
    }
    fclose(f);
    return ns;
}

static double run_set(const set *s, long k)
{
    geo_result r;
    double sum = 0.0;
    for (int j = 0; j < s->m; ++j) {
        geo_closest(&s->a[k * s->m + j], &s->b[k * s->m + j], &r);
        sum += r.distance;
    }
    return sum;
}

int main(int argc, char **argv)
{
    static set sets[MAX_SETS];
    if (argc < 3) {
        fprintf(stderr, "usage: geo_bench check DIR | geo_bench time DIR [repeats] [target_us] [set,...]\n");
        return 2;
    }
    if (strcmp(argv[1], "check") == 0) {
        int ns = read_sets(argv[2], sets);
        for (int i = 0; i < ns; ++i) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%s.rdm.bin", argv[2], sets[i].name);
            FILE *f = fopen(path, "wb");
            if (!f) { fprintf(stderr, "geo_bench: cannot write %s\n", path); return 2; }
            for (long n = 0; n < (long)POOL * sets[i].m; ++n) {
                geo_result r;
                geo_closest(&sets[i].a[n], &sets[i].b[n], &r);
                fwrite(&r.distance, sizeof(double), 1, f);
            }
            fclose(f);
        }
        return 0;
    }
    if (strcmp(argv[1], "time") != 0) { fprintf(stderr, "geo_bench: mode must be check or time\n"); return 2; }
    const char *dir = bench_args(argc - 1, argv + 1);
    int ns = read_sets(dir, sets);
    double s_ = 0.0;
    for (int i = 0; i < ns; ++i)
        BENCH("rdm", sets[i].name, s_ = run_set(&sets[i], k), s_);
    return 0;
}
