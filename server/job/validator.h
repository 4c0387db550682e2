// The one TOML validator: job files, the daemon's config, expectations files and (next) study
// files all report problems through it, each as
//   FILE:LINE:COLUMN: KEY: what is wrong; accepted: what is accepted
// Unknown keys are problems with the closest accepted key suggested; numbers must be finite.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "server/base/number_format.h"
#include "server/base/text.h"
#include "sim/enum_names.h"

namespace boomsim::server {

// "a string", "an integer", ...: what a node is, for "got ..." messages.
const char* type_name(toml::node_type type);

// "[5, -1]" or "[nan, 1] (not a finite number)" for an array of exactly two numbers, as written
// (a waypoint, a distribution's parameters); nullopt for anything else.
std::optional<std::string> number_pair_text(const toml::node& node);

// A closed or half-open interval of accepted values, for numbers.
struct Bound {
  double lo;
  double hi;
  bool lo_open = false;

  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && v <= hi; }
  // "> 0 and <= 1e4"
  std::string range() const {
    return std::string(lo_open ? "> " : ">= ") + format_number(lo) + " and <= " + format_number(hi);
  }
  std::string describe() const { return "a finite number " + range(); }
};

// A closed interval of accepted integers; `describe` is Validator::integer's accepted part.
struct IntegerBound {
  long lo;
  long hi;

  bool contains(long v) const { return v >= lo && v <= hi; }
  std::string describe() const {
    return "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  }
};

// How deep a boomsim TOML file may nest (tables, dotted keys, inline tables and arrays together):
// every schema needs fewer than 8 levels; the parser recurses once a level.
inline constexpr std::size_t kMaxTomlNesting = 32;

// The name of `accepted` closest to `name`, fewer than 3 edits away (the first of equals), or
// empty: what an unknown key's problem suggests ("did you mean ...?").
std::string_view closest_name(std::string_view name, const std::vector<std::string_view>& accepted);

class Validator {
 public:
  explicit Validator(std::string_view file) : file_(file) {}

  // Records "FILE:LINE:COL: KEY: WRONG; accepted: ACCEPTED" (without "; accepted" when the
  // accepted part is empty, for problems whose remedy is in WRONG itself).
  void problem(const toml::source_region& where, std::string_view key, std::string_view wrong,
               std::string_view accepted = {});
  std::vector<std::string>& problems() { return problems_; }
  bool ok() const { return problems_.empty(); }
  // The problems, one per line.
  std::string message() const;

  // Parses `text`; a syntax error is a problem of key "(syntax)" and gives nullopt.
  std::optional<toml::table> parse(std::string_view text);
  // The same for a file of at most `max_bytes` (a longer one is a problem of key "(file)").
  std::optional<toml::table> parse(std::string_view text, std::size_t max_bytes);

  // Reports every key of `table` that is not in `accepted`, with the closest accepted one.
  void reject_unknown_keys(const toml::table& table, std::string_view path,
                           const std::vector<std::string_view>& accepted);

  static std::string join(std::string_view path, std::string_view key) {
    return path.empty() ? std::string(key) : std::string(path) + "." + std::string(key);
  }

  // Each reads an optional key of `t` into `out`, leaving it alone when the key is absent;
  // `number` returns false when the key is there but not accepted.
  bool number(const toml::table& t, std::string_view path, std::string_view key, double& out,
              Bound bound);
  void integer(const toml::table& t, std::string_view path, std::string_view key, long& out,
               long lo, long hi);
  void integer(const toml::table& t, std::string_view path, std::string_view key, long& out,
               IntegerBound bound) {
    integer(t, path, key, out, bound.lo, bound.hi);
  }
  void boolean(const toml::table& t, std::string_view path, std::string_view key, bool& out);
  void string(const toml::table& t, std::string_view path, std::string_view key, std::string& out,
              std::string_view accepted);

  // A string naming a value of E, from E's one name table.
  template <NamedEnum E>
  void choice(const toml::table& t, std::string_view path, std::string_view key, E& out) {
    const toml::node* node = t.get(key);
    if (!node) return;
    const std::string accepted = "one of " + enum_name_list<E>();
    if (auto s = node->as_string()) {
      if (auto value = enum_from_name<E>(s->get())) {
        out = *value;
        return;
      }
      problem(node->source(), join(path, key), "got \"" + s->get() + "\"", accepted);
      return;
    }
    problem(node->source(), join(path, key), std::string("got ") + type_name(node->type()),
            accepted);
  }

  const toml::table* table(const toml::table& t, std::string_view path, std::string_view key);

 private:
  std::string file_;
  std::vector<std::string> problems_;
};

}  // namespace boomsim::server
