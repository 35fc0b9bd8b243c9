file(GLOB FMPC_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fmpc_sim ${FMPC_SIM_SOURCES})
add_library(fmpc::sim ALIAS fmpc_sim)
target_include_directories(fmpc_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fmpc_sim PUBLIC fmpc_dynamics fmpc_reachability Eigen3::Eigen
                               PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial
                                       SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense)
fmpc_project_target(fmpc_sim)
