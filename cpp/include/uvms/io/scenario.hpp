#pragma once
/// @file
/// Scenario files, both ways: load_scenario_file() (io/scenario_reader.hpp, with `base:`
/// resolution) and scenario_to_yaml() / dump_scenario_file() (io/scenario_writer.hpp). The keys
/// are the field tables beside each configuration struct (uvms/fields.hpp).

#include "uvms/io/scenario_reader.hpp"
#include "uvms/io/scenario_writer.hpp"
