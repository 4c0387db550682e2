// Tests server/job/key_rows.cc through the real parser: each row's type fits its member, the bound
// each numeric row declares is the one the parser enforces (a value just outside it is refused
// with the row's key and bound, the bound's own ends are not refused by it), and a table's
// problems come in its rows' reading order.
#include "server/job/key_rows.h"

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "server/base/number_format.h"
#include "server/job/job.h"

namespace boomsim::server {
namespace {

std::string full_name(const JobKey& key) {
  return key.section.empty() ? std::string(key.name)
                             : std::string(key.section) + "." + std::string(key.name);
}

// Whether the member's type is what the row's type reads.
bool fits(KeyType type, const Slot& slot) {
  return std::visit(
      [&](auto place) {
        using T = decltype(place);
        using V = std::remove_pointer_t<T>;
        switch (type) {
          case KeyType::number:
            return std::is_same_v<T, double*>;
          case KeyType::number_pair:
            return std::is_same_v<T, std::array<double, 2>*>;
          case KeyType::angle_range:
            return std::is_same_v<T, std::optional<std::array<double, 2>>*>;
          case KeyType::integer:
            return std::is_integral_v<V> && !std::is_same_v<V, bool>;
          case KeyType::boolean:
            return std::is_same_v<T, bool*>;
          case KeyType::choice:
            return NamedEnum<V>;
          case KeyType::kind:  // [reference]'s is the reference, whose form is its kind
            return NamedEnum<V> || std::is_same_v<T, sim::Reference*>;
          case KeyType::number_or_auto:
            return std::is_same_v<T, std::optional<double>*> || std::is_same_v<T, FlaggedNumber>;
          case KeyType::table:
            return false;  // an inline table's rows have the members
          case KeyType::custom:
            return true;
        }
        return false;
      },
      slot);
}

TEST(KeyRows, EachRowsTypeFitsItsMemberAndItsBound) {
  const DefaultStructs structs;
  for (const JobKey& key : job_keys()) {
    const std::string name = full_name(key);
    EXPECT_EQ(key.member != nullptr, key.type != KeyType::table && name != "initial.platform" &&
                                         name != "initial.deflection" &&
                                         name != "controller.model" &&
                                         name != "controller.parameters")
        << name;
    if (key.member) {
      EXPECT_TRUE(fits(key.type, key.member(structs.targets))) << name;
    }
    const bool numbers = key.type == KeyType::number || key.type == KeyType::number_pair ||
                         key.type == KeyType::angle_range || key.type == KeyType::number_or_auto;
    if (numbers) {
      EXPECT_TRUE(key.bound) << name;
    }
    if (key.type == KeyType::integer) {
      EXPECT_TRUE(key.integers) << name;
    }
    if (key.type == KeyType::number_pair) {
      EXPECT_FALSE(key.what.empty() || key.pair.empty()) << name;
    }
  }
}

// Where a value of `key` goes in a job of `kind`: the job's text with VALUE in its place.
struct Place {
  std::string text;  // with "VALUE"
  std::string key;   // as problems name it
};

std::vector<Place> places(const JobKey& key, std::string_view kind) {
  const std::string name(key.name);
  std::string head;
  if (key.section == "reference") {
    head = "[reference]\nkind = \"" + std::string(kind) + "\"\n";
    if (kind == "platform-path" && name != "waypoints")
      head += "waypoints = [[-7.5, 4], [-6, 5]]\n";
  } else if ((key.section == "controller" || key.section == "actuators") && !kind.empty()) {
    head = "[" + std::string(key.section) + "]\nkind = \"" + std::string(kind) + "\"\n";
  } else if (!key.section.empty() && key.section.find('.') == std::string_view::npos) {
    head = "[" + std::string(key.section) + "]\n";
  }
  // The cylinders' and the supply's tables are [actuators]' of kind "hydraulic".
  if (key.section.starts_with("actuators.")) {
    const std::string table(key.section.substr(std::string_view("actuators.").size()));
    if (table == "hydraulics.friction")
      return {{"[actuators]\nkind = \"hydraulic\"\n[actuators.hydraulics]\nfriction = { " + name +
                   " = VALUE }\n",
               "actuators.hydraulics.friction." + name}};
    return {{"[actuators]\nkind = \"hydraulic\"\n[actuators." + table + "]\n" + name + " = VALUE\n",
             "actuators." + table + "." + name}};
  }
  if (key.section == "vehicle.chassis")
    return {{"[vehicle.chassis]\n" + name + " = VALUE\n", "vehicle.chassis." + name}};
  if (key.section == "sensors.sigma")
    return {{"[sensors]\nsigma = { " + name + " = VALUE }\n", "sensors.sigma." + name}};
  if (key.section == "disturbance.payload_steps") {
    const std::string other = name == "time" ? "load = 1" : "time = 1";
    return {{"[disturbance]\npayload_steps = [{ " + other + ", " + name + " = VALUE }]\n",
             "disturbance.payload_steps[0]." + name}};
  }
  std::vector<Place> out = {{head + name + " = VALUE\n", full_name(key)}};
  // [controller.model] takes [vehicle]'s rows but the ranges.
  if (key.section == "vehicle" && key.kinds.empty())
    out.push_back({"[controller.model]\n" + name + " = VALUE\n", "controller.model." + name});
  return out;
}

std::vector<std::string_view> kinds_of(const JobKey& key) {
  std::vector<std::string_view> kinds;
  std::string_view rest = key.kinds;
  while (!rest.empty() && rest != "top-level") {
    const std::size_t space = rest.find(' ');
    kinds.push_back(rest.substr(0, space));
    rest = space == std::string_view::npos ? std::string_view{} : rest.substr(space + 1);
  }
  if (kinds.empty()) kinds.push_back("");
  return kinds;
}

std::vector<std::string> problems_of(const std::string& text) {
  auto job = parse_job(text, "job.toml");
  return job ? std::vector<std::string>{} : job.error().problems;
}

// Whether a problem names `key` (or its item `key[i]`) and says `accepted` is accepted.
bool refused(const std::vector<std::string>& problems, const std::string& key,
             const std::string& accepted) {
  for (const std::string& p : problems) {
    if ((p.find(": " + key + ": ") != std::string::npos ||
         p.find(": " + key + "[") != std::string::npos) &&
        p.find("; accepted: ") != std::string::npos && p.find(accepted) != std::string::npos)
      return true;
  }
  return false;
}

std::string with(const std::string& text, const std::string& value) {
  return text.substr(0, text.find("VALUE")) + value + text.substr(text.find("VALUE") + 5);
}

// The values just outside a bound and its own ends (inside, where closed).
struct Probe {
  std::vector<std::string> outside, ends;
};

Probe probe(const JobKey& key) {
  Probe p;
  if (key.integers) {
    const IntegerBound b = *key.integers;
    p.outside.push_back(std::to_string(b.lo - 1));
    if (b.hi < std::numeric_limits<long>::max()) p.outside.push_back(std::to_string(b.hi + 1));
    p.ends = {std::to_string(b.lo), std::to_string(b.hi)};
    return p;
  }
  const Bound b = *key.bound;
  auto beyond = [](double x, double direction) {
    return x == 0 ? direction * 1e-300 : x + direction * std::abs(x) * 1e-9;
  };
  p.outside = {format_number(b.lo_open ? b.lo : beyond(b.lo, -1)), format_number(beyond(b.hi, 1))};
  if (!b.lo_open) p.ends.push_back(format_number(b.lo));
  p.ends.push_back(format_number(b.hi));
  return p;
}

TEST(KeyRows, AValueJustOutsideEachRowsBoundIsRefusedWithItsKey) {
  int checked = 0;
  for (const JobKey& key : job_keys()) {
    if (!key.bound && !key.integers) continue;
    const std::string accepted = key.integers ? key.integers->describe() : key.bound->describe();
    const Probe values = probe(key);
    for (std::string_view kind : kinds_of(key)) {
      for (const Place& place : places(key, kind)) {
        for (const std::string& value : values.outside) {
          const std::string text = with(place.text, value);
          EXPECT_TRUE(refused(problems_of(text), place.key, accepted))
              << text << "is not refused with " << place.key << " and " << accepted;
          // A pair's items, and a range's, each have the bound.
          if (key.type == KeyType::number_pair || key.type == KeyType::angle_range) {
            const std::string items =
                with(place.text, "[" + values.ends.front() + ", " + value + "]");
            EXPECT_TRUE(refused(problems_of(items), place.key + "[1]", accepted)) << items;
          }
          ++checked;
        }
        for (const std::string& value : values.ends) {
          const std::string text = with(place.text, value);
          EXPECT_FALSE(refused(problems_of(text), place.key, accepted))
              << text << "is refused by its own bound " << accepted;
        }
      }
    }
  }
  EXPECT_GT(checked, 150);
}

// The keys that `problems` name, in their order, of those in `keys`.
std::vector<std::string> named(const std::vector<std::string>& problems,
                               const std::vector<std::string>& keys) {
  std::vector<std::string> out;
  for (const std::string& p : problems) {
    for (const std::string& key : keys) {
      if (p.find(": " + key + ": ") != std::string::npos ||
          p.find(": " + key + "[") != std::string::npos) {
        out.push_back(key);
        break;
      }
    }
  }
  return out;
}

// Every key of a table wrong (a string where none is taken) and written in reverse: its problems
// come in the rows' reading order, whatever the file's.
TEST(KeyRows, ATablesProblemsComeInItsRowsReadingOrder) {
  for (std::string_view section : {"vehicle", "initial", "controller", "actuators", "sensors",
                                   "disturbance", "simulation", "figures", "video"}) {
    const std::string_view kind = section == "vehicle" ? "top-level" : "";
    std::vector<std::string> expected;
    std::string text;
    for (const JobKey* key :
         keys_of(section, section == "controller" ? "backstepping" : kind, &JobKey::read_rank)) {
      if (key->type == KeyType::kind || key->type == KeyType::table || key->name == "model" ||
          key->name == "platform" || key->name == "deflection" || key->name == "stills" ||
          key->name == "payload_steps")  // read on their own after the table
        continue;
      const bool takes_strings = key->name == "sets" || key->name == "formats";
      text = std::string(key->name) + " = " + (takes_strings ? "3" : "\"x\"") + "\n" + text;
      expected.push_back(std::string(section) + "." + std::string(key->name));
    }
    // Piece by piece: "[" + std::string trips g++ 12's -Wrestrict false positive.
    std::string table = "[";
    table += section;
    table += "]\n";
    text = table + text;
    EXPECT_EQ(named(problems_of(text), expected), expected) << text;
  }
}

}  // namespace
}  // namespace boomsim::server
