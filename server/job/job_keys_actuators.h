// The rows of [actuators]: the torque drives' keys, and the hydraulic cylinders' and supply's
// (sim/hydraulics.h). Part of job_keys.cc's table; included by job_keys.cc only.
#pragma once

#include "server/job/job_key_makers.h"
#include "server/job/key_slots.h"

namespace boomsim::server::key_makers {

using key_slots::cylinder, key_slots::supply, key_slots::friction, key_slots::field;

inline constexpr std::string_view kSampledDrive = "needs `sample_period` > 0";

inline constexpr JobKey kActuatorKeys[] = {
    kind("actuators", field<&sim::ActuatorSettings::kind>, "`\"torque\"`",
         "what drives the joints: ideal torques (with a limit, and sampled, a lag and a slew); or "
         "hydraulic cylinders behind a proportional valve, with an inner force loop "
         "([docs/VEHICLE.md](docs/VEHICLE.md), Hydraulics)")
        .rule("`\"hydraulic\"` needs `[controller] actuation = \"joints\"` and both cylinders"),
    number_pair("actuators", "torque_limit", field<&sim::ActuatorSettings::torque_limit>, kTorque,
                "N m", "`[0, 0]`", "saturation of the commanded Q1, Q2 (0: none)",
                "a joint torque limit in N m, 0 for none", "[Q1max, Q2max]")
        .kinds("torque"),
    number_pair("actuators", "rate_limit", field<&sim::ActuatorSettings::rate_limit>, kTorqueRate,
                "N m/s", "`[0, 0]`", "slew-rate limit of the drive (0: none)",
                "a slew-rate limit in N m/s, 0 for none", "[joint1, joint2]")
        .kinds("torque")
        .rule("needs the joint's `bandwidth`"),
    number_pair("actuators", "bandwidth", field<&sim::ActuatorSettings::bandwidth>, kBandwidth,
                "rad/s", "`[0, 0]`", "a first-order lag of the drive (0: none)",
                "the drive's lag bandwidth in rad/s, 0 for none", "[joint1, joint2]")
        .kinds("torque")
        .rule(kSampledDrive),
    inline_table("actuators", "cylinder1", "none",
                 "joint 1's cylinder, between the turntable and boom 1 (every key needed)")
        .kinds("hydraulic")
        .rule("needed with `kind = \"hydraulic\"`, all its keys"),
    number_pair("actuators.cylinder1", "base", cylinder<0, &sim::Cylinder::base>, Bound{-100, 100},
                "m", "none", "its pivot on the turntable from joint 1's pin", "a coordinate in m",
                "[x, y]"),
    number_pair("actuators.cylinder1", "rod_end", cylinder<0, &sim::Cylinder::rod_end>,
                Bound{-100, 100}, "m", "none",
                "its pivot on boom 1: s along it from its root, d along its normal n1",
                "a coordinate in m", "[s, d]")
        .rule("a moment arm of at least 0.01 m over the motion"),
    number("actuators.cylinder1", "bore", cylinder<0, &sim::Cylinder::bore>, Bound{0, 10, true},
           "m", "none", "the piston's diameter"),
    number("actuators.cylinder1", "rod", cylinder<0, &sim::Cylinder::rod>, Bound{0, 10, true}, "m",
           "none", "the rod's diameter")
        .rule("below `bore`"),
    number_pair("actuators.cylinder1", "stroke", cylinder<0, &sim::Cylinder::stroke>,
                Bound{0, 1000, true}, "m", "none", "the pin-to-pin length limits (end stops)",
                "a length in m", "[L_min, L_max]")
        .rule("L_min < L_max, holding the initial pose and the reference's"),
    inline_table("actuators", "cylinder2", "none",
                 "joint 2's cylinder, between boom 1 and boom 2 (every key needed)")
        .kinds("hydraulic")
        .rule("needed with `kind = \"hydraulic\"`, all its keys"),
    number_pair("actuators.cylinder2", "base", cylinder<1, &sim::Cylinder::base>, Bound{-100, 100},
                "m", "none",
                "its pivot on boom 1 from joint 2's pin: a along e1 (negative: back along boom 1), "
                "d along n1",
                "a coordinate in m", "[a, d]"),
    number_pair("actuators.cylinder2", "rod_end", cylinder<1, &sim::Cylinder::rod_end>,
                Bound{-100, 100}, "m", "none",
                "its pivot on boom 2: s along it from its root, d along its normal n2",
                "a coordinate in m", "[s, d]")
        .rule("a moment arm of at least 0.01 m over the motion"),
    number("actuators.cylinder2", "bore", cylinder<1, &sim::Cylinder::bore>, Bound{0, 10, true},
           "m", "none", "the piston's diameter"),
    number("actuators.cylinder2", "rod", cylinder<1, &sim::Cylinder::rod>, Bound{0, 10, true}, "m",
           "none", "the rod's diameter")
        .rule("below `bore`"),
    number_pair("actuators.cylinder2", "stroke", cylinder<1, &sim::Cylinder::stroke>,
                Bound{0, 1000, true}, "m", "none", "the pin-to-pin length limits (end stops)",
                "a length in m", "[L_min, L_max]")
        .rule("L_min < L_max, holding the initial pose and the reference's"),
    inline_table("actuators", "hydraulics", "the values below",
                 "the pump, tank, valve and oil, shared by both cylinders")
        .kinds("hydraulic"),
    number("actuators.hydraulics", "supply_pressure",
           supply<&sim::HydraulicSupply::supply_pressure>, Bound{0, 1e9, true}, "Pa", "`25e6`",
           "the pump's pressure p_S")
        .rule("above `tank_pressure`, at most `relief_pressure`"),
    number("actuators.hydraulics", "tank_pressure", supply<&sim::HydraulicSupply::tank_pressure>,
           Bound{0, 1e9}, "Pa", "`0`", "the tank's pressure p_T (absolute)"),
    number("actuators.hydraulics", "relief_pressure",
           supply<&sim::HydraulicSupply::relief_pressure>, Bound{0, 1e9, true}, "Pa", "`28e6`",
           "each chamber's relief to tank: it cracks at 0.95 of this and passes 5 times the "
           "valve's rated flow at it"),
    number("actuators.hydraulics", "bulk_modulus", supply<&sim::HydraulicSupply::bulk_modulus>,
           Bound{0, 1e12, true}, "Pa", "`1e9`", "the oil's effective bulk modulus, hoses included"),
    number("actuators.hydraulics", "dead_volume", supply<&sim::HydraulicSupply::dead_volume>,
           Bound{0, 10, true}, "m^3", "`1e-3`",
           "each chamber's volume at its stroke end, hoses included"),
    number("actuators.hydraulics", "valve_rated_flow",
           supply<&sim::HydraulicSupply::valve_rated_flow>, Bound{0, 10, true}, "m^3/s",
           "`1.6667e-3` (100 l/min)", "the valve's flow at full opening and the rated drop"),
    number("actuators.hydraulics", "valve_rated_drop",
           supply<&sim::HydraulicSupply::valve_rated_drop>, Bound{0, 1e9, true}, "Pa", "`3.5e6`",
           "the pressure drop per metering edge at which the rated flow is given"),
    number("actuators.hydraulics", "valve_bandwidth",
           supply<&sim::HydraulicSupply::valve_bandwidth>, Bound{0, 1e5, true}, "Hz", "`20`",
           "the spool as a first-order lag"),
    number("actuators.hydraulics", "leakage", supply<&sim::HydraulicSupply::leakage>, Bound{0, 1},
           "m^3/(s Pa)", "`0`", "internal leakage from A to B"),
    inline_table("actuators.hydraulics", "friction", "`{ viscous = 0, coulomb = 0 }`",
                 "on each piston: viscous, and Coulomb smoothed as tanh(L_dot / 1 mm/s)"),
    number("actuators.hydraulics.friction", "viscous", friction<&sim::PistonFriction::viscous>,
           Bound{0, 1e12}, "N s/m", "`0`", "viscous friction"),
    number("actuators.hydraulics.friction", "coulomb", friction<&sim::PistonFriction::coulomb>,
           Bound{0, 1e9}, "N", "`0`", "Coulomb friction"),
    number_or_auto("actuators.hydraulics", "force_gain", supply<&sim::HydraulicSupply::force_gain>,
                   Bound{0, 1, true}, "1/N", "`\"auto\"`",
                   "the inner loop's force feedback (spool per newton); auto: damping ratio 0.7 "
                   "on each cylinder's hydraulic mode at the initial pose, the force loop's "
                   "crossover at most half the spool's bandwidth"),
};

}  // namespace boomsim::server::key_makers
