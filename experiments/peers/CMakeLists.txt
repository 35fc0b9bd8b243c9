# fmpc_peers: MuJoCo and DART behind experiments/include/fmpc/experiments/dynamics_peers.hpp.
# The only project library that sees their headers and link flags (docs/rigid_body.md); each peer
# compiles to a stub that reports "not found" when its package is missing.
add_library(fmpc_peers STATIC mujoco_peer.cpp dart_peer.cpp)
target_include_directories(fmpc_peers PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fmpc_peers PUBLIC fmpc_dynamics Eigen3::Eigen)
target_compile_definitions(fmpc_peers PRIVATE FMPC_ROBOTS_DIR="${CMAKE_SOURCE_DIR}/data/robots")
if(TARGET mujoco::mujoco)
  target_link_libraries(fmpc_peers PRIVATE mujoco::mujoco)
  target_compile_definitions(fmpc_peers PRIVATE FMPC_HAVE_MUJOCO)
endif()
if(DART_FOUND AND TARGET dart-utils-urdf)
  # Link the imported targets only (never dart.pc, which adds -std=c++11); no -march=native here.
  target_link_libraries(fmpc_peers PRIVATE dart dart-utils-urdf)
  target_compile_definitions(fmpc_peers PRIVATE FMPC_HAVE_DART)
endif()
fmpc_project_target(fmpc_peers)
