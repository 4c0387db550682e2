// A study's variants: variant i's values (grid axes, the last fastest, then the random draws) and
// its job text, the base job with the overrides and the values, parsed by the job parser.
#include "server/study/study.h"

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>

namespace boomsim::server {
namespace {

void merge(toml::table& into, const toml::table& from) {
  for (const auto& [key, node] : from) {
    toml::node* there = into.get(key.str());
    if (there && there->is_table() && node.is_table()) {
      merge(*there->as_table(), *node.as_table());
    } else {
      into.insert_or_assign(key.str(), node);
    }
  }
}

void set_path(toml::table& t, std::string_view dotted, double value) {
  const std::size_t dot = dotted.find('.');
  const std::string head(dotted.substr(0, dot));
  if (dot == std::string_view::npos) {
    if (std::abs(value) < 9e15 && value == std::floor(value))
      t.insert_or_assign(head, static_cast<std::int64_t>(value));
    else
      t.insert_or_assign(head, value);
    return;
  }
  toml::node* next = t.get(head);
  if (!next || !next->is_table()) {
    t.insert_or_assign(head, toml::table{});
    next = t.get(head);
  }
  set_path(*next->as_table(), dotted.substr(dot + 1), value);
}

}  // namespace

std::size_t Study::variant_count() const {
  std::size_t n = samples > 0 ? static_cast<std::size_t>(samples) : 1;
  for (const GridAxis& a : grid) n *= a.values.size();
  return n;
}

std::vector<std::pair<std::string, double>> Study::values(std::size_t i) const {
  const std::size_t per_point = samples > 0 ? static_cast<std::size_t>(samples) : 1;
  std::size_t point = i / per_point;
  const std::size_t sample = i % per_point;
  std::vector<std::pair<std::string, double>> out(grid.size());
  for (std::size_t k = grid.size(); k-- > 0;) {
    out[k] = {grid[k].key, grid[k].values[point % grid[k].values.size()]};
    point /= grid[k].values.size();
  }
  for (std::size_t d = 0; d < random.size(); ++d) out.push_back({random[d].key, draws[d][sample]});
  return out;
}

std::string Study::variant_text(std::size_t i) const {
  toml::table job = toml::parse(base_text);
  merge(job, overrides);
  for (const auto& [key, value] : values(i)) set_path(job, key, value);
  std::ostringstream out;
  out << job << "\n";
  return out.str();
}

JobContext study_job_context(const Study& study) {
  JobContext context{{}, study.plugin_dirs};
  if (study.base_source != default_job_source())
    context.folder = std::filesystem::absolute(study.base_source).parent_path();
  return context;
}

tl::expected<Job, JobError> variant_job(const Study& study, std::size_t i) {
  return parse_job(study.variant_text(i), "variant " + std::to_string(i), study_job_context(study));
}

}  // namespace boomsim::server
