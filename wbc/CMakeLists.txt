file(GLOB FMPC_WBC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fmpc_wbc ${FMPC_WBC_SOURCES})
add_library(fmpc::wbc ALIAS fmpc_wbc)
target_include_directories(fmpc_wbc PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fmpc_wbc PUBLIC fmpc_miqp fmpc_dynamics fmpc_reachability Eigen3::Eigen
                               PRIVATE NLopt::nlopt)
fmpc_project_target(fmpc_wbc)
