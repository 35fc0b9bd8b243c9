file(GLOB FMPC_MIQP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fmpc_miqp ${FMPC_MIQP_SOURCES})
add_library(fmpc::miqp ALIAS fmpc_miqp)
target_include_directories(fmpc_miqp PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fmpc_miqp PUBLIC Eigen3::Eigen PRIVATE fmpc_suitesparse ZLIB::ZLIB PkgConfig::IPOPT PkgConfig::BONMIN)
fmpc_project_target(fmpc_miqp)
