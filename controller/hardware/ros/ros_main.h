#pragma once
// The main() of our ROS nodes (kart_node, kart_sim_node): ros::init, `--config FILE` read
// into the node's config struct, then the node. Bad input is one line on stderr and exit
// status 2; any other failure exit status 1.

#include <ros/ros.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {

/// Runs `run(config, config_path)` for the node `name` (its ROS name and the prefix of its
/// messages); `run` returns the exit status.
template <class Config, class Run>
int rosNodeMain(int argc, char** argv, const std::string& name, const std::string& description,
                const Run& run) {
  // Line by line even into a file or a pipe, so that a log shows the node's progress live.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  try {
    ros::init(argc, argv, name);
    CLI::App app{description};
    std::string config_path;
    app.add_option("--config", config_path, "node config YAML (docs/hardware.md)")->required();
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    Config config;
    loadConfigFile(config_path, config);
    return run(config, config_path);
  } catch (const InputError& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": failed: " << e.what() << "\n";
    return 1;
  } catch (...) {
    return 1;
  }
}

}  // namespace kart
