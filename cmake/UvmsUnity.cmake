# uvms_unity_groups(TARGET PREFIX SOURCES...): build TARGET as a unity build with two
# translation units, PREFIX_0 and PREFIX_1, the sources dealt alternately for balance. The
# engine is header-only, so every source file re-optimises the same inline code; grouping them
# roughly halves the build's CPU time (tests/cpp and python/ use it; each has an option to opt
# out, e.g. while editing one file).
function(uvms_unity_groups target prefix)
  # relocatable (CMake >= 4.0; ignored before): the unity files include the sources by paths
  # relative to the checkout, so that ccache reuses their objects from another clone also in the
  # builds with debug information, where it hashes the preprocessor's line markers
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP
                                             UNITY_BUILD_RELOCATABLE ON)
  set(_index 0)
  foreach(_src IN LISTS ARGN)
    math(EXPR _group "${_index} % 2")
    set_property(SOURCE "${_src}" TARGET_DIRECTORY ${target}
      PROPERTY UNITY_GROUP "${prefix}_${_group}")
    math(EXPR _index "${_index} + 1")
  endforeach()
endfunction()
