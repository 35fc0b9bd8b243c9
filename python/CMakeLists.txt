# The Python module footstep_mpc: a pybind11 extension (footstep_mpc._core) and a small Python
# package around it, built for Debian's /usr/bin/python3 (numpy, scipy, pandas, pytest there).
# The build tree's python/ folder is importable (PYTHONPATH=build/python); `cmake --install`
# puts the package into lib/python3.X/dist-packages of the prefix.
set(FMPC_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
set(Python3_EXECUTABLE ${FMPC_PYTHON_EXECUTABLE})
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

# The static folder libraries are linked into the extension (a shared object): position
# independent code for them (the executables keep their default flags).
foreach(lib fmpc_miqp fmpc_dynamics fmpc_reachability fmpc_sim fmpc_mpc fmpc_wbc fmpc_experiments
            fmpc_peers)
  if(TARGET ${lib})
    set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endforeach()

set(FMPC_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python/footstep_mpc)
# NO_EXTRAS: no link-time optimization (the static libraries are not LTO objects) and no strip.
pybind11_add_module(fmpc_python_core MODULE NO_EXTRAS src/module.cpp src/qp.cpp src/experiments_facade.cpp)
set_target_properties(fmpc_python_core PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY
                                                  ${FMPC_PYTHON_BUILD_DIR})
# solve_qp / solve_file need only the optimization core; plan / simulate / sweep go through the
# experiments library, behind experiments_facade.cpp alone.
target_link_libraries(fmpc_python_core PRIVATE fmpc_miqp fmpc_experiments)
target_include_directories(fmpc_python_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
fmpc_project_target(fmpc_python_core)

# The pure-Python part is copied next to the extension so the build tree is importable.
file(GLOB FMPC_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/footstep_mpc/*.py)
foreach(py ${FMPC_PYTHON_SOURCES})
  get_filename_component(name ${py} NAME)
  configure_file(${py} ${FMPC_PYTHON_BUILD_DIR}/${name} COPYONLY)
endforeach()

set(FMPC_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE STRING "Install folder of the footstep_mpc package, relative to the prefix")
install(TARGETS fmpc_python_core LIBRARY DESTINATION ${FMPC_PYTHON_INSTALL_DIR}/footstep_mpc)
install(FILES ${FMPC_PYTHON_SOURCES} DESTINATION ${FMPC_PYTHON_INSTALL_DIR}/footstep_mpc)
