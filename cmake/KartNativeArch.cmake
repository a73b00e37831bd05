# KART_NATIVE_ARCH: compile for the CPU of the machine that builds (the controller's
# computer builds its own). -march=native resolved here to the explicit flags it stands for,
# so that ccache, which keys on the command line, never hands one CPU's objects to another
# (ccache issue 824). With AVX2/AVX-512 and FMA, Eigen's fixed-size products and exp run on
# wider vectors: the LbNMPC's step -15 to -20 % (tests/bench/nmpc_bench, side by side).
# AVX-512 stays off: Eigen's 8-wide packets do not fit the OCP's 9 x 9 matrices better than
# AVX2's 4-wide ones, and GCC 12 warns inside its own avx512fintrin.h (maybe-uninitialized)
# on Eigen's code. With AVX, GCC 12 takes Eigen's 4-wide loads of 3-vectors (Vector3d) for
# reads past the array (-Warray-bounds, a false positive: Eigen masks them), so that
# warning is off in this configuration.
option(KART_NATIVE_ARCH "Compile for this machine's CPU (-march=native, resolved)" ON)
if(KART_NATIVE_ARCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  execute_process(
    COMMAND ${CMAKE_CXX_COMPILER} -march=native -E -v -x c++ /dev/null
    OUTPUT_QUIET
    ERROR_VARIABLE kart_native_driver
    RESULT_VARIABLE kart_native_status)
  string(REGEX MATCH " -march=[^\n]* -mtune=[^ \n]+" kart_native_flags "${kart_native_driver}")
  if(kart_native_status EQUAL 0 AND kart_native_flags)
    string(REPLACE "--param " "--param=" kart_native_flags "${kart_native_flags}")
    separate_arguments(kart_native_flags UNIX_COMMAND "${kart_native_flags}")
    add_compile_options(${kart_native_flags} -mno-avx512f -Wno-array-bounds)
    list(GET kart_native_flags 0 kart_native_arch)
    message(STATUS "kart: native CPU flags (${kart_native_arch} ...)")
  else()
    message(WARNING "kart: could not resolve -march=native; building for the generic CPU")
  endif()
endif()
