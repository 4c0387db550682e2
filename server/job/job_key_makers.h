// The makers of the job keys' rows (server/job/job_keys.cc's table): a maker per row type with
// what every row of the type has, then what a row adds (`.kinds("ramp").rule("...")`); where a
// row's value lives is key_slots.h's. Included by job_keys.cc only.
#pragma once

#include <string_view>

#include "server/job/job_keys.h"

namespace boomsim::server::key_makers {

// A row as the table writes it: the maker of its type with what every row of the type has, then
// what it adds (`.kinds("ramp").rule("...")`).
struct Row {
  JobKey key;

  constexpr operator JobKey() const { return key; }  // NOLINT(google-explicit-constructor)

  template <auto Field, class T>
  constexpr Row with(T value) const {
    Row row = *this;
    row.key.*Field = value;
    return row;
  }
  constexpr Row kinds(std::string_view v) const { return with<&JobKey::kinds>(v); }
  constexpr Row accepted(std::string_view v) const { return with<&JobKey::accepted>(v); }
  constexpr Row rule(std::string_view v) const { return with<&JobKey::rule>(v); }
  constexpr Row comment(std::string_view v) const { return with<&JobKey::comment>(v); }
  constexpr Row unit(std::string_view v) const { return with<&JobKey::unit>(v); }
  constexpr Row integers(IntegerBound v) const { return with<&JobKey::integers>(v); }
  constexpr Row read_rank(std::int8_t v) const { return with<&JobKey::read_rank>(v); }
  constexpr Row write_rank(std::int8_t v) const { return with<&JobKey::write_rank>(v); }
  constexpr Row absent_when_empty() const { return with<&JobKey::absent_when_empty>(true); }
};

using Text = std::string_view;

constexpr Row row(KeyType type, Text section, Text name, Member member, Text value, Text meaning) {
  JobKey key;
  key.section = section;
  key.name = name;
  key.type = type;
  key.member = member;
  key.default_value = value;
  key.meaning = meaning;
  return {key};
}

constexpr Row number(Text section, Text name, Member member, Bound bound, Text unit, Text value,
                     Text meaning) {
  return row(KeyType::number, section, name, member, value, meaning)
      .with<&JobKey::bound>(bound)
      .unit(unit);
}
constexpr Row number_or_auto(Text section, Text name, Member member, Bound bound, Text unit,
                             Text value, Text meaning) {
  return number(section, name, member, bound, unit, value, meaning)
      .with<&JobKey::type>(KeyType::number_or_auto);
}
constexpr Row angle_range(Text section, Text name, Member member, Bound bound, Text unit,
                          Text value, Text meaning) {
  return number(section, name, member, bound, unit, value, meaning)
      .with<&JobKey::type>(KeyType::angle_range);
}
// `what` and `pair` as its messages name the value and the array: "a gain in N m/rad",
// "[joint1, joint2]".
constexpr Row number_pair(Text section, Text name, Member member, Bound bound, Text unit,
                          Text value, Text meaning, Text what, Text pair) {
  return number(section, name, member, bound, unit, value, meaning)
      .with<&JobKey::type>(KeyType::number_pair)
      .with<&JobKey::what>(what)
      .with<&JobKey::pair>(pair);
}
constexpr Row integer(Text section, Text name, Member member, IntegerBound integers, Text unit,
                      Text value, Text meaning) {
  return row(KeyType::integer, section, name, member, value, meaning).integers(integers).unit(unit);
}
constexpr Row choice(Text section, Text name, Member member, Text value, Text meaning) {
  return row(KeyType::choice, section, name, member, value, meaning);
}
constexpr Row boolean(Text section, Text name, Member member, Text value, Text meaning) {
  return row(KeyType::boolean, section, name, member, value, meaning);
}
constexpr Row kind(Text section, Member member, Text value, Text meaning) {
  return row(KeyType::kind, section, "kind", member, value, meaning);
}
constexpr Row inline_table(Text section, Text name, Text value, Text meaning) {
  return row(KeyType::table, section, name, nullptr, value, meaning);
}
constexpr Row custom(Text section, Text name, Member member, Text value, Text meaning) {
  return row(KeyType::custom, section, name, member, value, meaning);
}

}  // namespace boomsim::server::key_makers
