# Install rules and the CMake package FootstepMPC (find_package(FootstepMPC) in other projects).
#
#   cmake --install build --prefix P
#
# installs the folder libraries as FootstepMPC::<folder> (miqp, dynamics, reachability, sim, mpc,
# wbc, experiments, peers), their public headers, the fmpc binary, data/ (share/FootstepMPC/data),
# the Python module footstep_mpc (when built) and lib/cmake/FootstepMPC/ with the package config
# and version file. The libraries are static, so the package config finds every third-party
# dependency again (find_dependency / pkg-config) for the consumer's link line.
include(CMakePackageConfigHelpers)

set(FMPC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/FootstepMPC)
set(FMPC_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/FootstepMPC/data)

set(_fmpc_libraries)
foreach(folder miqp dynamics reachability sim mpc wbc experiments peers)
  if(TARGET fmpc_${folder})
    list(APPEND _fmpc_libraries fmpc_${folder})
    set_target_properties(fmpc_${folder} PROPERTIES EXPORT_NAME ${folder})
  endif()
endforeach()
# The SuiteSparse interface target (cmake/Dependencies.cmake) travels with the package: it names
# the system libraries by their absolute paths.
set_target_properties(fmpc_suitesparse PROPERTIES EXPORT_NAME suitesparse)

install(TARGETS ${_fmpc_libraries} fmpc_suitesparse EXPORT FootstepMPCTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS fmpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(folder miqp dynamics reachability sim mpc wbc experiments)
  if(IS_DIRECTORY ${CMAKE_SOURCE_DIR}/${folder}/include)
    install(DIRECTORY ${CMAKE_SOURCE_DIR}/${folder}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endforeach()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/data/ DESTINATION ${FMPC_INSTALL_DATADIR})

install(EXPORT FootstepMPCTargets NAMESPACE FootstepMPC:: DESTINATION ${FMPC_INSTALL_CMAKEDIR})

# What the package config must find again: the optional peers only when this build used them.
set(FMPC_PACKAGE_HAVE_MUJOCO OFF)
if(TARGET mujoco::mujoco)
  set(FMPC_PACKAGE_HAVE_MUJOCO ON)
endif()
set(FMPC_PACKAGE_HAVE_DART OFF)
if(DART_FOUND AND TARGET dart-utils-urdf)
  set(FMPC_PACKAGE_HAVE_DART ON)
endif()
configure_package_config_file(
  ${CMAKE_SOURCE_DIR}/cmake/FootstepMPCConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/FootstepMPCConfig.cmake
  INSTALL_DESTINATION ${FMPC_INSTALL_CMAKEDIR}
  PATH_VARS FMPC_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/FootstepMPCConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/FootstepMPCConfig.cmake
              ${CMAKE_BINARY_DIR}/cmake/FootstepMPCConfigVersion.cmake
        DESTINATION ${FMPC_INSTALL_CMAKEDIR})
