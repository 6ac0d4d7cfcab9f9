# The Python extension uvms._core (STYLE.md section 10). Built by scikit-build-core from
# pyproject.toml; never gets sanitizers (ASan would need LD_PRELOAD in the interpreter).

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
if(NOT pybind11_DIR)
  # Plain CMake builds: ask the pip-installed pybind11 where its CMake package lives.
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
    RESULT_VARIABLE _uvms_pybind11_rc
    OUTPUT_VARIABLE _uvms_pybind11_dir
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  if(_uvms_pybind11_rc EQUAL 0 AND IS_DIRECTORY "${_uvms_pybind11_dir}")
    list(APPEND CMAKE_PREFIX_PATH "${_uvms_pybind11_dir}")
  endif()
endif()
find_package(pybind11 CONFIG REQUIRED)

file(GLOB UVMS_BINDING_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp")
# No link-time optimisation: pybind11_add_module adds -flto unless CMAKE_INTERPROCEDURAL_OPTIMIZATION
# is defined, and with it the 60 s case study ran at 87-88x real time against 94-96x without
# (ClosedLoop.run, 5 runs each, same machine and sources). A cache value set by the user wins.
if(NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()
pybind11_add_module(_core ${UVMS_BINDING_SOURCES})
target_link_libraries(_core PRIVATE uvms::uvms uvms_warnings)
target_compile_definitions(_core PRIVATE UVMS_VERSION="${PROJECT_VERSION}")  # _core.__version__
# Unity build, as for the C++ tests (tests/cpp/CMakeLists.txt): the binding files share the
# engine's inline code and pybind11's templates; two translation units, files dealt alternately.
option(UVMS_BINDINGS_UNITY "Compile the bindings as two unity translation units" ON)
# bind_thrusters.cpp includes pybind11/stl.h (list <-> std::vector): compiled on its own so that
# its casters stay out of the other files' translation units.
if(UVMS_BINDINGS_UNITY)
  set(_uvms_unity_sources ${UVMS_BINDING_SOURCES})
  list(FILTER _uvms_unity_sources EXCLUDE REGEX "bind_thrusters\\.cpp$")
  set_source_files_properties("${CMAKE_CURRENT_SOURCE_DIR}/bindings/bind_thrusters.cpp"
    TARGET_DIRECTORY _core PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  uvms_unity_groups(_core uvms_core ${_uvms_unity_sources})
endif()

# Optional YAML scenario loading. yaml-cpp is a shared library in cmeel-yaml-cpp, installed at
# site-packages/cmeel.prefix/lib; the module sits at site-packages/uvms/_core*.so.
find_package(yaml-cpp CONFIG QUIET)
if(yaml-cpp_FOUND)
  if(TARGET yaml-cpp::yaml-cpp)
    target_link_libraries(_core PRIVATE yaml-cpp::yaml-cpp)  # yaml-cpp >= 0.8
  else()
    target_link_libraries(_core PRIVATE yaml-cpp)  # yaml-cpp 0.7 (Debian bookworm)
  endif()
  target_compile_definitions(_core PRIVATE UVMS_HAVE_YAML=1)
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
  message(STATUS "uvms: _core with yaml-cpp ${yaml-cpp_VERSION} (${yaml-cpp_DIR})")
else()
  message(STATUS "uvms: yaml-cpp not found; _core is built without YAML support")
endif()

# URDF import (io/urdf.hpp) with tinyxml2, a shared library of cmeel-tinyxml2 beside yaml-cpp's
# (the same RPATH), and only with yaml-cpp (the hydrodynamics files and the scenario hook).
if(UVMS_HAVE_TINYXML2 AND yaml-cpp_FOUND)
  target_link_libraries(_core PRIVATE uvms_urdf)
endif()

install(TARGETS _core LIBRARY DESTINATION uvms COMPONENT python)
# The scenario files shipped with the package (uvms run paper, uvms run bluerov2_alpha5,
# uvms plant-server).
install(FILES "${PROJECT_SOURCE_DIR}/scenarios/paper.yaml"
              "${PROJECT_SOURCE_DIR}/scenarios/bluerov2_alpha5.yaml"
              "${PROJECT_SOURCE_DIR}/scenarios/bluerov2_alpha5_thrusters.yaml"
        DESTINATION uvms/scenarios COMPONENT python)
# The shipped robots (URDF and hydrodynamics files), beside the scenarios that use them.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/scenarios/robots" DESTINATION uvms/scenarios
        COMPONENT python)
