// Where a job key's value lives, for job_keys.cc's rows: the member of a struct among the
// targets a reader fills (KeyTargets), an item of an array member, a nested member, a number
// with its "auto" flag.
#pragma once

#include "server/job/job_keys.h"

namespace boomsim::server::key_slots {

template <class S, class T>
S struct_of(T S::*);

// The member M of its struct among the targets.
template <auto M>
Slot field(const KeyTargets& t) {
  return &(t.get<decltype(struct_of(M))>().*M);
}
// Item I of the array member M ([initial]'s coordinates).
template <auto M, int I>
Slot item(const KeyTargets& t) {
  return &(t.get<decltype(struct_of(M))>().*M)[I];
}
// Member N of the struct member M ([figures]' canvas).
template <auto M, auto N>
Slot nested(const KeyTargets& t) {
  return &((t.get<decltype(struct_of(M))>().*M).*N);
}
// The number M with the "auto" flag F beside it ([video] speed).
template <auto M, auto F>
Slot flagged(const KeyTargets& t) {
  auto& s = t.get<decltype(struct_of(M))>();
  return FlaggedNumber{&(s.*M), &(s.*F)};
}

// Member N of cylinder J's settings, of the supply's, of its friction's ([actuators.cylinder1]).
template <int J, auto N>
Slot cylinder(const KeyTargets& t) {
  return &(t.get<sim::ActuatorSettings>().hydraulic.cylinders[J].*N);
}
template <auto N>
Slot supply(const KeyTargets& t) {
  return &(t.get<sim::ActuatorSettings>().hydraulic.supply.*N);
}
template <auto N>
Slot friction(const KeyTargets& t) {
  return &(t.get<sim::ActuatorSettings>().hydraulic.supply.friction.*N);
}

// [reference]'s kind: the reference itself, whose form is the kind.
inline Slot reference_kind(const KeyTargets& t) {
  return &t.get<sim::Reference>();
}
// The shaper's frequency, "auto" flagged in the draft.
inline Slot shaper_frequency(const KeyTargets& t) {
  return FlaggedNumber{&t.get<sim::Shaping>().frequency,
                       &t.get<sim::Draft>().shaper_frequency_auto};
}

}  // namespace boomsim::server::key_slots
