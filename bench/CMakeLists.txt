# Benchmarks (STYLE.md section 9): uvms dynamics next to Pinocchio and MuJoCo, all linked into
# one executable and timed in the same process by our own harness (timing.hpp). Run through
# bench/run.py, which configures this in Release (-O3 from CMake's Release flags, never
# -march=native, so figures transfer between machines of one architecture).
#
# Peers come from the Python wheels already installed (PyPI only, STYLE.md section 10):
#  - Pinocchio: the `pin` wheel, CMake package under <site-packages>/cmeel.prefix (the root
#    CMakeLists.txt has put that on CMAKE_PREFIX_PATH);
#  - MuJoCo: the `mujoco` wheel ships mujoco/include/mujoco/mujoco.h and mujoco/libmujoco.so.*.
# Either peer may be missing: the executable is then built without it (and run.py falls back to
# MuJoCo's Python bindings for the MuJoCo figures).

option(UVMS_BENCH_WITH_PINOCCHIO "Benchmark against Pinocchio (pin wheel)" ON)
option(UVMS_BENCH_WITH_MUJOCO "Benchmark against the MuJoCo C API (mujoco wheel)" ON)
set(UVMS_MUJOCO_DIR "" CACHE PATH
  "Directory of the mujoco wheel (holds include/ and libmujoco.so.*); empty: ask Python")

if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(WARNING "uvms bench: CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}', not Release: "
                  "the figures will not mean anything (use bench/run.py)")
endif()

# uvms_bench_dynamics: the dynamics kernels (FD, ID, CRBA, RK4) with Pinocchio and MuJoCo.
# uvms_bench_controller: the control step (Eqs. (10)-(18)), the IK, the closed loop, Pinocchio's
# RNEA and the joint-space law on CRBA + RNEA, the FMA-peak probe (Pinocchio only).
# uvms_bench_allocation: the thruster allocator (8 thrusters) against the control step.
set(_uvms_bench_targets uvms_bench_dynamics uvms_bench_controller uvms_bench_allocation)
add_executable(uvms_bench_dynamics bench_dynamics.cpp)
add_executable(uvms_bench_controller bench_controller.cpp)
add_executable(uvms_bench_allocation bench_allocation.cpp)
foreach(_uvms_target IN LISTS _uvms_bench_targets)
  target_link_libraries(${_uvms_target} PRIVATE uvms::uvms uvms_warnings)
  target_compile_definitions(${_uvms_target} PRIVATE
    "UVMS_BENCH_CXX_FLAGS=\"${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE}\"")
endforeach()

# --- Pinocchio ----------------------------------------------------------------------------------
# Preferred: its CMake package. Its config pulls Eigen3, urdfdom_headers, urdfdom, OpenMP, Boost
# and coal with REQUIRED (a missing one is a hard error even under QUIET), so it is tried only
# when the dependencies that the pin wheel does not bring along are there: urdfdom_headers comes
# from cmeel-urdfdom-headers, which pip does not install with pin, and OpenMP from the compiler.
# Otherwise: the wheel's libpinocchio_default.so with the compile definitions its config lists.
set(_uvms_have_pinocchio 0)
if(UVMS_BENCH_WITH_PINOCCHIO)
  if(POLICY CMP0167)
    cmake_policy(SET CMP0167 NEW)  # Boost through its BoostConfig.cmake (the cmeel wheel has it)
  endif()
  find_package(urdfdom_headers CONFIG QUIET)
  find_package(OpenMP QUIET)
  if(urdfdom_headers_FOUND AND OpenMP_CXX_FOUND)
    find_package(pinocchio CONFIG QUIET)
  endif()
  if(TARGET pinocchio::pinocchio_default)
    # Imported target: its headers are included as SYSTEM, so our warnings stay ours.
    foreach(_uvms_target IN LISTS _uvms_bench_targets)
      target_link_libraries(${_uvms_target} PRIVATE pinocchio::pinocchio_default)
    endforeach()
    set(_uvms_have_pinocchio 1)
    message(STATUS "uvms bench: Pinocchio ${pinocchio_VERSION} from its CMake package "
                   "(${pinocchio_DIR})")
  else()
    find_path(UVMS_PINOCCHIO_INCLUDE_DIR pinocchio/algorithm/aba.hpp)
    find_path(UVMS_BOOST_INCLUDE_DIR boost/version.hpp HINTS "${UVMS_PINOCCHIO_INCLUDE_DIR}")
    find_library(UVMS_PINOCCHIO_LIBRARY NAMES pinocchio_default)
    if(UVMS_PINOCCHIO_INCLUDE_DIR AND UVMS_BOOST_INCLUDE_DIR AND UVMS_PINOCCHIO_LIBRARY)
      add_library(uvms_bench_pinocchio SHARED IMPORTED)
      set_target_properties(uvms_bench_pinocchio PROPERTIES
        IMPORTED_LOCATION "${UVMS_PINOCCHIO_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${UVMS_PINOCCHIO_INCLUDE_DIR};${UVMS_BOOST_INCLUDE_DIR}"
        # as pinocchio::pinocchio_headers / pinocchio_default (pinocchioTargets.cmake); the
        # collision definitions are left out: nothing of coal is used here
        INTERFACE_COMPILE_DEFINITIONS
          "BOOST_MPL_LIMIT_LIST_SIZE=30;BOOST_MPL_LIMIT_VECTOR_SIZE=30;BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS;BOOST_FUSION_INVOKE_MAX_ARITY=12;PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION"
        INTERFACE_LINK_LIBRARIES Eigen3::Eigen)
      foreach(_uvms_target IN LISTS _uvms_bench_targets)
        target_link_libraries(${_uvms_target} PRIVATE uvms_bench_pinocchio)
      endforeach()
      set(_uvms_have_pinocchio 1)
      message(STATUS "uvms bench: Pinocchio by hand: ${UVMS_PINOCCHIO_LIBRARY} (its CMake "
                     "package needs urdfdom_headers: pip install cmeel-urdfdom-headers)")
    else()
      message(WARNING "uvms bench: Pinocchio not found (pip install pin); built without it")
    endif()
  endif()
endif()
foreach(_uvms_target IN LISTS _uvms_bench_targets)
  target_compile_definitions(${_uvms_target} PRIVATE
    UVMS_BENCH_HAVE_PINOCCHIO=${_uvms_have_pinocchio})
endforeach()

# --- MuJoCo (C API from the Python wheel) -------------------------------------------------------
set(_uvms_have_mujoco 0)
if(UVMS_BENCH_WITH_MUJOCO)
  set(_uvms_mujoco_dir "${UVMS_MUJOCO_DIR}")
  if(_uvms_mujoco_dir STREQUAL "")
    if(NOT Python_EXECUTABLE)
      find_package(Python COMPONENTS Interpreter QUIET)
    endif()
    if(Python_EXECUTABLE)
      execute_process(
        COMMAND "${Python_EXECUTABLE}" -c
                "import mujoco, os; print(os.path.dirname(mujoco.__file__))"
        RESULT_VARIABLE _uvms_mujoco_rc
        OUTPUT_VARIABLE _uvms_mujoco_dir
        OUTPUT_STRIP_TRAILING_WHITESPACE
        ERROR_QUIET)
      if(NOT _uvms_mujoco_rc EQUAL 0)
        set(_uvms_mujoco_dir "")
      endif()
    endif()
  endif()
  set(_uvms_mujoco_lib "")
  if(NOT _uvms_mujoco_dir STREQUAL "" AND EXISTS "${_uvms_mujoco_dir}/include/mujoco/mujoco.h")
    file(GLOB _uvms_mujoco_libs "${_uvms_mujoco_dir}/libmujoco.so*")
    list(SORT _uvms_mujoco_libs)
    list(LENGTH _uvms_mujoco_libs _uvms_mujoco_nlibs)
    if(_uvms_mujoco_nlibs GREATER 0)
      list(GET _uvms_mujoco_libs 0 _uvms_mujoco_lib)
    endif()
  endif()
  if(NOT _uvms_mujoco_lib STREQUAL "")
    add_library(uvms_bench_mujoco SHARED IMPORTED)
    set_target_properties(uvms_bench_mujoco PROPERTIES
      IMPORTED_LOCATION "${_uvms_mujoco_lib}"
      INTERFACE_INCLUDE_DIRECTORIES "${_uvms_mujoco_dir}/include")  # imported: SYSTEM
    target_link_libraries(uvms_bench_dynamics PRIVATE uvms_bench_mujoco)
    set(_uvms_have_mujoco 1)
    message(STATUS "uvms bench: MuJoCo C API ${_uvms_mujoco_lib}")
  else()
    message(WARNING "uvms bench: MuJoCo C API not found (pip install mujoco, or set "
                    "UVMS_MUJOCO_DIR); built without it, run.py times MuJoCo through Python")
  endif()
endif()
target_compile_definitions(uvms_bench_dynamics PRIVATE UVMS_BENCH_HAVE_MUJOCO=${_uvms_have_mujoco})
target_compile_definitions(uvms_bench_controller PRIVATE UVMS_BENCH_HAVE_MUJOCO=0)  # not needed
