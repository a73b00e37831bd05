# kart: the command line (collect, train, race, render, report, campaign, track).
add_executable(kart main.cpp track_commands.cpp)
target_link_libraries(kart PRIVATE kart_tracks CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(kart PRIVATE ${PROJECT_SOURCE_DIR})
kart_set_warnings(kart)
