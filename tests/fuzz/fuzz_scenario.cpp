/// @file
/// libFuzzer target of the scenario loader: the input is YAML text handed to
/// load_scenario_string(). The documented failure is std::invalid_argument naming the source,
/// the key path and the value; any other exception escapes and aborts (a finding), as do
/// crashes, hangs and sanitizer reports. A scenario that loads must also survive the writer:
/// scenario_to_yaml() of it loads back to the same case study, exactly (the loader's promise).
///
///     scripts/fuzz.sh 60          # build in build/fuzz and run for 60 s

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "uvms/io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  uvms::Scenario sc;
  try {
    sc = uvms::load_scenario_string(text, "fuzz.yaml");
  } catch (const std::invalid_argument& e) {
    // the message names the source first
    if (std::string(e.what()).rfind("fuzz.yaml: ", 0) != 0) {
      std::fprintf(stderr, "error message does not name the source: %s\n", e.what());
      std::abort();
    }
    return 0;
  }
  // a loaded scenario round-trips through the writer exactly
  const std::string again = uvms::scenario_to_yaml(sc, sc.name, sc.mode);
  const uvms::Scenario back = uvms::load_scenario_string(again, "fuzz-roundtrip.yaml");
  if (!uvms::same_scenario(sc, back) || back.name != sc.name || back.mode != sc.mode) {
    std::fprintf(stderr, "scenario_to_yaml -> load_scenario_string is not exact\n");
    std::abort();
  }
  return 0;
}
