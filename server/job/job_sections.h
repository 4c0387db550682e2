// The readers of a job's scenario sections ([vehicle] to [simulation]), internal to server/job:
// they turn the text into a sim::Draft, what the job wrote, and leave the physics to sim::compile.
#pragma once

#include <cstddef>
#include <map>
#include <string>

#include <toml++/toml.h>

#include "server/job/job.h"
#include "server/job/validator.h"
#include "sim/compile.h"

namespace boomsim::server {

// Where each of compile's value problems goes among the reader's own problems: by "SECTION.KEY"
// (a waypoint, a segment time, the initial platform), how many the reader had when it had read
// that value, so that the report keeps the order of the file.
using ValueSlots = std::map<std::string, std::size_t>;

// [vehicle], [initial], [reference], [controller], [actuators], [sensors], [disturbance] and
// [simulation], each problem reported through `v`.
sim::Draft read_scenario(Validator& v, const toml::table& root, const JobContext& context,
                         ValueSlots& slots);

}  // namespace boomsim::server
