#include "invjac/core/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace invjac {

void writeAtomic(const std::string& path, const std::function<void(const std::string&)>& writer) {
  static std::atomic<unsigned> counter{0};
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir))
    throw std::runtime_error("cannot write '" + path + "': directory '" + dir.string() + "' does not exist");
  const fs::path tmp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                              std::to_string(counter++) + target.extension().string());
  try {
    writer(tmp.string());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  if (!fs::exists(tmp, ec)) throw std::runtime_error("cannot write '" + path + "': nothing was written");
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write '" + path + "': rename failed: " + ec.message());
  }
}

void writeTextAtomic(const std::string& path, const std::string& content) {
  writeAtomic(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write '" + path + "': cannot open temporary file");
    out << content;
    out.flush();
    if (!out) throw std::runtime_error("cannot write '" + path + "': write failed");
  });
}

void createDirectories(const std::string& dir, const std::string& what) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error("cannot create " + what + " '" + dir + "'" + (ec ? ": " + ec.message() : ""));
}

std::string readText(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error("file not found: '" + path + "'");
  if (fs::is_directory(path, ec)) throw std::runtime_error("'" + path + "' is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace invjac
