// What two threads of this machine give a compute loop that waits for the other thread every
// so often (docs/performance.md, step 24): one thread doing 2 ITER units of independent AVX2
// multiply-adds in CHUNKS pieces, against two threads each doing ITER units in CHUNKS pieces
// with a barrier after each piece, the waiting thread spinning (`spin`) or sleeping in the
// kernel (`futex`, pthread_barrier_wait). Prints the piece's length and one thread's time over
// two threads' (2 at best).
//
//     cc -O2 -o target/bench/barrier_scaling benchmarks/barrier_scaling.c -lpthread
//     target/bench/barrier_scaling 100000000 200 spin     # pieces of about 600 us
//     target/bench/barrier_scaling 100000000 200 futex
#include <immintrin.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static long iters, chunks;
static int spin;
static atomic_long arrived;
static pthread_barrier_t barrier;
static double sink;

__attribute__((target("avx2,fma"), noinline)) static double run(long n, double seed) {
  __m256d a0 = _mm256_set1_pd(seed), a1 = a0, a2 = a0, a3 = a0, a4 = a0, a5 = a0, a6 = a0, a7 = a0;
  __m256d m = _mm256_set1_pd(0.999999), c = _mm256_set1_pd(1e-7);
  for (long i = 0; i < n; i++) {
    a0 = _mm256_fmadd_pd(a0, m, c); a1 = _mm256_fmadd_pd(a1, m, c);
    a2 = _mm256_fmadd_pd(a2, m, c); a3 = _mm256_fmadd_pd(a3, m, c);
    a4 = _mm256_fmadd_pd(a4, m, c); a5 = _mm256_fmadd_pd(a5, m, c);
    a6 = _mm256_fmadd_pd(a6, m, c); a7 = _mm256_fmadd_pd(a7, m, c);
  }
  __m256d s = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(a0, a1), _mm256_add_pd(a2, a3)),
                            _mm256_add_pd(_mm256_add_pd(a4, a5), _mm256_add_pd(a6, a7)));
  double o[4];
  _mm256_storeu_pd(o, s);
  return o[0];
}

static void wait_for_both(long k) {
  if (spin) {
    atomic_fetch_add(&arrived, 1);
    while (atomic_load(&arrived) < 2 * (k + 1)) __builtin_ia32_pause();
  } else {
    pthread_barrier_wait(&barrier);
  }
}

static void *work(void *arg) {
  (void)arg;
  double acc = 0;
  for (long k = 0; k < chunks; k++) {
    acc += run(iters / chunks, acc + 1.0);
    wait_for_both(k);
  }
  sink += acc;
  return NULL;
}

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv) {
  if (argc != 4 || (strcmp(argv[3], "spin") && strcmp(argv[3], "futex"))) {
    fprintf(stderr, "usage: %s ITER CHUNKS spin|futex\n", argv[0]);
    return 2;
  }
  iters = atol(argv[1]);
  chunks = atol(argv[2]);
  spin = strcmp(argv[3], "spin") == 0;
  double t0 = now();
  for (long k = 0; k < chunks; k++) sink += run(2 * iters / chunks, sink + 1.0);
  double one = now() - t0;
  pthread_barrier_init(&barrier, NULL, 2);
  pthread_t th[2];
  t0 = now();
  for (int k = 0; k < 2; k++) pthread_create(&th[k], NULL, work, NULL);
  for (int k = 0; k < 2; k++) pthread_join(th[k], NULL);
  double two = now() - t0;
  printf("%s, pieces of %.0f us: %.3f\n", argv[3], one / chunks / 2 * 1e6, one / two);
  return sink == 42.0;  // keeps the loops' results alive
}
