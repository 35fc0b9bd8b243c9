cmake_minimum_required(VERSION 3.20)
project(FootstepMPC VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FMPC_WERROR "Treat warnings as errors on project code" ON)
option(FMPC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FMPC_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(FMPC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FMPC_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(cmake/Dependencies.cmake)
include(cmake/ProjectOptions.cmake)

# A folder's library is added once the folder has sources.
foreach(folder miqp dynamics reachability sim mpc wbc)
  file(GLOB _srcs ${CMAKE_SOURCE_DIR}/${folder}/src/*.cpp)
  if(_srcs)
    add_subdirectory(${folder})
  endif()
endforeach()
add_subdirectory(experiments)

if(FMPC_BUILD_TESTS OR FMPC_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
