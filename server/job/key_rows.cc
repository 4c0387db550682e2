// The rows' reader (key_rows.h): one function a type of value, the row giving the bound and the
// member, so that a key's check is written once for every key of its type.
#include "server/job/key_rows.h"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <optional>
#include <string>
#include <variant>

#include "server/base/number_format.h"
#include "server/base/text.h"

namespace boomsim::server {
namespace {

void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                double* out) {
  v.number(t, path, key.name, *out, *key.bound);
}

void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                std::array<double, 2>* out) {
  number_pair(v, t, path, key.name, *out, *key.bound, key.what, key.pair);
}

// [lo, hi], each an angle within the bound, lo < hi; left alone unless both are accepted.
void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                std::optional<std::array<double, 2>>* out) {
  const toml::node* node = t.get(key.name);
  if (!node) return;
  const std::string unit(key.unit);
  std::array<double, 2> range = {0, 0};
  const std::size_t before = v.problems().size();
  number_pair(v, t, path, key.name, range, *key.bound, "an angle in " + unit, "[lo, hi]");
  if (v.problems().size() != before) return;
  if (!node->is_array() || !(range[0] < range[1])) {
    v.problem(node->source(), Validator::join(path, key.name), "got " + describe_node(*node),
              "an array [lo, hi] of angles in " + unit + " with lo < hi");
    return;
  }
  *out = range;
}

template <std::integral I>
void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                I* out) {
  long value = static_cast<long>(*out);
  v.integer(t, path, key.name, value, *key.integers);
  *out = static_cast<I>(value);
}

void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                bool* out) {
  v.boolean(t, path, key.name, *out);
}

template <NamedEnum E>
void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                E* out) {
  v.choice(t, path, key.name, *out);
}

// [reference]'s kind: a kind other than the present one starts from its defaults.
void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                sim::Reference* out) {
  sim::ReferenceKind kind = out->kind();
  v.choice(t, path, key.name, kind);
  out->set_kind(kind);
}

// A number or the string "auto": nullopt when the key is absent or refused, else the number or
// (for "auto") an empty value.
std::optional<std::optional<double>> number_or_auto(Validator& v, const toml::table& t,
                                                    std::string_view path, const JobKey& key) {
  const toml::node* node = t.get(key.name);
  if (!node) return std::nullopt;
  if (auto s = node->as_string()) {
    if (s->get() == "auto") return std::optional<double>{};
    const std::string number =
        key.what.empty() ? key.bound->describe() : std::string(key.what) + " " + key.bound->range();
    v.problem(node->source(), Validator::join(path, key.name), "got \"" + s->get() + "\"",
              "\"auto\" or " + number);
    return std::nullopt;
  }
  double value = 0;
  if (!v.number(t, path, key.name, value, *key.bound)) return std::nullopt;
  return value;
}

void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                std::optional<double>* out) {
  if (auto value = number_or_auto(v, t, path, key)) *out = *value;
}

void read_value(Validator& v, const toml::table& t, std::string_view path, const JobKey& key,
                FlaggedNumber out) {
  if (auto value = number_or_auto(v, t, path, key)) {
    *out.automatic = !value->has_value();
    if (*value) *out.value = **value;
  }
}

// Lists, strings and tables of items have rules of their own: their rows are custom.
template <class T>
void read_value(Validator&, const toml::table&, std::string_view, const JobKey& key, T) {
  throw std::logic_error("job key " + std::string(key.section) + "." + std::string(key.name) +
                         " is not of a type the rows read");
}

void read_key(Validator& v, const toml::table& t, std::string_view path, std::string_view section,
              const JobKey& key, const KeyTargets& targets, const CustomReader& custom) {
  switch (key.type) {
    case KeyType::custom:
      if (custom) custom(key);
      return;
    case KeyType::kind:  // read_kind's, before the table's other keys
      return;
    case KeyType::table:
      if (const toml::table* inner = v.table(t, path, key.name)) {
        read_table(v, *inner, Validator::join(path, key.name), Validator::join(section, key.name),
                   "", targets, custom);
      }
      return;
    default:
      std::visit([&](auto place) { read_value(v, t, path, key, place); }, key.member(targets));
  }
}

}  // namespace

std::string describe_node(const toml::node& node) {
  if (auto value = node.value<double>(); node.is_number() && value) return format_number(*value);
  if (const toml::array* arr = node.as_array()) return "an array of " + std::to_string(arr->size());
  return type_name(node.type());
}

void number_pair(Validator& v, const toml::table& t, std::string_view path, std::string_view name,
                 std::array<double, 2>& out, Bound bound, std::string_view what,
                 std::string_view pair) {
  const toml::node* node = t.get(name);
  if (!node) return;
  const std::string key = Validator::join(path, name);
  const std::string accepted = std::string(what) + " (" + bound.describe() +
                               ") for both, or an array of two: " + std::string(pair);
  if (node->is_number()) {
    double value = 0;
    if (v.number(t, path, name, value, bound)) out = {value, value};
  } else if (auto arr = node->as_array(); arr && arr->size() == 2) {
    for (std::size_t i = 0; i < 2; ++i) {
      const toml::node& item = *arr->get(i);
      auto value = item.value<double>();
      if (!item.is_number() || !value || !std::isfinite(*value) || !bound.contains(*value)) {
        v.problem(item.source(), key + "[" + std::to_string(i) + "]",
                  std::string("got ") +
                      (item.is_number() ? format_number(*value) : type_name(item.type())),
                  accepted);
      } else {
        out[i] = *value;
      }
    }
  } else {
    v.problem(node->source(), key,
              "got " + (node->is_array() ? "an array of " + std::to_string(node->as_array()->size())
                                         : std::string(type_name(node->type()))),
              accepted);
  }
}

void read_kind(Validator& v, const toml::table& t, std::string_view section,
               const KeyTargets& targets) {
  for (const JobKey& key : job_keys()) {
    if (key.section != section || key.type != KeyType::kind) continue;
    std::visit([&](auto place) { read_value(v, t, section, key, place); }, key.member(targets));
  }
}

void read_table(Validator& v, const toml::table& t, std::string_view path, std::string_view section,
                std::string_view kind, const KeyTargets& targets, const CustomReader& custom) {
  v.reject_unknown_keys(t, path, accepted_keys(section, kind));
  for (const JobKey* key : keys_of(section, kind, &JobKey::read_rank))
    read_key(v, t, path, section, *key, targets, custom);
}

std::string name_rule(std::string_view names) {
  std::string rule(kNameRule);
  rule += " (it names ";
  rule += names;
  return rule + ")";
}

void read_name(Validator& v, const toml::table& t, std::string& out, std::string_view names) {
  const toml::node* name = t.get("name");
  if (!name) return;
  auto s = name->as_string();
  if (!s || !valid_name(s->get())) {
    v.problem(name->source(), "name",
              "got " + (s ? "\"" + s->get() + "\"" : std::string(type_name(name->type()))),
              name_rule(names));
  } else {
    out = s->get();
  }
}

std::optional<std::vector<std::string>> distinct_names(const toml::node& node,
                                                       const std::vector<std::string>& allowed) {
  const toml::array* arr = node.as_array();
  if (!arr) return std::nullopt;
  std::vector<std::string> names;
  for (const toml::node& item : *arr) {
    auto s = item.as_string();
    if (!s || std::find(allowed.begin(), allowed.end(), s->get()) == allowed.end() ||
        std::find(names.begin(), names.end(), s->get()) != names.end())
      return std::nullopt;
    names.push_back(s->get());
  }
  return names;
}

}  // namespace boomsim::server
