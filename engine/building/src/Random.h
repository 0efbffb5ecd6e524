// engine/building (private): a small deterministic random source. std:: distributions differ between
// standard libraries, and the generated building must be byte-identical everywhere for a given seed,
// so the numbers come from splitmix64 with our own mapping to ranges.
#pragma once
#include <cstdint>
#include <string_view>

namespace bsvr::building {

class Random {
 public:
  explicit Random(std::uint64_t seed) : m_state(seed) {}
  // A seed for an independent stream, from a base seed, a tag and an index.
  static std::uint64_t derive(std::uint64_t seed, std::string_view tag, std::uint64_t index = 0) {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the tag
    for (char c : tag) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    Random r(seed ^ h ^ (index * 0x9E3779B97F4A7C15ull));
    r.next();
    return r.next();
  }
  std::uint64_t next() {
    std::uint64_t z = (m_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) {  // [lo, hi]
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform() < p; }

 private:
  std::uint64_t m_state;
};

}  // namespace bsvr::building
