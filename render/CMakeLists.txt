# kart_render: the OSMesa off-screen renderer of race runs (scene, cameras, HUD, PNG and
# video output). Reads logs and tracks; knows nothing of solvers.
kart_add_library(kart_render
  SOURCES offscreen_context.cpp mesh.cpp scene.cpp hud.cpp run_data.cpp frame_output.cpp
          lap_renderer.cpp stb_implementation.cpp
  DEPS kart_models kart_tracks kart_common
  PRIVATE_DEPS PkgConfig::OSMESA PkgConfig::STB nlohmann_json::nlohmann_json)
# The stb headers are third-party code: no warnings of ours on their implementation.
set_source_files_properties(stb_implementation.cpp PROPERTIES COMPILE_OPTIONS "-w")
