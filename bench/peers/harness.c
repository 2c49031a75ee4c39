/* Timing harness for CasADi-generated C right-hand sides (issue #8, peer comparison).
 *
 * Built by bench.py once per generated function:
 *   gcc -O3 -march=native -DFN=<name> -DGEN_C='"build/<name>.c"' harness.c -o build/h_<name> -lm
 *
 * The generated file is #included, so the rhs is in the same translation unit and gcc
 * may inline it (the best case for CasADi).  Mode "indirect" calls it through a
 * volatile function pointer instead (no inlining, no hoisting of loop invariants).
 *
 * Inputs cycle through NPTS points read from a file (so nothing is constant-folded),
 * every output component is accumulated into its own accumulator (so no work can be
 * dropped and no long add chain limits throughput), and the accumulators are written
 * to a volatile sink and printed as a checksum.
 *
 * usage: h_<name> points.bin npts nx nout params.bin|- N reps direct|indirect
 * prints one JSON object: {"ns_per_eval": [...], "checksum": ...}
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include GEN_C

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define MAXOUT 64

typedef int (*rhs_fn)(const casadi_real **, casadi_real **, casadi_int *, casadi_real *, int);

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static double *read_doubles(const char *path, size_t n) {
    double *buf = malloc(n * sizeof(double));
    FILE *f = fopen(path, "rb");
    if (!buf || !f || fread(buf, sizeof(double), n, f) != n) {
        fprintf(stderr, "cannot read %zu doubles from %s\n", n, path);
        exit(2);
    }
    fclose(f);
    return buf;
}

volatile double sink;

int main(int argc, char **argv) {
    if (argc != 9) {
        fprintf(stderr, "usage: %s points.bin npts nx nout params.bin|- N reps direct|indirect\n", argv[0]);
        return 2;
    }
    long npts = atol(argv[2]), nx = atol(argv[3]), nout = atol(argv[4]);
    long n = atol(argv[6]), reps = atol(argv[7]);
    int indirect = strcmp(argv[8], "indirect") == 0;
    if (npts <= 0 || (npts & (npts - 1)) != 0 || nout > MAXOUT) {
        fprintf(stderr, "npts must be a power of two, nout <= %d\n", MAXOUT);
        return 2;
    }
    double *pts = read_doubles(argv[1], (size_t)(npts * nx));

    casadi_int sz_arg, sz_res, sz_iw, sz_w;
    CAT(FN, _work)(&sz_arg, &sz_res, &sz_iw, &sz_w);
    long np = CAT(FN, _sparsity_in)(1) ? CAT(FN, _sparsity_in)(1)[0] : 0;
    double *par = np > 0 ? read_doubles(argv[5], (size_t)np) : NULL;
    const casadi_real **arg = calloc((size_t)sz_arg + 2, sizeof(*arg));
    casadi_real **res = calloc((size_t)sz_res + 1, sizeof(*res));
    casadi_int *iw = calloc((size_t)sz_iw + 1, sizeof(*iw));
    casadi_real *w = calloc((size_t)sz_w + 1, sizeof(*w));
    double out[MAXOUT];
    res[0] = out;
    arg[1] = par;
    rhs_fn volatile fp = FN;

    double acc[MAXOUT] = {0};
    double *ns = calloc((size_t)reps, sizeof(double));
    for (long r = -1; r < reps; r++) { /* r = -1: warm-up */
        double t0 = now_ns();
        if (indirect) {
            for (long i = 0; i < n; i++) {
                arg[0] = pts + (i & (npts - 1)) * nx;
                fp(arg, res, iw, w, 0);
                for (long k = 0; k < nout; k++) acc[k] += out[k];
            }
        } else {
            for (long i = 0; i < n; i++) {
                arg[0] = pts + (i & (npts - 1)) * nx;
                FN(arg, res, iw, w, 0);
                for (long k = 0; k < nout; k++) acc[k] += out[k];
            }
        }
        double t1 = now_ns();
        if (r >= 0) ns[r] = (t1 - t0) / (double)n;
    }
    double s = 0;
    for (long k = 0; k < nout; k++) s += acc[k];
    sink = s;
    printf("{\"ns_per_eval\": [");
    for (long r = 0; r < reps; r++) printf("%s%.4f", r ? ", " : "", ns[r]);
    printf("], \"checksum\": %.17g}\n", s);
    return 0;
}
