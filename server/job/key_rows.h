// The rows' reader, internal to server/job: a table's plain keys read, each checked as its row's
// type and bound say, into its member; what the rows leave to a section's own code (custom keys)
// that code reads where the row stands. (The writer of the resolved job is job_writer.cc.)
#pragma once

#include <array>
#include <functional>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "server/job/job_keys.h"
#include "server/job/validator.h"

namespace boomsim::server {

// Reads a custom key of the table being read.
using CustomReader = std::function<void(const JobKey&)>;

// The `kind` row of `section` (the key that says which rows apply), read before the others.
void read_kind(Validator& v, const toml::table& t, std::string_view section,
               const KeyTargets& targets);

// Table `t` at `path` of `section` (a "vehicle" at "controller.model"), of `kind`: its unknown
// keys reported, then each row that `kind` takes, by (read_rank, row): a plain key into its
// member among `targets`, a custom one by `custom` (none: read elsewhere), an inline table's
// rows in turn.
void read_table(Validator& v, const toml::table& t, std::string_view path, std::string_view section,
                std::string_view kind, const KeyTargets& targets, const CustomReader& custom = {});

// "1.5", "an array of 3", "a string": what a node holds, for "got ..." messages.
std::string describe_node(const toml::node& node);

// A number for both joints (or booms), or an array of two: damping = 0.02, torque_limit = [a, b].
void number_pair(Validator& v, const toml::table& t, std::string_view path, std::string_view name,
                 std::array<double, 2>& out, Bound bound, std::string_view what,
                 std::string_view pair);

}  // namespace boomsim::server
