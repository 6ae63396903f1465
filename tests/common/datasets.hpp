#pragma once
// Shared by the test modules: where the committed datasets are.
#include <filesystem>
#include <string>

namespace invjac::testing {

inline std::filesystem::path datasetDir(const std::string& name) {
  return std::filesystem::path(INVJAC_SOURCE_DIR) / "datasets" / name;
}

}  // namespace invjac::testing
