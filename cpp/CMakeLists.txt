# Apps: the standalone fixed-rate executable (STYLE.md section 1). Each app is added only once
# its source exists, so the build works before the app is written.

set(_uvms_rt_source "${CMAKE_CURRENT_SOURCE_DIR}/apps/uvms_rt.cpp")
if(EXISTS "${_uvms_rt_source}")
  find_package(Threads REQUIRED)
  add_executable(uvms-rt "${_uvms_rt_source}")
  target_link_libraries(uvms-rt PRIVATE uvms::uvms uvms_warnings uvms_debug_checks
                                        Threads::Threads)
  target_compile_definitions(uvms-rt PRIVATE UVMS_VERSION="${PROJECT_VERSION}")  # --version

  # yaml-cpp is optional for the app: without it, uvms-rt runs the built-in scenario only.
  find_package(yaml-cpp CONFIG QUIET)
  if(TARGET yaml-cpp::yaml-cpp)
    target_link_libraries(uvms-rt PRIVATE yaml-cpp::yaml-cpp)  # yaml-cpp >= 0.8
  elseif(TARGET yaml-cpp)
    target_link_libraries(uvms-rt PRIVATE yaml-cpp)  # yaml-cpp 0.7 (Debian bookworm)
  endif()
  if(yaml-cpp_FOUND)
    target_compile_definitions(uvms-rt PRIVATE UVMS_HAVE_YAML=1)
    if(UVMS_HAVE_TINYXML2)
      target_link_libraries(uvms-rt PRIVATE uvms_urdf)  # a scenario's arm from a URDF file
    endif()
    message(STATUS "uvms: uvms-rt with yaml-cpp ${yaml-cpp_VERSION} (${yaml-cpp_DIR})")
  else()
    message(STATUS "uvms: yaml-cpp not found (install libyaml-cpp-dev or cmeel-yaml-cpp); "
                   "uvms-rt is built without YAML scenario files")
  endif()

  install(TARGETS uvms-rt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT apps)

  # pip install .: scikit-build-core installs the component `scripts` (pyproject
  # install.components) into the environment's scripts directory, beside the `uvms` command.
  # The shared yaml-cpp of cmeel-yaml-cpp (a runtime dependency) sits at
  # <prefix>/lib/pythonX.Y/site-packages/cmeel.prefix/lib, the executable at <prefix>/bin.
  if(SKBUILD)
    find_package(Python COMPONENTS Interpreter REQUIRED)
    set(_uvms_pyver "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}")
    set_target_properties(uvms-rt PROPERTIES INSTALL_RPATH
      "$ORIGIN/../lib/python${_uvms_pyver}/site-packages/cmeel.prefix/lib")
    install(TARGETS uvms-rt RUNTIME DESTINATION "${SKBUILD_SCRIPTS_DIR}" COMPONENT scripts)
  endif()

  # Its tests (real time at 1 kHz, logs equal to the lockstep and Python runs, the spin window,
  # faults, UDP, signals) are in tests/python/test_rt.py, run by pytest on the installed uvms-rt.
else()
  message(STATUS "uvms: cpp/apps/uvms_rt.cpp does not exist yet; uvms-rt not built")
endif()
