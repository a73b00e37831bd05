# Google Benchmark programs: speed is measured here, never in timed tests. Run them with
# build/release/tests/bench/<name> (see docs/benchmarks.md).

function(kart_add_benchmark name source)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE KART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  kart_set_warnings(${name})
endfunction()

kart_add_benchmark(frenet_bench frenet_bench.cpp DEPS kart_tracks)
kart_add_benchmark(gp_bench gp_bench.cpp DEPS kart_models)
if(KART_HAVE_BULLET)
  kart_add_benchmark(sim_bench sim_bench.cpp DEPS kart_sim PkgConfig::BULLET64)
  kart_add_benchmark(nmpc_bench nmpc_bench.cpp DEPS kart_experiments)
  if(KART_HAVE_OSMESA)
    kart_add_benchmark(render_bench render_bench.cpp DEPS kart_render kart_experiments)
  endif()
endif()
