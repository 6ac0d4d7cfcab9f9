cmake_minimum_required(VERSION 3.21)

# The version is defined once, by [project] version in pyproject.toml (the Python package's
# metadata); CMake reads it from there, and the module and uvms-rt are compiled with it
# (UVMS_VERSION). tests/python/test_cli.py checks that the three agree.
file(STRINGS "${CMAKE_CURRENT_LIST_DIR}/pyproject.toml" _uvms_version_line
     REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"$" LIMIT_COUNT 1)
string(REGEX REPLACE "^version = \"([0-9.]+)\"$" "\\1" UVMS_VERSION "${_uvms_version_line}")
if(NOT UVMS_VERSION)
  message(FATAL_ERROR "uvms: pyproject.toml has no line 'version = \"X.Y.Z\"'")
endif()
project(uvms VERSION ${UVMS_VERSION} LANGUAGES CXX)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/pyproject.toml")
if(DEFINED SKBUILD_PROJECT_VERSION AND NOT SKBUILD_PROJECT_VERSION VERSION_EQUAL UVMS_VERSION)
  message(FATAL_ERROR "uvms: scikit-build-core's version ${SKBUILD_PROJECT_VERSION} is not "
                      "pyproject.toml's ${UVMS_VERSION}")
endif()

option(UVMS_BUILD_TESTS "C++ tests" ${PROJECT_IS_TOP_LEVEL})
option(UVMS_BUILD_APPS "RT executable" ${PROJECT_IS_TOP_LEVEL})
option(UVMS_BUILD_BENCH "Benchmarks" OFF)
option(UVMS_BUILD_PYTHON "Python module" OFF)
set(UVMS_SANITIZE "" CACHE STRING "Sanitizers for tests/apps, e.g. address,undefined")

# --- Dependency search paths (STYLE.md section 10) ------------------------------------------
# The cmeel wheels (cmeel-eigen, cmeel-yaml-cpp) install under <site-packages>/cmeel.prefix.
# scikit-build-core puts the build environment's site-packages on CMAKE_PREFIX_PATH; for plain
# CMake builds we also look at the site-packages of the python3 on PATH. Each <entry>/cmeel.prefix
# that exists is appended, so entries given explicitly keep their priority. Never fails.
set(_uvms_prefix_entries ${CMAKE_PREFIX_PATH})
if(DEFINED ENV{CMAKE_PREFIX_PATH})
  string(REPLACE ":" ";" _uvms_env_prefixes "$ENV{CMAKE_PREFIX_PATH}")
  list(APPEND _uvms_prefix_entries ${_uvms_env_prefixes})
endif()
if(Python_EXECUTABLE)
  set(_uvms_python "${Python_EXECUTABLE}")
else()
  find_program(_uvms_python NAMES python3 NO_CACHE)
endif()
if(_uvms_python)
  execute_process(
    COMMAND "${_uvms_python}" -c "import site; print(site.getsitepackages()[0])"
    RESULT_VARIABLE _uvms_site_rc
    OUTPUT_VARIABLE _uvms_site
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  if(_uvms_site_rc EQUAL 0 AND IS_DIRECTORY "${_uvms_site}")
    list(FIND _uvms_prefix_entries "${_uvms_site}" _uvms_site_index)
    if(_uvms_site_index EQUAL -1)
      list(APPEND _uvms_prefix_entries "${_uvms_site}")
    endif()
  endif()
endif()
foreach(_uvms_entry IN LISTS _uvms_prefix_entries)
  set(_uvms_cmeel "${_uvms_entry}/cmeel.prefix")
  if(IS_DIRECTORY "${_uvms_cmeel}")
    list(FIND CMAKE_PREFIX_PATH "${_uvms_cmeel}" _uvms_cmeel_index)
    if(_uvms_cmeel_index EQUAL -1)
      list(APPEND CMAKE_PREFIX_PATH "${_uvms_cmeel}")
      message(STATUS "uvms: added ${_uvms_cmeel} to CMAKE_PREFIX_PATH")
    endif()
  endif()
endforeach()

# cmeel-eigen (PyPI) and Debian libeigen3-dev both ship Eigen3Config.cmake.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
message(STATUS "uvms: Eigen3 ${Eigen3_VERSION} from ${Eigen3_DIR}")

# tinyxml2 reads URDF files (io/urdf.hpp): the cmeel-tinyxml2 wheel (PyPI, found through the
# cmeel.prefix entries above) or Debian's libtinyxml2-dev, both with a CMake package. Optional,
# like yaml-cpp: without it a scenario's arm cannot be a URDF file. uvms_urdf carries it and
# UVMS_HAVE_URDF to our own targets (not installed: consumers link tinyxml2 themselves).
find_package(tinyxml2 CONFIG QUIET)
add_library(uvms_urdf INTERFACE)
if(TARGET tinyxml2::tinyxml2)
  set(UVMS_TINYXML2_TARGET tinyxml2::tinyxml2)
elseif(TARGET tinyxml2)
  set(UVMS_TINYXML2_TARGET tinyxml2)
endif()
if(UVMS_TINYXML2_TARGET)
  set(UVMS_HAVE_TINYXML2 ON)
  target_link_libraries(uvms_urdf INTERFACE ${UVMS_TINYXML2_TARGET})
  target_compile_definitions(uvms_urdf INTERFACE UVMS_HAVE_URDF=1)
  message(STATUS "uvms: tinyxml2 ${tinyxml2_VERSION} (${tinyxml2_DIR}): URDF import")
else()
  set(UVMS_HAVE_TINYXML2 OFF)
  message(STATUS "uvms: tinyxml2 not found (cmeel-tinyxml2 or libtinyxml2-dev): no URDF import")
endif()

# --- The library: headers + usage requirements ------------------------------------------------
add_library(uvms INTERFACE)
add_library(uvms::uvms ALIAS uvms)
target_include_directories(uvms INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include> $<INSTALL_INTERFACE:include>)
target_compile_features(uvms INTERFACE cxx_std_17)
target_link_libraries(uvms INTERFACE Eigen3::Eigen)

# uvms_warnings: our own targets only, never consumers (not installed, not exported).
set(UVMS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
    -Wimplicit-fallthrough)
add_library(uvms_warnings INTERFACE)
target_compile_options(uvms_warnings INTERFACE
  "$<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:${UVMS_WARNINGS}>")  # quoted: list stays in genex

# uvms_debug_checks: sanitizers from UVMS_SANITIZE (tests and apps, never the Python module),
# plus NaN-initialised Eigen matrices and libstdc++ assertions in Debug builds.
add_library(uvms_debug_checks INTERFACE)
if(NOT UVMS_SANITIZE STREQUAL "")
  message(STATUS "uvms: sanitizers ${UVMS_SANITIZE} on tests and apps")
  target_compile_options(uvms_debug_checks INTERFACE
    -fsanitize=${UVMS_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(uvms_debug_checks INTERFACE
    -fsanitize=${UVMS_SANITIZE} -fno-omit-frame-pointer)
endif()
target_compile_definitions(uvms_debug_checks INTERFACE
  "$<$<CONFIG:Debug>:EIGEN_INITIALIZE_MATRICES_BY_NAN;_GLIBCXX_ASSERTIONS>")

# --- Install: headers + CMake package, all COMPONENT dev --------------------------------------
include(GNUInstallDirs)
include("${PROJECT_SOURCE_DIR}/cmake/UvmsUnity.cmake")
include(CMakePackageConfigHelpers)
set(UVMS_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/uvms")

install(DIRECTORY cpp/include/uvms
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT dev
  FILES_MATCHING PATTERN "*.hpp")
install(TARGETS uvms EXPORT uvmsTargets COMPONENT dev)
install(EXPORT uvmsTargets
  NAMESPACE uvms::
  DESTINATION ${UVMS_INSTALL_CMAKEDIR}
  COMPONENT dev)
configure_package_config_file(cmake/uvmsConfig.cmake.in
  "${PROJECT_BINARY_DIR}/uvmsConfig.cmake"
  INSTALL_DESTINATION ${UVMS_INSTALL_CMAKEDIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/uvmsConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion  # 0.x: minor bumps may break the API
  ARCH_INDEPENDENT)               # header-only
install(FILES "${PROJECT_BINARY_DIR}/uvmsConfig.cmake" "${PROJECT_BINARY_DIR}/uvmsConfigVersion.cmake"
  DESTINATION ${UVMS_INSTALL_CMAKEDIR}
  COMPONENT dev)

# --- Subprojects --------------------------------------------------------------------------------
if(UVMS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(UVMS_BUILD_APPS)
  add_subdirectory(cpp)
endif()
if(UVMS_BUILD_BENCH)
  if(EXISTS "${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt")
    add_subdirectory(bench)
  else()
    message(WARNING "uvms: UVMS_BUILD_BENCH=ON but bench/CMakeLists.txt does not exist yet")
  endif()
endif()
if(UVMS_BUILD_PYTHON)
  add_subdirectory(python)
endif()
