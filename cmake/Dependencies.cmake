# Every third-party dependency comes from a Debian package (see scripts/setup.sh).
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(BONMIN REQUIRED IMPORTED_TARGET bonmin)
find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
# CGAL warns unless a build type is set (set above); header-only with GMP/MPFR.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)
find_package(NLopt REQUIRED)
# urdfdom (the rigid-body model's URDF reader) through pkg-config.
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
# Peer engines for the rigid-body cross-validation and `fmpc bench dynamics` (optional: the peer
# library compiles stubs and the tests skip without them).
find_package(mujoco QUIET)
find_package(DART 6.12 QUIET COMPONENTS utils-urdf CONFIG)

# SuiteSparse ships no CMake config on Debian 12: headers in /usr/include/suitesparse.
find_path(SUITESPARSE_INCLUDE_DIR amd.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(LDL_LIBRARY ldl REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(fmpc_suitesparse INTERFACE)
target_include_directories(fmpc_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(fmpc_suitesparse INTERFACE ${LDL_LIBRARY} ${AMD_LIBRARY} ${CHOLMOD_LIBRARY}
                                                 ${SUITESPARSECONFIG_LIBRARY})

if(FMPC_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(FMPC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
