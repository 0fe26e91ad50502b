#pragma once
// Deterministic random numbers: xoshiro256** seeded by splitmix64, and the few
// distributions the model needs written out here, because the standard library's
// distributions differ between implementations (docs/model.md, Conventions).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace gazecast {

class StateReader;
class StateWriter;

inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// FNV-1a, 64 bit: a stable hash of a character id across runs and platforms.
inline std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001B3ULL;
  }
  return h;
}

class Rng {
 public:
  /// A generator for one character: seeded from (world seed, character id).
  Rng(std::uint64_t world_seed, std::string_view stream_id) {
    std::uint64_t sm = world_seed ^ (fnv1a64(stream_id) * 0x9E3779B97F4A7C15ULL);
    for (auto& word : s_) word = splitmix64(sm);
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool bernoulli(double p) { return uniform() < p; }
  /// Uniform integer in [0, n), n > 0 (53-bit resolution: unbiased for any list we hold).
  std::uint64_t index(std::uint64_t n) {
    const auto i = static_cast<std::uint64_t>(uniform() * static_cast<double>(n));
    return i < n ? i : n - 1;
  }

  /// Standard normal by the Marsaglia polar method (sqrt and log only).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = uniform(-1.0, 1.0);
      v = uniform(-1.0, 1.0);
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double scale = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * scale;
    has_spare_ = true;
    return u * scale;
  }

  /// Log-normal with the given mean and standard deviation of the variable itself (R10 Look
  /// length).
  double logNormalMeanSd(double mean, double sd) {
    if (sd <= 0.0) return mean;
    const double sigma2 = std::log1p((sd * sd) / (mean * mean));
    const double mu = std::log(mean) - 0.5 * sigma2;
    return std::exp(mu + std::sqrt(sigma2) * normal());
  }

  /// An interval between spontaneous events (R20's blinks, R21's saccades): log-normal by its
  /// mean, its standard deviation a share of the mean, cut to [shortest_s, longest_s].
  double interval(double mean_s, double sd_share, double shortest_s, double longest_s) {
    return std::clamp(logNormalMeanSd(mean_s, sd_share * mean_s), shortest_s, longest_s);
  }

  // The generator's state (state_io.cpp).
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace gazecast
