file(GLOB FMPC_REACHABILITY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fmpc_reachability ${FMPC_REACHABILITY_SOURCES})
add_library(fmpc::reachability ALIAS fmpc_reachability)
target_include_directories(fmpc_reachability PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fmpc_reachability PUBLIC fmpc_miqp Eigen3::Eigen PRIVATE CGAL::CGAL)
# dynamics/ is added only once it has sources (top-level CMakeLists.txt); the geometry here is
# self-contained, so the link is made only when the target exists.
if(TARGET fmpc_dynamics)
  target_link_libraries(fmpc_reachability PUBLIC fmpc_dynamics)
endif()
fmpc_project_target(fmpc_reachability)
