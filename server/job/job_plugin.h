// [controller] kind = "plugin": its library (relative to the job file, made absolute, hashed,
// opened and checked), its recorded SHA-256, its [controller.parameters], and the folders a
// server lets plug-ins come from. Internal to server/job.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "server/job/job.h"
#include "server/job/validator.h"
#include "sim/plugin_law.h"

namespace boomsim::server {

// controller.library and controller.sha256 of [controller] `t`: the library opened into
// `plugin` (its path absolute, its hash recorded), or a problem naming it.
void read_plugin_library(Validator& v, const toml::table& t, const JobContext& context,
                         sim::PluginSettings& plugin);
// [controller.parameters]: names to numbers, in key order.
void read_plugin_parameters(Validator& v, const toml::table& t, sim::PluginSettings& plugin);
// The plug-in's create tried with the parameters (and its state destroyed), once the library
// opened: its refusal is a problem of controller.parameters.
void try_plugin_create(Validator& v, const toml::table& t, const sim::PluginSettings& plugin);

// Why `library` may not be loaded by a server that allows plug-ins from `dirs` only (each owned
// by root or this process's user, not writable by others, and so every folder below it to the
// library, and the library itself); empty when it may.
std::string plugin_dirs_refusal(const std::filesystem::path& library,
                                const std::vector<std::filesystem::path>& dirs);

}  // namespace boomsim::server
