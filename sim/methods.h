// The integration methods a job may name ([simulation] method, erk_table), shared by the solver
// settings and the statistics that record which method a run used.
#pragma once

#include <array>
#include <utility>

#include "sim/enum_names.h"

namespace boomsim::sim {

// automatic: chosen per run from the closed loop's linearisation (sim/method_choice.h).
enum class IntegrationMethod { automatic, bdf, adams, erk };

// The embedded explicit Runge-Kutta tables of SUNDIALS 6.4's ARKODE a job may name, of order 5,
// 6 and 8 (the names are ARKODE's: stages, embedding order, order).
enum class ErkTable { dormand_prince_7_4_5, verner_8_5_6, fehlberg_13_7_8 };

}  // namespace boomsim::sim

namespace boomsim {

template <>
struct EnumNames<sim::IntegrationMethod> {
  static constexpr std::array<std::pair<sim::IntegrationMethod, const char*>, 4> names = {{
      {sim::IntegrationMethod::automatic, "auto"},
      {sim::IntegrationMethod::bdf, "bdf"},
      {sim::IntegrationMethod::adams, "adams"},
      {sim::IntegrationMethod::erk, "erk"},
  }};
};

template <>
struct EnumNames<sim::ErkTable> {
  static constexpr std::array<std::pair<sim::ErkTable, const char*>, 3> names = {{
      {sim::ErkTable::dormand_prince_7_4_5, "dormand-prince-7-4-5"},
      {sim::ErkTable::verner_8_5_6, "verner-8-5-6"},
      {sim::ErkTable::fehlberg_13_7_8, "fehlberg-13-7-8"},
  }};
};

}  // namespace boomsim
