// The validator's checks and its one message format.
#include "server/job/validator.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace boomsim::server {
namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

const char* type_name(toml::node_type type) {
  switch (type) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    default:
      return "a date or time";
  }
}

void Validator::problem(const toml::source_region& where, std::string_view key,
                        std::string_view wrong, std::string_view accepted) {
  std::ostringstream out;
  out << file_ << ':' << std::max<unsigned>(where.begin.line, 1) << ':'
      << std::max<unsigned>(where.begin.column, 1) << ": " << key << ": " << wrong;
  if (!accepted.empty()) out << "; accepted: " << accepted;
  problems_.push_back(out.str());
}

std::string Validator::message() const {
  std::string out;
  for (const std::string& p : problems_) out += p + "\n";
  return out;
}

std::optional<toml::table> Validator::parse(std::string_view text) {
  try {
    return toml::parse(text, file_);
  } catch (const toml::parse_error& e) {
    problem(e.source(), "(syntax)", std::string(e.description()));
    return std::nullopt;
  }
}

void Validator::reject_unknown_keys(const toml::table& table, std::string_view path,
                                    const std::vector<std::string_view>& accepted) {
  for (const auto& [key, node] : table) {
    const std::string_view name = key.str();
    if (std::find(accepted.begin(), accepted.end(), name) != accepted.end()) continue;
    std::string wrong = "unknown key";
    std::string_view closest;
    std::size_t best = 3;
    std::string list;
    for (std::string_view a : accepted) {
      list += (list.empty() ? "" : ", ") + std::string(a);
      if (std::size_t d = edit_distance(name, a); d < best) best = d, closest = a;
    }
    if (!closest.empty()) wrong += " (did you mean '" + std::string(closest) + "'?)";
    problem(key.source(), join(path, name), wrong, "one of the keys " + list);
  }
}

bool Validator::number(const toml::table& t, std::string_view path, std::string_view key,
                       double& out, Bound bound) {
  const toml::node* node = t.get(key);
  if (!node) return true;
  std::optional<double> value;
  if (auto f = node->as_floating_point()) value = f->get();
  if (auto i = node->as_integer()) value = static_cast<double>(i->get());
  if (!value) {
    problem(node->source(), join(path, key), std::string("got ") + type_name(node->type()),
            bound.describe());
  } else if (!std::isfinite(*value) || !bound.contains(*value)) {
    problem(node->source(), join(path, key), "got " + format_number(*value), bound.describe());
  } else {
    out = *value;
    return true;
  }
  return false;
}

void Validator::integer(const toml::table& t, std::string_view path, std::string_view key,
                        long& out, long lo, long hi) {
  const toml::node* node = t.get(key);
  if (!node) return;
  const std::string accepted =
      "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  if (auto i = node->as_integer()) {
    if (i->get() >= lo && i->get() <= hi) {
      out = static_cast<long>(i->get());
      return;
    }
    problem(node->source(), join(path, key), "got " + std::to_string(i->get()), accepted);
    return;
  }
  problem(node->source(), join(path, key), std::string("got ") + type_name(node->type()), accepted);
}

void Validator::boolean(const toml::table& t, std::string_view path, std::string_view key,
                        bool& out) {
  const toml::node* node = t.get(key);
  if (!node) return;
  if (auto b = node->as_boolean()) {
    out = b->get();
    return;
  }
  problem(node->source(), join(path, key), std::string("got ") + type_name(node->type()),
          "true or false");
}

void Validator::string(const toml::table& t, std::string_view path, std::string_view key,
                       std::string& out, std::string_view accepted) {
  const toml::node* node = t.get(key);
  if (!node) return;
  if (auto s = node->as_string()) {
    out = s->get();
    return;
  }
  problem(node->source(), join(path, key), std::string("got ") + type_name(node->type()), accepted);
}

const toml::table* Validator::table(const toml::table& t, std::string_view path,
                                    std::string_view key) {
  const toml::node* node = t.get(key);
  if (!node) return nullptr;
  if (auto tab = node->as_table()) return tab;
  problem(node->source(), join(path, key), std::string("got ") + type_name(node->type()),
          "a table ([" + join(path, key) + "])");
  return nullptr;
}

}  // namespace boomsim::server
