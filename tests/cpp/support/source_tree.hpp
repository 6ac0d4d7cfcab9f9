#pragma once
/// @file
/// Where the checkout's data files are, for tests that read them (scenarios/, tests/data/).
///
/// Found at run time, not compiled in: a path in a compile definition would differ between two
/// clones and keep ccache from reusing the test build's objects. CMake writes the source
/// directory into `uvms_source_dir.txt` beside the test executable; the environment variable
/// UVMS_SOURCE_DIR, when set, takes precedence (a test binary copied elsewhere).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace uvms::test {

/// The checkout's root directory.
inline std::filesystem::path source_dir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("UVMS_SOURCE_DIR"); env != nullptr && *env != '\0')
    return fs::path(env);
  const fs::path file = fs::read_symlink("/proc/self/exe").parent_path() / "uvms_source_dir.txt";
  std::ifstream in(file);
  std::string dir;
  if (!std::getline(in, dir) || dir.empty())
    throw std::runtime_error(file.string() +
                             ": cannot read the source directory (written by tests/cpp/"
                             "CMakeLists.txt; or set UVMS_SOURCE_DIR)");
  return fs::path(dir);
}

/// The shipped scenario files.
inline std::filesystem::path scenario_dir() { return source_dir() / "scenarios"; }

/// The tests' data files (URDFs and their hydrodynamics).
inline std::filesystem::path test_data_dir() { return source_dir() / "tests" / "data"; }

}  // namespace uvms::test
