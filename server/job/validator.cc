// The validator's checks and its one message format.
#include "server/job/validator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

// Where `text` nests deeper than `limit` levels: tables (headers and dotted keys), inline tables
// and arrays all count, as they all cost the parser and the walk over the tree a level of the
// stack. A bounded, linear scan of the bytes, run before the parser sees them; it knows strings
// and comments so that a dot or a bracket inside them is not counted. Malformed input is left to
// the parser, which reports it.
struct TooDeep {
  std::size_t offset;  // where the key or bracket that went too deep starts
  std::string key;
  std::size_t depth;
};

class NestingScan {
 public:
  NestingScan(std::string_view text, std::size_t limit) : text_(text), limit_(limit) {}

  std::optional<TooDeep> run() {
    while (i_ < text_.size() && !found_) {
      skip_blank();
      if (i_ >= text_.size()) break;
      const char c = text_[i_];
      if (c == '\n' || c == '#') {
        skip_line();
      } else if (c == '[') {  // a table header, [a.b] or [[a.b]]
        ++i_;
        if (i_ < text_.size() && text_[i_] == '[') ++i_;
        header_depth_ = key(']', 0);
        skip_line();
      } else {
        key('=', header_depth_);
        if (i_ < text_.size()) ++i_;  // the '='
        value();
      }
    }
    return found_;
  }

 private:
  void skip_blank() {
    while (i_ < text_.size() && (text_[i_] == ' ' || text_[i_] == '\t' || text_[i_] == '\r')) ++i_;
  }
  void skip_line() {
    while (i_ < text_.size() && text_[i_] != '\n') {
      if (text_[i_] == '"' || text_[i_] == '\'') {
        skip_string();
      } else {
        ++i_;
      }
    }
    if (i_ < text_.size()) ++i_;
  }
  // From an opening quote to past the closing one: "...", '...', """...""", '''...'''.
  void skip_string() {
    const char q = text_[i_];
    const bool multi = text_.substr(i_, 3) == std::string(3, q);
    i_ += multi ? 3 : 1;
    while (i_ < text_.size()) {
      if (q == '"' && text_[i_] == '\\') {
        i_ += 2;
      } else if (multi && text_.substr(i_, 3) == std::string(3, q)) {
        i_ += 3;
        return;
      } else if (!multi && (text_[i_] == q || text_[i_] == '\n')) {
        ++i_;
        return;
      } else {
        ++i_;
      }
    }
  }
  // A key up to `stop` ('=' or ']'), or the end of the line; returns `base` + its segments.
  std::size_t key(char stop, std::size_t base) {
    const std::size_t start = i_;
    std::size_t depth = base + stack_.size() + 1;
    while (i_ < text_.size() && text_[i_] != stop && text_[i_] != '\n') {
      if (text_[i_] == '"' || text_[i_] == '\'') {
        skip_string();
        continue;
      }
      if (text_[i_] == '.') ++depth;
      ++i_;
    }
    if (depth > limit_ && !found_) {
      std::string name(text_.substr(start, std::min<std::size_t>(i_ - start, 40)));
      while (!name.empty() && name.back() == ' ') name.pop_back();
      if (i_ - start > 40) name += "...";
      found_ = TooDeep{start, name, depth};
    }
    return depth - stack_.size();
  }
  // A value, to the end of its line once every bracket it opened is closed.
  void value() {
    while (i_ < text_.size() && !found_) {
      const char c = text_[i_];
      if (c == '"' || c == '\'') {
        skip_string();
        continue;
      }
      if (c == '#') {
        while (i_ < text_.size() && text_[i_] != '\n') ++i_;
        continue;
      }
      if (c == '\n' && stack_.empty()) {
        ++i_;
        return;
      }
      ++i_;
      if (c == '[' || c == '{') {
        stack_.push_back(c);
        if (header_depth_ + stack_.size() > limit_) {
          found_ = TooDeep{i_ - 1, std::string(1, c), header_depth_ + stack_.size()};
          return;
        }
      } else if ((c == ']' || c == '}') && !stack_.empty()) {
        stack_.pop_back();
      }
      if ((c == '{' || c == ',') && !stack_.empty() && stack_.back() == '{') {
        skip_blank();
        if (i_ < text_.size() && text_[i_] != '}') {
          key('=', header_depth_);
          if (i_ < text_.size() && text_[i_] == '=') ++i_;
        }
      }
    }
  }

  std::string_view text_;
  std::size_t limit_;
  std::size_t i_ = 0;
  std::size_t header_depth_ = 0;
  std::vector<char> stack_;  // open '[' and '{' of the value being read
  std::optional<TooDeep> found_;
};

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

std::optional<std::string> number_pair_text(const toml::node& node) {
  const toml::array* pair = node.as_array();
  if (!pair || pair->size() != 2 || !pair->get(0)->is_number() || !pair->get(1)->is_number())
    return std::nullopt;
  const double a = *pair->get(0)->value<double>(), b = *pair->get(1)->value<double>();
  std::string text = "[";
  text += format_number(a);
  text += ", ";
  text += format_number(b);
  text += std::isfinite(a) && std::isfinite(b) ? "]" : "] (not a finite number)";
  return text;
}

void Validator::problem(const toml::source_region& where, std::string_view key,
                        std::string_view wrong, std::string_view accepted) {
  std::ostringstream out;
  out << printable(file_) << ':' << std::max<unsigned>(where.begin.line, 1) << ':'
      << std::max<unsigned>(where.begin.column, 1) << ": " << printable(key) << ": "
      << printable(wrong);
  if (!accepted.empty()) out << "; accepted: " << accepted;
  problems_.push_back(out.str());
}

std::string Validator::message() const {
  std::string out;
  for (const std::string& p : problems_) out += p + "\n";
  return out;
}

std::optional<toml::table> Validator::parse(std::string_view text, std::size_t max_bytes) {
  if (text.size() > max_bytes) {
    problem({}, "(file)", "it has " + std::to_string(text.size()) + " bytes",
            "at most " + std::to_string(max_bytes) + " bytes");
    return std::nullopt;
  }
  return parse(text);
}

std::optional<toml::table> Validator::parse(std::string_view text) {
  // toml++ recurses once a level: input nested deeper than any boomsim file is refused before it
  // can run the parser (or the walk over its tree) out of stack.
  if (auto deep = NestingScan(text, kMaxTomlNesting).run()) {
    toml::source_region where;
    const std::string_view before = text.substr(0, deep->offset);
    where.begin.line =
        static_cast<toml::source_index>(1 + std::count(before.begin(), before.end(), '\n'));
    where.begin.column = static_cast<toml::source_index>(
        deep->offset - (before.rfind('\n') == std::string_view::npos ? 0 : before.rfind('\n') + 1) +
        1);
    problem(where, deep->key, "nested " + std::to_string(deep->depth) + " levels deep",
            "at most " + std::to_string(kMaxTomlNesting) +
                " levels of tables, dotted keys, inline tables and arrays");
    return std::nullopt;
  }
  try {
    return toml::parse(text, file_);
  } catch (const toml::parse_error& e) {
    problem(e.source(), "(syntax)", std::string(e.description()));
    return std::nullopt;
  }
}

std::string_view closest_name(std::string_view name,
                              const std::vector<std::string_view>& accepted) {
  std::string_view closest;
  std::size_t best = 3;
  for (std::string_view a : accepted)
    if (std::size_t d = edit_distance(name, a); d < best) best = d, closest = a;
  return closest;
}

void Validator::reject_unknown_keys(const toml::table& table, std::string_view path,
                                    const std::vector<std::string_view>& accepted) {
  for (const auto& [key, node] : table) {
    const std::string_view name = key.str();
    if (std::find(accepted.begin(), accepted.end(), name) != accepted.end()) continue;
    std::string wrong = "unknown key";
    const std::string_view closest = closest_name(name, accepted);
    std::string list;
    for (std::string_view a : accepted) list += (list.empty() ? "" : ", ") + std::string(a);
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
  const std::string accepted = IntegerBound{lo, hi}.describe();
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
