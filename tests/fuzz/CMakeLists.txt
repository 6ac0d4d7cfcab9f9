# libFuzzer target of the scenario loader. A project of its own, configured by
# scripts/fuzz.sh with clang++: cmake -S tests/fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++
cmake_minimum_required(VERSION 3.21)
project(uvms_fuzz LANGUAGES CXX)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang (got ${CMAKE_CXX_COMPILER_ID}); see scripts/fuzz.sh")
endif()

add_executable(fuzz_scenario fuzz_scenario.cpp)
target_compile_features(fuzz_scenario PRIVATE cxx_std_17)
target_include_directories(fuzz_scenario PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../../cpp/include")
target_compile_options(fuzz_scenario PRIVATE -g -O1 -fno-omit-frame-pointer
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -Wall -Wextra -Werror)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer,address,undefined)
if(TARGET yaml-cpp::yaml-cpp)
  target_link_libraries(fuzz_scenario PRIVATE Eigen3::Eigen yaml-cpp::yaml-cpp)
else()
  target_link_libraries(fuzz_scenario PRIVATE Eigen3::Eigen yaml-cpp)  # yaml-cpp 0.7 (bookworm)
endif()
