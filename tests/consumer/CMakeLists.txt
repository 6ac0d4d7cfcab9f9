# Install test (after Sophus): configure against an installed uvms, nothing from the source tree.
cmake_minimum_required(VERSION 3.21)
project(uvms_consumer LANGUAGES CXX)

find_package(uvms CONFIG REQUIRED)
message(STATUS "uvms_consumer: uvms ${uvms_VERSION} from ${uvms_DIR}")

add_executable(uvms_consumer main.cpp)
target_link_libraries(uvms_consumer PRIVATE uvms::uvms)
