# libFuzzer targets of the file readers (the `fuzz` preset: clang with
# -fsanitize=fuzzer-no-link,address,undefined everywhere, -fsanitize=fuzzer here). Each has
# a seed corpus in corpus/<name>/; scripts/fuzz.sh runs them all.

function(kart_add_fuzzer name source)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

kart_add_fuzzer(track_csv_fuzz track_csv_fuzz.cpp DEPS kart_tracks)
kart_add_fuzzer(gp_model_fuzz gp_model_fuzz.cpp DEPS kart_models)
if(TARGET kart_sim)
  kart_add_fuzzer(command_csv_fuzz command_csv_fuzz.cpp DEPS kart_sim)
endif()
if(TARGET kart_experiments)
  kart_add_fuzzer(dataset_csv_fuzz dataset_csv_fuzz.cpp DEPS kart_experiments)
  kart_add_fuzzer(race_yaml_fuzz race_yaml_fuzz.cpp DEPS kart_experiments)
endif()
