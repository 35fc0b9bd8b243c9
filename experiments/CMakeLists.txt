# Sources by role (docs/architecture.md, "experiments/"): cli/ (the fmpc commands), config/
# (YAML readers), runs/ (closed-loop and single runs), sweep/ (the sweep engine), bench/ (the
# `fmpc bench` tables). The headers stay in one public folder, include/fmpc/experiments/.
file(GLOB_RECURSE FMPC_EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER FMPC_EXPERIMENTS_SOURCES EXCLUDE REGEX ".*/cli/main\\.cpp$")
add_library(fmpc_experiments ${FMPC_EXPERIMENTS_SOURCES})
target_include_directories(fmpc_experiments PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Headers internal to the library (src/runs/wbc_sensing.hpp, ...) are included by their path
# under src/.
target_include_directories(fmpc_experiments PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fmpc_experiments PUBLIC fmpc_miqp fmpc_dynamics fmpc_reachability
                                              fmpc_sim fmpc_mpc fmpc_wbc
                                              nlohmann_json::nlohmann_json yaml-cpp)
# The commands that draw figures run plot scripts (and read data/) from the source tree; they
# find it through scripts_dir() (process.hpp).
set_property(SOURCE src/cli/process.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             FMPC_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")
fmpc_project_target(fmpc_experiments)
# MuJoCo and DART live in their own library (experiments/peers/).
add_subdirectory(peers)
target_link_libraries(fmpc_experiments PUBLIC fmpc_peers)

add_executable(fmpc src/cli/main.cpp)
target_link_libraries(fmpc PRIVATE fmpc_experiments)
fmpc_project_target(fmpc)

if(FMPC_BUILD_BENCHMARKS)
  file(GLOB FMPC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${FMPC_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE fmpc_miqp benchmark::benchmark)
    if(name STREQUAL "bench_wbc")
      # The walk `fmpc bench wbc` times (src/bench/wbc_walk.hpp, compiled into fmpc_experiments):
      # both benchmarks replay the same recorder and controller stack.
      target_link_libraries(${name} PRIVATE fmpc_experiments)
      target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
      target_compile_definitions(${name} PRIVATE FMPC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    endif()
    fmpc_project_target(${name})
  endforeach()
endif()
