#pragma once
// The matrix cache's key hash (private: the file names it makes are the
// contract, not the function).
#include <cstddef>
#include <cstdint>
#include <string>

namespace invjac {

// 64-bit FNV-1a, stable across platforms and runs.
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t seed = 14695981039346656037ull);
std::uint64_t fnv1a64(const std::string& text);

}  // namespace invjac
