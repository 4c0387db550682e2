// Numbers as the server writes them: sim/number_text.h's rule (shortest round trip, nan and inf
// as in TOML) under the server's names.
#pragma once

#include <string>

#include "sim/number_text.h"

namespace boomsim::server {

// Writes v into buf (at least 32 chars) and returns the end.
inline char* write_number(char* buf, double v) {
  return sim::write_number(buf, v);
}

inline std::string format_number(double v) {
  return sim::number_text(v);
}

// A CSV field: as write_number, but -0 as 0 (a sign a value does not have, which a spreadsheet or
// a diff would show as a difference).
inline char* write_csv_number(char* buf, double v) {
  return sim::write_number(buf, v == 0 ? 0.0 : v);
}

inline std::string csv_number(double v) {
  char buf[32];
  return std::string(buf, write_csv_number(buf, v));
}

}  // namespace boomsim::server
