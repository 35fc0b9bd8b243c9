# One test executable per file, so a suite can be built and run on its own.
if(FMPC_BUILD_TESTS)
  include(GoogleTest)
  file(GLOB_RECURSE FMPC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/miqp/*_test.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/experiments/*_test.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/dynamics/*_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/reachability/*_test.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/mpc/*_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/wbc/*_test.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/sim/*_test.cpp)
  foreach(src ${FMPC_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    get_filename_component(dir ${src} DIRECTORY)
    get_filename_component(folder ${dir} NAME)
    set(target test_${folder}_${name})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE fmpc_experiments GTest::gtest GTest::gtest_main PkgConfig::IPOPT)
    if(TARGET fmpc_${folder})
      target_link_libraries(${target} PRIVATE fmpc_${folder})
    endif()
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE FMPC_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
                                                 FMPC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                 FMPC_BINARY_DIR="${CMAKE_BINARY_DIR}")
    fmpc_project_target(${target})
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endforeach()
endif()
if(FMPC_FUZZ)
  file(GLOB FMPC_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/*.cpp)
  foreach(src ${FMPC_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE fmpc_miqp)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    fmpc_project_target(${name})
  endforeach()
endif()

# Tests that drive whole programs from scripts (shell and pytest).
if(FMPC_BUILD_TESTS)
  # Sweeps on cluster engines: GNU parallel and a single-node Slurm (tests/cluster/).
  foreach(engine parallel slurm)
    add_test(NAME cluster_${engine}_sweep
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster/${engine}_sweep_test.sh
                     $<TARGET_FILE:fmpc> ${CMAKE_SOURCE_DIR})
    set_tests_properties(cluster_${engine}_sweep PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  endforeach()
  # The installed package: cmake --install into a temporary prefix, the example consumer
  # project built and run against it, the installed Python module imported.
  if(TARGET fmpc_python_core)
    set(FMPC_PACKAGE_TEST_PYTHON python)
  else()
    set(FMPC_PACKAGE_TEST_PYTHON no-python)
  endif()
  add_test(NAME package_install_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/install_consumer_test.sh
                   ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${FMPC_PACKAGE_TEST_PYTHON})
  set_tests_properties(package_install_consumer PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
  if(TARGET fmpc_python_core)
    # The shared data (HS21): FMPC_SHARED_DIR from the configure environment, as for the
    # GoogleTest suites' default, else next to the source tree.
    if(DEFINED ENV{FMPC_SHARED_DIR})
      set(FMPC_PYTEST_SHARED_DIR $ENV{FMPC_SHARED_DIR})
    else()
      set(FMPC_PYTEST_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared)
    endif()
    # The pytest suite of the Python module against the build tree.
    add_test(NAME python_pytest
             COMMAND ${FMPC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python_pytest PROPERTIES
      TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FMPC_BINARY=$<TARGET_FILE:fmpc>;FMPC_SOURCE_DIR=${CMAKE_SOURCE_DIR};FMPC_SHARED_DIR=${FMPC_PYTEST_SHARED_DIR}")
    # The Python examples run as documented (figures into the build tree).
    file(GLOB FMPC_PYTHON_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/python/*.py)
    foreach(example ${FMPC_PYTHON_EXAMPLES})
      get_filename_component(name ${example} NAME_WE)
      add_test(NAME python_example_${name}
               COMMAND ${FMPC_PYTHON_EXECUTABLE} ${example} --out ${CMAKE_BINARY_DIR}/examples/${name})
      set_tests_properties(python_example_${name} PROPERTIES TIMEOUT 600
        ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MPLBACKEND=Agg")
    endforeach()
  endif()
endif()
