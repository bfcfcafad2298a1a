#pragma once
// splitmix64 (private to rosa::scene): one well-mixed 64-bit value per (seed, index), so
// that the streams drawn from one seed (a frame's noise, a webcam's effects) are
// decorrelated. The renderer and the field world both draw from it.

#include <cstdint>

namespace rosa::scene::detail {

inline std::uint64_t splitmix(std::uint64_t seed, std::uint64_t index) {
    std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (index + 1);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

}  // namespace rosa::scene::detail
