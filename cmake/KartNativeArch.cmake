# KART_NATIVE_ARCH: compile for the CPU of the machine that builds (the controller's
# computer builds its own): -march=native. ccache keys on the command line, which says
# "native" on every CPU, so a shared cache could hand one CPU's objects to another (ccache
# issue 824): the flags -march=native stands for here are resolved once and their hash goes
# on the command line as a definition. (The resolved flags themselves are GCC's; clang-tidy,
# reading compile_commands.json, knows -march=native but not all of them.) With AVX2 and
# FMA, Eigen's fixed-size products and exp run on wider vectors: the LbNMPC's step -15 to
# -20 % (tests/bench/nmpc_bench, side by side).
# AVX-512 stays off: Eigen's 8-wide packets do not fit the OCP's 9 x 9 matrices better than
# AVX2's 4-wide ones, and GCC 12 warns inside its own avx512fintrin.h (maybe-uninitialized)
# on Eigen's code. With AVX, GCC 12 reports Eigen's 4-wide loads of 3-vectors (Vector3d) as
# reads past the array (-Warray-bounds) from inside its avxintrin.h; the build without AVX
# has none, and that warning is off in this configuration.
option(KART_NATIVE_ARCH "Compile for this machine's CPU (-march=native)" ON)
if(KART_NATIVE_ARCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  execute_process(
    COMMAND ${CMAKE_CXX_COMPILER} -march=native -E -v -x c++ /dev/null
    OUTPUT_QUIET
    ERROR_VARIABLE kart_native_driver
    RESULT_VARIABLE kart_native_status)
  string(REGEX MATCH " -march=[^\n]* -mtune=[^ \n]+" kart_native_flags "${kart_native_driver}")
  if(kart_native_status EQUAL 0 AND kart_native_flags)
    string(MD5 kart_native_hash "${kart_native_flags}")
    string(REGEX MATCH "-march=[^ ]+" kart_native_arch "${kart_native_flags}")
    add_compile_options(-march=native -mno-avx512f -Wno-array-bounds)
    add_compile_definitions(KART_NATIVE_CPU=${kart_native_hash})
    message(STATUS "kart: -march=native (${kart_native_arch}, flags ${kart_native_hash})")
  else()
    message(WARNING "kart: could not resolve -march=native; building for the generic CPU")
  endif()
endif()
