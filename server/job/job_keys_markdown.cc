// docs/JOB-KEYS.md, made from the rows (job_keys.h): what a key accepts is said from its type, its
// bound and its member's choices, the bounds the reader checks.
#include <limits>
#include <sstream>
#include <type_traits>
#include <variant>

#include "server/base/number_format.h"
#include "server/job/job_keys.h"

namespace boomsim::server {
namespace {

// A number as the reference writes it: 1e6, not 1e+06.
std::string number_text(double x) {
  std::string text = format_number(x);
  const std::size_t e = text.find('e');
  if (e == std::string::npos) return text;
  std::size_t digits = e + 1;
  if (text[digits] == '+') {
    text.erase(digits, 1);
  } else if (text[digits] == '-') {
    ++digits;
  }
  while (digits + 1 < text.size() && text[digits] == '0') text.erase(digits, 1);
  return text;
}

std::string bound_text(const Bound& b) {
  if (b.lo_open) return "> " + number_text(b.lo) + ", ≤ " + number_text(b.hi);
  if (b.lo == -b.hi) return "within ±" + number_text(b.hi);
  return number_text(b.lo) + " to " + number_text(b.hi);
}

std::string integers_text(const IntegerBound& b) {
  if (b.hi == std::numeric_limits<long>::max()) return "integer ≥ " + std::to_string(b.lo);
  return "integer " + std::to_string(b.lo) + " to " + std::to_string(b.hi);
}

// The names a row's member takes (an enum's, or true and false); empty for other members.
std::string choices_text(const JobKey& key) {
  if (!key.member) return "";
  const DefaultStructs structs;
  return std::visit(
      [](auto place) -> std::string {
        using T = std::remove_pointer_t<decltype(place)>;
        if constexpr (std::is_same_v<T, bool>) {
          return "`true`, `false`";
        } else if constexpr (NamedEnum<T>) {
          std::string text;
          for (const auto& [value, name] : EnumNames<T>::names) {
            text += text.empty() ? "`\"" : ", `\"";
            text += name;
            text += "\"`";
          }
          return text;
        } else {
          return "";
        }
      },
      key.member(structs.targets));
}

}  // namespace

std::string accepted_text(const JobKey& key) {
  std::string text(key.accepted);
  if (text.empty()) {
    switch (key.type) {
      case KeyType::number:
        text = bound_text(*key.bound);
        break;
      case KeyType::number_pair:
        text = "a number or `" + std::string(key.pair) + "`, each " + bound_text(*key.bound);
        break;
      case KeyType::angle_range:
        text = "`[lo, hi]`, each " + bound_text(*key.bound) + ", lo < hi";
        break;
      case KeyType::integer:
        text = integers_text(*key.integers);
        break;
      case KeyType::number_or_auto:
        text = bound_text(*key.bound) + ", or `\"auto\"`";
        break;
      case KeyType::table:
        text = "an inline table of the keys below";
        break;
      case KeyType::boolean:
      case KeyType::choice:
      case KeyType::kind:
      case KeyType::custom:
        text = choices_text(key);
        if (text.empty() && key.integers) text = integers_text(*key.integers);
        if (text.empty() && key.bound) text = bound_text(*key.bound);
        break;
    }
  }
  if (!key.rule.empty()) {
    text += "; ";
    text += key.rule;
  }
  return text;
}

namespace {

std::string kinds_note(const JobKey& key) {
  if (key.kinds.empty() || key.kinds == "top-level") return "";
  std::string note;
  std::string_view rest = key.kinds;
  while (!rest.empty()) {
    const std::size_t space = rest.find(' ');
    // Appended piece by piece: "`" + std::string trips g++ 12's -Wrestrict false positive.
    if (!note.empty()) note += ", ";
    note += '`';
    note += rest.substr(0, space);
    note += '`';
    rest = space == std::string_view::npos ? std::string_view{} : rest.substr(space + 1);
  }
  return note;
}

}  // namespace

std::string job_keys_markdown() {
  std::ostringstream out;
  out << "# Job file keys\n\n"
      << "Made from the job language's rows (`server/job/job_keys.cc`), from which the parser's\n"
      << "readers and lists of accepted keys and the writer of `job.resolved.toml` come too: what\n"
      << "a key accepts below is the bound the parser checks. The test suite checks that this "
         "file\n"
      << "matches the rows (`job_keys_test`; it writes the file to match into its build folder\n"
      << "when it does not).\n\n"
      << "Every key is optional; a missing key takes the default below, which is the paper's\n"
      << "Section IV. Unknown keys are errors (they are usually typos: boomsim suggests the "
         "closest\n"
      << "key). Numbers may be written as integers or floats; `nan` and `inf` are rejected.\n"
      << "`assets/jobs/paper.toml` is the paper job written out with comments.\n\n"
      << "| key | default | accepted | unit | meaning |\n|---|---|---|---|---|\n";
  auto row = [&](const JobKey& key, std::string_view prefix) {
    const std::string note = kinds_note(key);
    out << "| `" << prefix << key.name << "` | " << key.default_value << " | " << accepted_text(key)
        << " | " << key.unit << " | " << (note.empty() ? "" : "(" + note + ") ") << key.meaning
        << " |\n";
  };
  for (const JobKey& key : job_keys()) {
    if (key.section.empty()) row(key, "");
  }
  for (const JobSection& s : job_sections()) {
    out << "| **`[" << s.name << "]`** | " << s.default_value << " | | | " << s.meaning << " |\n";
    for (const JobKey& key : job_keys()) {
      if (key.section == s.name) row(key, "");
      // An inline table's or an array item's keys follow their table.
      if (key.section.size() > s.name.size() && key.section.starts_with(s.name) &&
          key.section[s.name.size()] == '.') {
        row(key, std::string(key.section.substr(s.name.size() + 1)) + ".");
      }
    }
  }
  // The rows link the docs as the README does; this file stands in docs/ itself.
  std::string text = out.str();
  for (std::size_t at = 0; (at = text.find("](docs/", at)) != std::string::npos;)
    text.erase(at + 2, 5);
  return text;
}

}  // namespace boomsim::server
