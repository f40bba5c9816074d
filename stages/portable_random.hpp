#pragma once
// Random draws that give the same numbers with every standard library: std::mt19937_64 is
// specified bit for bit, std::uniform_int_distribution is not, so the draws are written here.
#include <cstdint>
#include <random>
#include <vector>

namespace explica::stages {

// Uniform in [0, n), n > 0: rejection of the low 2^64 mod n values, then modulo (no bias).
inline std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t rejected = (0 - n) % n;  // 2^64 mod n
  std::uint64_t x = rng();
  while (x < rejected) x = rng();
  return x % n;
}

// Uniform in [low, high], low <= high.
inline int uniform_between(std::mt19937_64& rng, int low, int high) {
  return low + static_cast<int>(uniform_below(rng, static_cast<std::uint64_t>(high - low) + 1));
}

// Fisher–Yates with uniform_below.
template <class T>
void portable_shuffle(std::vector<T>& items, std::mt19937_64& rng) {
  for (std::size_t i = items.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(uniform_below(rng, i));
    std::swap(items[i - 1], items[j]);
  }
}

// SplitMix64: independent seeds for numbered sub-streams (problem k of a corpus).
inline std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (index + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace explica::stages
