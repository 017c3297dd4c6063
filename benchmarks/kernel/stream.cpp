// viscocrack benchmarks: memory bandwidth of one core (the STREAM kernels).
//
// The bound of the cost model (docs/cost_model.md): a bond-only step streams every
// per-atom array through the core once or more, so one core's sustainable bandwidth
// sets the fastest possible step on a strip that does not fit in cache.
//
// Build:  g++ -O3 -march=native -std=c++17 -o stream stream.cpp
// Run:    stream [MiB per array, default 256] [repeats, default 7]
// Prints one line of JSON: best-of-repeats GB/s (1e9 bytes/s) of copy (a = b), scale
// (a = s b), add (a = b + c), triad (a = b + s c), and read (sum of a), counting the
// bytes the kernel names (STREAM's convention: a store counts once, although without
// non-temporal stores the cache also reads the line it writes).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

template <class F> double best_seconds(int repeats, F &&f)
{
  double best = 1e30;
  for (int r = 0; r < repeats; r++) {
    auto t0 = std::chrono::steady_clock::now();
    f();
    auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  return best;
}

}    // namespace

int main(int argc, char **argv)
{
  const long mib = argc > 1 ? std::atol(argv[1]) : 256;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 7;
  if (mib < 1 || repeats < 1) {
    std::fprintf(stderr, "stream: usage: stream [MiB per array >= 1] [repeats >= 1]\n");
    return 2;
  }
  const long n = mib * (1L << 20) / (long) sizeof(double);
  std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 0.5);
  const double s = 3.0;
  volatile double sink = 0.0;
  double *pa = a.data(), *pb = b.data(), *pc = c.data();

  const double t_copy = best_seconds(repeats, [&] { for (long i = 0; i < n; i++) pa[i] = pb[i]; });
  const double t_scale = best_seconds(repeats, [&] { for (long i = 0; i < n; i++) pa[i] = s * pb[i]; });
  const double t_add = best_seconds(repeats, [&] { for (long i = 0; i < n; i++) pa[i] = pb[i] + pc[i]; });
  const double t_triad = best_seconds(repeats, [&] { for (long i = 0; i < n; i++) pa[i] = pb[i] + s * pc[i]; });
  const double t_read = best_seconds(repeats, [&] {
    // eight partial sums: one chain of adds would be bound by the add latency
    double p[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    long i = 0;
    for (; i + 8 <= n; i += 8)
      for (int k = 0; k < 8; k++) p[k] += pa[i + k];
    for (; i < n; i++) p[0] += pa[i];
    sink = sink + p[0] + p[1] + p[2] + p[3] + p[4] + p[5] + p[6] + p[7];
  });
  const double w = (double) n * sizeof(double) / 1e9;
  std::printf("{\"mib_per_array\": %ld, \"repeats\": %d, \"copy_gbs\": %.3f, \"scale_gbs\": %.3f, "
              "\"add_gbs\": %.3f, \"triad_gbs\": %.3f, \"read_gbs\": %.3f}\n",
              mib, repeats, 2 * w / t_copy, 2 * w / t_scale, 3 * w / t_add, 3 * w / t_triad,
              w / t_read);
  return 0;
}
