# The GoogleTest suite mirrors the source tree: tests/<folder>/<file>_test.cpp tests
# <folder>/<file>.cpp. Each test file is one executable, registered with CTest.

include(GoogleTest)

# Where tests find the project's own data (tracks/) and ../shared (which may be absent).
set(KART_TEST_DEFINES
  KART_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KART_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# kart_add_test(<name> <source> DEPS ...): one test executable.
function(kart_add_test name source)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} kart_test_util GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE ${KART_TEST_DEFINES})
  kart_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_library(kart_test_util INTERFACE)
target_include_directories(kart_test_util INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(kart_test_util INTERFACE Eigen3::Eigen GTest::gtest)

kart_add_test(common_csv_test common/csv_test.cpp DEPS kart_common)
kart_add_test(common_config_test common/config_test.cpp DEPS kart_common)
kart_add_test(common_atomic_file_test common/atomic_file_test.cpp DEPS kart_common)
kart_add_test(common_output_directory_test common/output_directory_test.cpp DEPS kart_common)
kart_add_test(tracks_closed_curve_test tracks/closed_curve_test.cpp DEPS kart_tracks)
kart_add_test(tracks_track_test tracks/track_test.cpp DEPS kart_tracks)
kart_add_test(tracks_min_curvature_test tracks/min_curvature_test.cpp DEPS kart_tracks)
kart_add_test(tracks_track_files_test tracks/track_files_test.cpp DEPS kart_tracks)
kart_add_test(models_kart_params_test models/kart_params_test.cpp DEPS kart_models)
kart_add_test(models_nominal_model_test models/nominal_model_test.cpp DEPS kart_models)
kart_add_test(models_spatial_dynamics_test models/spatial_dynamics_test.cpp DEPS kart_models)
kart_add_test(models_gaussian_process_test models/gaussian_process_test.cpp DEPS kart_models)
kart_add_test(models_local_gp_test models/local_gp_test.cpp DEPS kart_models)
kart_add_test(models_gp_model_file_test models/gp_model_file_test.cpp DEPS kart_models)
kart_add_test(models_rts_smoother_test models/rts_smoother_test.cpp DEPS kart_models)
kart_add_test(models_causal_targets_test models/causal_targets_test.cpp DEPS kart_models)
kart_add_test(models_rear_grip_estimate_test models/rear_grip_estimate_test.cpp DEPS kart_models)
kart_add_test(models_online_gp_test models/online_gp_test.cpp
              DEPS kart_models kart_allocation_counter)
kart_add_test(controller_vehicle_interface_test controller/vehicle_interface_test.cpp
              DEPS kart_controller)
kart_add_test(controller_ocp_test controller/ocp_test.cpp DEPS kart_controller)
kart_add_test(controller_costs_rear_grip_test controller/costs/rear_grip_test.cpp
              DEPS kart_controller)
kart_add_test(controller_costs_cost_terms_test controller/costs/cost_terms_test.cpp
              DEPS kart_controller)
kart_add_test(controller_nmpc_test controller/nmpc_test.cpp DEPS kart_controller)
kart_add_test(controller_controller_stack_test controller/controller_stack_test.cpp DEPS kart_controller kart_tracks)
# Counts the program's heap allocations (replaces malloc): for the real-time path's tests.
add_library(kart_allocation_counter STATIC test_util/allocation_counter.cpp)
target_include_directories(kart_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})
kart_add_test(controller_riccati_test controller/riccati_test.cpp
              DEPS kart_controller kart_allocation_counter)
kart_add_test(controller_structured_qp_test controller/structured_qp_test.cpp
              DEPS kart_controller kart_allocation_counter)
kart_add_test(controller_hardware_safety_supervisor_test
              controller/hardware/safety_supervisor_test.cpp DEPS kart_hardware)
kart_add_test(controller_hardware_dataset_recorder_test
              controller/hardware/dataset_recorder_test.cpp DEPS kart_hardware)
kart_add_test(controller_rti_solver_test controller/rti_solver_test.cpp
              DEPS kart_controller kart_allocation_counter)
kart_add_test(controller_gp_interval_models_test controller/gp_interval_models_test.cpp
              DEPS kart_controller)
kart_add_test(controller_online_learner_test controller/online_learner_test.cpp
              DEPS kart_controller kart_allocation_counter)

if(KART_HAVE_OSMESA)
  kart_add_test(render_scene_test render/scene_test.cpp DEPS kart_render PkgConfig::STB)
endif()

if(KART_HAVE_BULLET)
  kart_add_test(sim_tyre_test sim/tyre_test.cpp DEPS kart_sim)
  kart_add_test(sim_sim_config_test sim/sim_config_test.cpp DEPS kart_sim)
  kart_add_test(sim_mismatch_schedule_test sim/mismatch_schedule_test.cpp DEPS kart_sim)
  kart_add_test(sim_kart_plant_test sim/kart_plant_test.cpp DEPS kart_sim)
  kart_add_test(sim_plant_invariants_test sim/plant_invariants_test.cpp DEPS kart_sim)
  kart_add_test(sim_sim_vehicle_test sim/sim_vehicle_test.cpp DEPS kart_sim)
  kart_add_test(controller_hardware_supervised_loop_test
                controller/hardware/supervised_loop_test.cpp DEPS kart_hardware kart_sim)
  if(KART_BUILD_CLI)
    kart_add_test(experiments_race_test experiments/race_test.cpp DEPS kart_experiments)
    kart_add_test(experiments_campaign_test experiments/campaign_test.cpp DEPS kart_experiments)
  endif()
endif()

# kart_add_cli_test(<name> <script>): an end-to-end test of the kart command line.
function(kart_add_cli_test name script)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -E env KART=$<TARGET_FILE:kart>
                   KART_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/${script})
  set_tests_properties(${name} PROPERTIES TIMEOUT 900)
endfunction()

if(KART_BUILD_CLI)
  kart_add_cli_test(cli_track_commands track_commands_test.sh)
  kart_add_cli_test(cli_bad_input bad_input_test.sh)
  if(KART_HAVE_BULLET)
    kart_add_cli_test(cli_sim_command sim_command_test.sh)
    kart_add_cli_test(cli_race_command race_command_test.sh)
    kart_add_cli_test(cli_outputs outputs_test.sh)
    kart_add_cli_test(cli_kills kill_test.sh)
    kart_add_cli_test(cli_collect_command collect_command_test.sh)
    kart_add_cli_test(cli_gp_commands gp_commands_test.sh)
    kart_add_cli_test(cli_lbnmpc lbnmpc_test.sh)
    kart_add_cli_test(cli_report_command report_command_test.sh)
    kart_add_cli_test(cli_campaign_command campaign_command_test.sh)
    kart_add_cli_test(cli_learn_command learn_command_test.sh)
    # Starts its own one-node Slurm cluster (skipped where it cannot).
    kart_add_cli_test(cli_slurm_campaign slurm_campaign_test.sh)
    set_tests_properties(cli_slurm_campaign PROPERTIES RUN_SERIAL ON)
    if(KART_HAVE_OSMESA)
      kart_add_cli_test(cli_render_command render_command_test.sh)
    endif()
  endif()
endif()

# The deployed kart_node against the simulator's node through a real roscore.
if(KART_HAVE_ROS AND KART_HAVE_BULLET)
  add_test(NAME ros_kart_node
           COMMAND ${CMAKE_COMMAND} -E env KART_NODE=$<TARGET_FILE:kart_node>
                   KART_SIM_NODE=$<TARGET_FILE:kart_sim_node> KART_CLI=$<TARGET_FILE:kart>
                   KART_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/controller/hardware/ros_test.sh)
  set_tests_properties(ros_kart_node PROPERTIES TIMEOUT 600 RUN_SERIAL ON)
endif()

if(KART_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
