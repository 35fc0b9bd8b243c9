file(GLOB FMPC_DYNAMICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fmpc_dynamics ${FMPC_DYNAMICS_SOURCES})
add_library(fmpc::dynamics ALIAS fmpc_dynamics)
target_include_directories(fmpc_dynamics PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fmpc_dynamics PUBLIC fmpc_miqp Eigen3::Eigen PRIVATE SUNDIALS::cvode
                                           SUNDIALS::nvecserial SUNDIALS::sunlinsoldense
                                           SUNDIALS::sunmatrixdense PkgConfig::URDFDOM)
fmpc_project_target(fmpc_dynamics)
