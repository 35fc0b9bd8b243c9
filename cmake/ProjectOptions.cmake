# Warnings, sanitizers and fuzzing flags for the project's own targets.
add_library(fmpc_options INTERFACE)
target_compile_options(fmpc_options INTERFACE -Wall -Wextra -Wpedantic)
if(FMPC_WERROR)
  target_compile_options(fmpc_options INTERFACE -Werror)
endif()
if(FMPC_SANITIZE)
  target_compile_options(fmpc_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                -fno-sanitize-recover=undefined)
  target_link_options(fmpc_options INTERFACE -fsanitize=address,undefined)
endif()
if(FMPC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FMPC_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Instrument every project target for coverage; the fuzz targets add -fsanitize=fuzzer at link time.
  target_compile_options(fmpc_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined)
  target_link_options(fmpc_options INTERFACE -fsanitize=address,undefined)
endif()

# fmpc_add_library(NAME SOURCES... DEPS ...): one library per folder.
function(fmpc_project_target target)
  # Build-only: the warning flags never reach the exported targets.
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:fmpc_options>)
endfunction()
