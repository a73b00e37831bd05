# kart_common: input errors, CSV reading, YAML configs, JSON files, atomic file writing, output
# directories written whole, stopping on SIGINT/SIGTERM, finite differences, and the
# one place that creates Ipopt applications.
kart_add_library(kart_common
  SOURCES input_error.cpp config.cpp csv.cpp json_file.cpp atomic_file.cpp interrupt.cpp
          output_directory.cpp child_process.cpp content_hash.cpp ipopt_application.cpp
  DEPS Eigen3::Eigen PkgConfig::IPOPT yaml-cpp nlohmann_json::nlohmann_json)
