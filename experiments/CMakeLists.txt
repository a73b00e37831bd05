# kart: the command line (collect, train, race, learn, render, report, campaign, track, sim).
# kart_compare: reading and comparing run summaries (built always, like `kart compare`).
# kart_experiments: what the commands run (races, experiments, campaigns), shared with the
# tests.
kart_add_library(kart_compare SOURCES compare.cpp DEPS kart_common nlohmann_json::nlohmann_json)
add_executable(kart main.cpp command_line.cpp track_commands.cpp compare_commands.cpp report_commands.cpp)
target_compile_definitions(kart PRIVATE
  KART_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/experiments/report/report.py")
target_link_libraries(kart PRIVATE kart_compare kart_tracks kart_common CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(kart PRIVATE ${PROJECT_SOURCE_DIR})
kart_set_warnings(kart)
if(KART_HAVE_BULLET)
  kart_add_library(kart_experiments
    SOURCES race.cpp collect.cpp train.cpp learn.cpp experiment.cpp campaign.cpp local_campaign.cpp
            slurm_campaign.cpp
    DEPS kart_compare kart_sim kart_controller kart_models kart_tracks kart_common
    PRIVATE_DEPS nlohmann_json::nlohmann_json)
  target_sources(kart PRIVATE sim_commands.cpp race_commands.cpp collect_commands.cpp
                              gp_commands.cpp campaign_commands.cpp learn_commands.cpp)
  target_compile_definitions(kart PRIVATE
    KART_CAMPAIGN_SCRIPT="${PROJECT_SOURCE_DIR}/experiments/report/campaign.py"
    KART_LEARNING_SCRIPT="${PROJECT_SOURCE_DIR}/experiments/report/learning.py")
  target_link_libraries(kart PRIVATE kart_experiments kart_sim)
  target_compile_definitions(kart PRIVATE KART_HAVE_SIM)
endif()
if(KART_HAVE_OSMESA)
  target_sources(kart PRIVATE render_commands.cpp)
  target_link_libraries(kart PRIVATE kart_render)
  target_compile_definitions(kart PRIVATE KART_HAVE_RENDER)
endif()
