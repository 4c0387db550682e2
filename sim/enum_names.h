// One name table per enum, used both to print a value and to parse a name: a job file's
// "three-quarter", a status.json's "RUNNING", a manifest's "bdf". An enum gets its table by
// specialising EnumNames; to_string, enum_from_name and enum_name_list then work for it.
#pragma once

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace boomsim {

// Specialise with `static constexpr std::array<std::pair<E, const char*>, N> names = {...}`.
template <class E>
struct EnumNames;

template <class E>
concept NamedEnum = requires {
  EnumNames<E>::names;
};

template <NamedEnum E>
const char* to_string(E value) {
  for (const auto& [v, name] : EnumNames<E>::names) {
    if (v == value) return name;
  }
  // Every value is in its table: a value outside it is memory corruption or a missing entry.
  std::fprintf(stderr, "boomsim: internal error: enum value %d has no name\n",
               static_cast<int>(value));
  std::abort();
}

template <NamedEnum E>
std::optional<E> enum_from_name(std::string_view name) {
  for (const auto& [v, n] : EnumNames<E>::names) {
    if (name == n) return v;
  }
  return std::nullopt;
}

// "\"a\", \"b\", \"c\"", for messages that say what is accepted.
template <NamedEnum E>
std::string enum_name_list(bool quoted = true) {
  std::string out;
  for (const auto& [v, name] : EnumNames<E>::names) {
    if (!out.empty()) out += ", ";
    // Appended piece by piece: "\"" + std::string trips g++ 12's -Wrestrict false positive.
    if (quoted) out += '"';
    out += name;
    if (quoted) out += '"';
  }
  return out;
}

}  // namespace boomsim
