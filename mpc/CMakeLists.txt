file(GLOB FMPC_MPC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fmpc_mpc ${FMPC_MPC_SOURCES})
add_library(fmpc::mpc ALIAS fmpc_mpc)
target_include_directories(fmpc_mpc PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fmpc_mpc PUBLIC fmpc_miqp fmpc_dynamics fmpc_reachability Eigen3::Eigen
                               PRIVATE PkgConfig::IPOPT)  # polish.cpp: exact-rotation TNLP
fmpc_project_target(fmpc_mpc)
