# A separate project that uses an installed FootstepMPC:
#
#   cmake --install build --prefix /tmp/fmpc
#   cmake -S examples/cmake_consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=/tmp/fmpc
#   cmake --build /tmp/consumer && /tmp/consumer/consumer
cmake_minimum_required(VERSION 3.20)
project(FootstepMPCConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(FootstepMPC 0.1 REQUIRED)

add_executable(consumer main.cpp)
# FootstepMPC::mpc brings miqp, dynamics and reachability (and their own dependencies) with it.
target_link_libraries(consumer PRIVATE FootstepMPC::miqp FootstepMPC::mpc)
target_compile_definitions(consumer PRIVATE FMPC_DATA_DIR="${FootstepMPC_DATA_DIR}")
