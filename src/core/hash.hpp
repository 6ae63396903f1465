#pragma once
// FNV-1a 64: the matrix cache's key hash (its file names) and the checksum
// of cache entries and tracker model files. Private: the files it names and
// checks are the contract, not the function.
#include <cstddef>
#include <cstdint>
#include <string>

namespace invjac {

// 64-bit FNV-1a, stable across platforms and runs.
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t seed = 14695981039346656037ull);
std::uint64_t fnv1a64(const std::string& text);

}  // namespace invjac
