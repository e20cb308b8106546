#pragma once
// The LWPR paper's benchmark ("cross", Vijayakumar et al. 2005; docs/science.md §5):
//   z = max(exp(-10 x1^2), exp(-50 x2^2), 1.25 exp(-5 (x1^2 + x2^2))) on [-1, 1]^2.
// Training data: uniform inputs, Gaussian noise sigma on z; test data: the noiseless 41 x 41 grid.
// A small, portable PRNG (SplitMix64 + Box-Muller) makes the data identical on every platform and
// standard library. Header-only helper for tests, benchmarks and ground tools; no allocation.
#include <cmath>
#include <cstdint>

namespace slipnav::cross {

inline double function(double x1, double x2) {
  const double a = std::exp(-10.0 * x1 * x1);
  const double b = std::exp(-50.0 * x2 * x2);
  const double c = 1.25 * std::exp(-5.0 * (x1 * x1 + x2 * x2));
  double m = a > b ? a : b;
  return m > c ? m : c;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

// n training samples: x[2i], x[2i+1] uniform in [-1, 1], y[i] = cross + sigma * N(0, 1).
inline void training(Rng& rng, int n, double sigma, double* x, double* y) {
  for (int i = 0; i < n; ++i) {
    x[2 * i] = rng.uniform(-1.0, 1.0);
    x[2 * i + 1] = rng.uniform(-1.0, 1.0);
    y[i] = function(x[2 * i], x[2 * i + 1]) + sigma * rng.normal();
  }
}

constexpr int kGrid = 41;  // test grid kGrid x kGrid on [-1, 1]^2
inline void test_grid(double* x, double* y) {
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const int k = i * kGrid + j;
      x[2 * k] = -1.0 + 2.0 * i / (kGrid - 1);
      x[2 * k + 1] = -1.0 + 2.0 * j / (kGrid - 1);
      y[k] = function(x[2 * k], x[2 * k + 1]);
    }
  }
}

}  // namespace slipnav::cross
