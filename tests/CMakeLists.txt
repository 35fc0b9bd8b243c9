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
