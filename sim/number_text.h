// Shortest text that reads back to the same double (std::to_chars), nan and inf spelt as in TOML:
// the one rule of every number boomsim writes (TOML, CSV, messages), sim's problems included.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

namespace boomsim::sim {

// Writes v into buf (at least 32 chars) and returns the end.
inline char* write_number(char* buf, double v) {
  if (std::isnan(v)) return std::copy_n("nan", 3, buf);
  if (std::isinf(v)) return v > 0 ? std::copy_n("inf", 3, buf) : std::copy_n("-inf", 4, buf);
  return std::to_chars(buf, buf + 32, v).ptr;
}

inline std::string number_text(double v) {
  char buf[32];
  return std::string(buf, write_number(buf, v));
}

}  // namespace boomsim::sim
