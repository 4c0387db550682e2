// The job language's keys, one row each (job_keys.h).
#include "server/job/job_keys.h"

#include <algorithm>

#include "server/job/job_key_makers.h"
#include "server/job/job_keys_actuators.h"
#include "server/job/key_slots.h"

namespace boomsim::server {
namespace {

using namespace key_makers;  // NOLINT(google-build-using-namespace): the table's vocabulary
using key_slots::field, key_slots::item, key_slots::nested, key_slots::flagged;
using key_slots::reference_kind, key_slots::shaper_frequency;

using Vehicle = sim::VehicleParameters;
using Initial = sim::InitialState;
using Controller = sim::ControllerSettings;
using Sensors = sim::SensorSettings;
using Disturbance = sim::DisturbanceSettings;
using Solver = sim::SolverSettings;
using Envelope = sim::EnvelopeSettings;
using Chassis = sim::ChassisParameters;
using Video = render::VideoSpec;

// A joint range of the top-level [vehicle] (not [controller.model]'s).
constexpr Row joint_range(Text name, Member member, Text meaning) {
  return angle_range("vehicle", name, member, kAngle, "rad", "none", meaning)
      .kinds("top-level")
      .rule("top-level `[vehicle]` only")
      .comment("along a path and during the run")
      .read_rank(-1);
}
constexpr Text kJointLimits =
    "joint limits, checked along a platform path (each segment at 400 points and its ends) and at "
    "every sample of the run (`[envelope]`)";

constexpr std::string_view kBaselineGains =
    "the baselines' gains; the defaults give the rigid error dynamics ë + 40 ė + 401 e = 0, the "
    "same as law (6)'s at c1 = c2 = 20 (ω 20 1/s, ζ 1): a fair match";
constexpr std::string_view kDrag =
    "the basket's drag ½ ρ Cd A \\|v\\| v, v the air relative to the basket";
constexpr std::string_view kPathLimits =
    "`platform-path`: the platform's speed and acceleration limits (EN 280 uses 0.4 m/s); each "
    "segment is as fast as they allow";
constexpr std::string_view kSampled = "needs `sample_period` > 0";

// In the order the parser lists a table's keys; a key whose meaning, unit or message differs by
// kind has a row for each (reference.start_time, controller.kp).
constexpr JobKey kKeysBeforeActuators[] = {
    custom("", "name", field<&Job::name>, "`\"paper\"`", "names the output folder")
        .accepted(kNameRule),
    custom("", "outputs", field<&Job::outputs>, "`[\"csv\", \"figures\", \"video\", \"report\"]`",
           "what `boomsim run` (and so the daemon) writes; `--only` overrides. "
           "`metrics.json` and `manifest.json` are always written")
        .accepted("distinct values of those")
        .comment("what `boomsim run` writes"),
    // [vehicle]; [controller.model] takes the same rows but the ranges.
    choice("vehicle", "model", field<&Vehicle::model>, "`\"paper\"`",
           "equations as printed; with the two errata corrections (energy-consistent); the "
           "complete assumed-mode Lagrangian (modal gravity, q-dependent inertia)"),
    choice("vehicle", "modes", field<&Vehicle::modes>, "`\"pinned-pinned\"`",
           "the booms' assumed modes: the paper's sin(iπs/l), zero at both ends of each boom "
           "(the platform never sways); or each boom's first two cantilever modes, clamped at "
           "its root with what it carries at its tip (docs/MODEL.md)")
        .rule("`\"clamped-free\"` needs `model = \"full\"`"),
    number("vehicle", "l1", field<&Vehicle::l1>, kLength, "m", "`7.5`", "boom 1's length"),
    number("vehicle", "l2", field<&Vehicle::l2>, kLength, "m", "`8.5`", "boom 2's length"),
    number("vehicle", "m1", field<&Vehicle::m1>, kMass, "kg", "`650`", "boom 1's mass"),
    number("vehicle", "m2", field<&Vehicle::m2>, kMass, "kg", "`550`", "boom 2's mass"),
    number("vehicle", "load", field<&Vehicle::load>, kLoad, "kg", "`150`",
           "platform and load at the tip"),
    number("vehicle", "g", field<&Vehicle::g>, kGravity, "m/s^2", "`9.8`", "gravity"),
    number("vehicle", "EI1", field<&Vehicle::EI1>, kStiffness, "N m^2", "`6e8`",
           "boom 1's bending stiffness"),
    number("vehicle", "EI2", field<&Vehicle::EI2>, kStiffness, "N m^2", "`5e8`",
           "boom 2's bending stiffness"),
    number_pair("vehicle", "damping", field<&Vehicle::damping>, kDampingRatio, "", "`[0, 0]`",
                "modal damping ratio ζ", "a modal damping ratio", "[boom1, boom2]")
        .comment("modal damping ratio of boom 1, boom 2"),
    joint_range("theta1_range", field<&sim::JointRanges::theta1>, kJointLimits),
    joint_range("theta2_range", field<&sim::JointRanges::theta2>, kJointLimits),
    joint_range("joint2_range", field<&sim::JointRanges::joint2>,
                "joint 2's limits on the relative angle θ2 − θ1, checked during the run")
        .comment("during the run"),
    inline_table("vehicle", "chassis", "none",
                 "the chassis and turntable on their outriggers, for the support reactions and "
                 "the stability margin ([docs/VEHICLE.md](docs/VEHICLE.md))")
        .kinds("top-level")
        .rule("top-level `[vehicle]` only")
        .read_rank(-1),
    number("vehicle.chassis", "mass", field<&Chassis::mass>, Bound{0, 1e7}, "kg", "`0`",
           "chassis and turntable (0: not modelled, no reactions)"),
    number_pair("vehicle.chassis", "cog", field<&Chassis::cog>, Bound{-100, 100}, "m", "`[0, -1]`",
                "their centre of gravity from the boom foot", "a coordinate in m", "[x, y]"),
    number_pair("vehicle.chassis", "supports", field<&Chassis::supports>, Bound{-100, 100}, "m",
                "`[-2.5, 2.5]`",
                "the x of the rear and front pads (the tipping lines), at the "
                "height of `envelope.ground`",
                "an x in m", "[x_rear, x_front]")
        .rule("x_rear < x_front"),
    // [initial]: each angle or modal coordinate is checked with its rate.
    number("initial", "theta1", item<&Initial::x1, 0>, kAngle, "rad", "`2.0943951023931953` (2π/3)",
           "boom angles from the horizontal"),
    number("initial", "theta2", item<&Initial::x1, 1>, kAngle, "rad", "`0.52`",
           "boom angles from the horizontal")
        .read_rank(1),
    number("initial", "q11", item<&Initial::x1, 2>, kDeflection, "m", "`0`", "modal coordinates")
        .read_rank(2),
    number("initial", "q12", item<&Initial::x1, 3>, kDeflection, "m", "`0`", "modal coordinates")
        .read_rank(3),
    number("initial", "q21", item<&Initial::x1, 4>, kDeflection, "m", "`0`", "modal coordinates")
        .read_rank(4),
    number("initial", "q22", item<&Initial::x1, 5>, kDeflection, "m", "`0`", "modal coordinates")
        .read_rank(5),
    number("initial", "theta1_dot", item<&Initial::x2, 0>, kRate, "rad/s", "`0`", "their rates"),
    number("initial", "theta2_dot", item<&Initial::x2, 1>, kRate, "rad/s", "`0`", "their rates")
        .read_rank(1),
    number("initial", "q11_dot", item<&Initial::x2, 2>, kRate, "m/s", "`0`", "their rates")
        .read_rank(2),
    number("initial", "q12_dot", item<&Initial::x2, 3>, kRate, "m/s", "`0`", "their rates")
        .read_rank(3),
    number("initial", "q21_dot", item<&Initial::x2, 4>, kRate, "m/s", "`0`", "their rates")
        .read_rank(4),
    number("initial", "q22_dot", item<&Initial::x2, 5>, kRate, "m/s", "`0`", "their rates")
        .read_rank(5),
    // Read after [reference] (its IK takes the path's elbow); the resolved job has the angles.
    custom("initial", "platform", nullptr, "absent",
           "the initial pose from the platform's position (the path's elbow, or up)")
        .accepted("`[x, y]` within reach; not with `theta1`, `theta2`")
        .unit("m"),
    // Read with initial.platform; compile writes the sag into the q's (the resolved job has them).
    custom("initial", "deflection", nullptr, "`\"zero\"`",
           "`\"zero\"`: the booms start straight unless the q's are given; `\"static\"`: at "
           "their static sag at the initial pose, held by the joints' torques as the torque map "
           "applies them (the q's solving the equations at rest, written into the resolved job)")
        .accepted("`\"zero\"`, `\"static\"`; `\"static\"` not with `q11` ... `q22`, and needs "
                  "`[controller] actuation = \"joints\"`"),
    // [reference]: the kind's struct among reference_targets; problems come as the rows are
    // read (the path's keys, then the waypoints, then the shaper's), lines as written.
    kind("reference", reference_kind, "`\"paper-ramp\"`",
         "the paper's r = [2π/3, πt/180, 0, 0, 0, 0] (takes no other key); a ramp; a "
         "rest-to-rest quintic move; a path of the platform")
        .accepted("`\"paper-ramp\"`, `\"ramp\"`, `\"quintic\"`, `\"platform-path\"`"),
    number("reference", "theta1", field<&sim::Ramp::theta1>, kAngle, "rad", "`2π/3`",
           "`ramp`: values at t = 0")
        .kinds("ramp"),
    number("reference", "theta2", field<&sim::Ramp::theta2>, kAngle, "rad", "`0`",
           "`ramp`: values at t = 0")
        .kinds("ramp"),
    number("reference", "theta1_rate", field<&sim::Ramp::theta1_rate>, kRate, "rad/s", "`0`",
           "`ramp`: rates")
        .kinds("ramp"),
    number("reference", "theta2_rate", field<&sim::Ramp::theta2_rate>, kRate, "rad/s", "`π/180`",
           "`ramp`: rates")
        .kinds("ramp"),
    number("reference", "theta1_start", field<&sim::Quintic::theta1_start>, kAngle, "rad", "`2π/3`",
           "`quintic`: θ1 before and after the move")
        .kinds("quintic"),
    number("reference", "theta1_end", field<&sim::Quintic::theta1_end>, kAngle, "rad", "`2π/3`",
           "`quintic`: θ1 before and after the move")
        .kinds("quintic"),
    number("reference", "theta2_start", field<&sim::Quintic::theta2_start>, kAngle, "rad", "`0.52`",
           "`quintic`: θ2 before and after")
        .kinds("quintic"),
    number("reference", "theta2_end", field<&sim::Quintic::theta2_end>, kAngle, "rad", "`0.8`",
           "`quintic`: θ2 before and after")
        .kinds("quintic"),
    number("reference", "start_time", field<&sim::Quintic::start_time>, kTime, "s", "`0`",
           "`quintic`: when the move happens")
        .kinds("quintic")
        .rule("before `duration`"),
    number("reference", "end_time", field<&sim::Quintic::end_time>, kTime, "s", "`10`",
           "`quintic`: when the move happens")
        .kinds("quintic")
        .rule("later than `start_time`"),
    custom("reference", "waypoints", field<&sim::PlatformPath::waypoints>, "none (required)",
           "`platform-path`: the platform's straight segments, in `trajectory.csv`'s "
           "platform coordinates (boom plane, from the boom foot)")
        .kinds("platform-path")
        .accepted("2 to 1000 points `[x, y]`, each within ±1e4 and within reach (\\|l1 − l2\\| < "
                  "\\|p\\| < l1 + l2), every segment keeping \\|sin(θ1 − θ2)\\| ≥ 0.1 (checked "
                  "exactly)")
        .unit("m")
        .comment("m, from the boom foot")
        .read_rank(1),
    choice("reference", "profile", field<&sim::PlatformPath::profile>, "`\"quintic\"`",
           "`platform-path`: each segment's time law (rest to rest; the quintic smooth to "
           "the second derivative)")
        .kinds("platform-path")
        .accepted("`\"quintic\"`, `\"trapezoid\"`"),
    number("reference", "max_speed", field<&sim::PlatformPath::max_speed>, Bound{0, 100, true},
           "m/s", "`0.4`", kPathLimits)
        .kinds("platform-path"),
    number("reference", "max_accel", field<&sim::PlatformPath::max_accel>, Bound{0, 1000, true},
           "m/s^2", "`0.5`", kPathLimits)
        .kinds("platform-path"),
    custom("reference", "segment_times", field<&sim::PlatformPath::segment_times>, "absent",
           "`platform-path`: each segment's duration instead")
        .kinds("platform-path")
        .accepted("one duration a segment, each > 0, ≤ 1e6, within the limits")
        .unit("s")
        .comment("s")
        .absent_when_empty(),
    number("reference", "dwell", field<&sim::PlatformPath::dwell>, kTime, "s", "`0`",
           "`platform-path`: the wait at each intermediate waypoint")
        .kinds("platform-path"),
    number("reference", "start_time", field<&sim::PlatformPath::start_time>, kTime, "s", "`0`",
           "`platform-path`: when the first segment starts")
        .kinds("platform-path")
        .rule("before `duration`"),
    custom("reference", "elbow", field<&sim::PlatformPath::elbow>, "the initial pose's",
           "`platform-path`: the knuckle above (θ1 > θ2) or below the line from the foot to "
           "the platform")
        .kinds("platform-path")
        .accepted("`\"up\"`, `\"down\"`"),
    choice("reference", "shaper", field<&sim::Shaping::shaper>, "`\"none\"`",
           "`quintic`, `platform-path`: convolve the reference (a platform path: in the "
           "platform's space) with a shaper's impulses")
        .kinds("quintic platform-path")
        .accepted("`\"none\"`, `\"zv\"`, `\"zvd\"`, `\"ei\"`")
        .comment("none, zv, zvd or ei")
        .read_rank(2),
    number_or_auto("reference", "shaper_frequency", shaper_frequency, Bound{0, 1e4, true}, "Hz",
                   "`1`",
                   "the mode to cancel; `\"auto\"`: the loop's lowest lightly damped mode, "
                   "linearised at the initial state (the resolved job holds the number)")
        .kinds("quintic platform-path")
        .with<&JobKey::what>("a frequency in Hz")
        .rule("with a shaper, its last impulse within `duration`")
        .comment("Hz")
        .read_rank(3),
    number("reference", "shaper_damping", field<&sim::Shaping::damping>, kDampingRatio, "",
           "boom 2's `damping` (auto: the mode's)", "its damping ratio")
        .kinds("quintic platform-path")
        .rule("below 1 for a shaper")
        .read_rank(2),
    // [controller]: law (6)'s gains are checked before the keys of every kind, a baseline's after.
    kind("controller", field<&Controller::kind>, "`\"backstepping\"`",
         "law (6) of the paper; joint PD with gravity compensation; computed torque on the "
         "rigid two-link model; or no control (Q = 0). The baselines apply Q1, Q2 only "
         "(`actuation` defaults to, and must be, `\"joints\"`)"),
    custom("controller", "actuation", field<&Controller::actuation>, "`\"full\"`",
           "all six Q applied (the paper); only the joint torques Q1, Q2 (a real vehicle)")
        .rule("`\"joints\"` with `pd` and `computed-torque`")
        .write_rank(1),
    choice("controller", "torque_map", field<&Controller::torque_map>,
           "`\"pins\"` (with `actuation = \"joints\"`)",
           "joints only: the commands U1, U2 as motor torques at the pins (τ2 = U2 at the "
           "knuckle, τ1 = U1 + U2 at the turntable), which also drive the modes; or on the chord "
           "angles alone (boomsim's earlier map: not physical, kept for comparison)")
        .write_rank(1),
    number("controller", "sample_period", field<&sim::Draft::sample_period>, kTime, "s", "`0`",
           "0: the law acts continuously; > 0: it is evaluated every period and held "
           "(zero-order hold)")
        .rule("less than `duration`; at most `max_steps` ticks")
        .comment("0 = continuous")
        .write_rank(1),
    number("controller", "delay", field<&sim::Draft::delay>, kTime, "s", "`0`",
           "each command reaches the drives this long after its sample")
        .rule("less than `duration`; needs `sample_period` > 0")
        .comment("sample to application")
        .write_rank(1),
    custom("controller", "model", nullptr, "the plant's values",
           "the controller's own model, to simulate model uncertainty (e.g. plant `load = "
           "200`, controller `load = 150`)")
        .accepted("a table of any `[vehicle]` key but the ranges"),
    number("controller", "c1", field<&Controller::c1>, kGain, "1/s", "`20`", "backstepping gains")
        .kinds("backstepping none")
        .read_rank(-1),
    number("controller", "c2", field<&Controller::c2>, kGain, "1/s", "`20`", "backstepping gains")
        .kinds("backstepping none")
        .read_rank(-1),
    number_pair("controller", "kp", field<&Controller::kp>, kGain, "N m/rad",
                "401 × the rigid inertia each joint sees at the initial pose", kBaselineGains,
                "a gain in N m/rad", "[joint1, joint2]")
        .kinds("pd"),
    number_pair("controller", "kp", field<&Controller::kp>, kGain, "1/s^2", "`[401, 401]`",
                kBaselineGains, "a gain in 1/s^2", "[joint1, joint2]")
        .kinds("computed-torque"),
    number_pair("controller", "kd", field<&Controller::kd>, Bound{0, 1e12}, "N m s/rad",
                "40 × the rigid inertia each joint sees at the initial pose", kBaselineGains,
                "a gain in N m s/rad", "[joint1, joint2]")
        .kinds("pd"),
    number_pair("controller", "kd", field<&Controller::kd>, Bound{0, 1e12}, "1/s", "`[40, 40]`",
                kBaselineGains, "a gain in 1/s", "[joint1, joint2]")
        .kinds("computed-torque"),
    number_pair("controller", "ki", field<&Controller::ki>, Bound{0, 1e12}, "N m/(rad s)",
                "`[0, 0]`",
                "a discrete integral of the joint error, clamped so that \\|ki ∫e\\| ≤ "
                "integral_limit (anti-windup; 0: no clamp)",
                "a gain in N m/(rad s), 0 for none", "[joint1, joint2]")
        .kinds("pd")
        .rule(kSampled),
    number_pair("controller", "integral_limit", field<&Controller::integral_limit>, kTorque, "N m",
                "`[0, 0]`", "the clamp of `ki`'s integral (0: none)",
                "the most torque the integral may add [N m], 0 for no clamp", "[joint1, joint2]")
        .kinds("pd")
        .comment("0 = no clamp"),
    boolean("controller", "gravity_compensation", field<&Controller::gravity_compensation>,
            "`true`", "add the rigid booms' gravity torques")
        .kinds("pd"),
    custom("controller", "library", nested<&Controller::plugin, &sim::PluginSettings::library>,
           "none",
           "the plug-in's shared object (include/boomsim/controller_plugin.h, "
           "[docs/PLUGINS.md](docs/PLUGINS.md)); the resolved job gives its absolute path")
        .kinds("plugin")
        .accepted("a path, relative to the job file, of a library of ABI 1"),
    custom("controller", "sha256", nested<&Controller::plugin, &sim::PluginSettings::sha256>,
           "the library's",
           "the library's SHA-256, recorded by the resolved job: a run refuses a library that "
           "changed since")
        .kinds("plugin")
        .accepted("64 lower-case hex digits"),
    number("controller", "step_timeout",
           nested<&Controller::plugin, &sim::PluginSettings::step_timeout>, Bound{0, 3600, true},
           "s", "`1`", "a step that takes longer fails the run (exit 3)")
        .kinds("plugin"),
    custom("controller", "parameters", nullptr, "none",
           "numbers handed to the plug-in's create, in key order (by name)")
        .kinds("plugin")
        .accepted("a table of names to finite numbers"),
};

// [sensors] on, then the rest of the sections.
constexpr JobKey kKeysAfterActuators[] = {
    inline_table("sensors", "sigma", "`{ theta = 0, theta_dot = 0, q = 0, q_dot = 0 }`",
                 "white Gaussian noise on angles, their rates, modal coordinates (strain gauges) "
                 "and theirs, one draw per controller sample")
        .rule(kSampled),
    integer("sensors", "seed", field<&Sensors::seed>, kSeeds, "", "`1`",
            "the noise generator's seed: the same seed gives the same run bit for bit"),
    integer("sensors", "counts_per_rev", field<&Sensors::counts_per_rev>, IntegerBound{0, 1L << 40},
            "", "`0`", "encoder resolution on θ (0: exact)")
        .rule(kSampled)
        .comment("0 = exact angles"),
    choice("sensors", "joint_angle", field<&Sensors::joint_angle>,
           "`\"root-tangent\"` with torques at the pins, else `\"chord\"`",
           "the model's θ_j (the paper), or the bent boom's tangent at its joint, θ_j + Σ_i "
           "(iπ/l_j) q_ji with pinned-pinned modes, θ_j itself with clamped-free ones (what a "
           "joint encoder reads)")
        .comment("chord or root-tangent"),
    number("sensors.sigma", "theta", field<&Sensors::sigma_theta>, Bound{0, 1}, "rad", "`0`",
           "noise on the angles")
        .rule(kSampled),
    number("sensors.sigma", "theta_dot", field<&Sensors::sigma_theta_dot>, Bound{0, 10}, "rad/s",
           "`0`", "noise on the angle rates")
        .rule(kSampled),
    number("sensors.sigma", "q", field<&Sensors::sigma_q>, Bound{0, 1}, "m", "`0`",
           "noise on the modal coordinates")
        .rule(kSampled),
    number("sensors.sigma", "q_dot", field<&Sensors::sigma_q_dot>, Bound{0, 100}, "m/s", "`0`",
           "noise on their rates")
        .rule(kSampled),
    number("disturbance", "wind_speed", field<&Disturbance::wind_speed>, Bound{-100, 100}, "m/s",
           "`0`", "horizontal wind in the boom plane, + along x")
        .comment("+ along x"),
    number("disturbance", "wind_start", field<&Disturbance::wind_start>, kTime, "s", "`0`",
           "when the wind begins")
        .rule("before the end"),
    number("disturbance", "gust_amplitude", field<&Disturbance::gust_amplitude>, Bound{-100, 100},
           "m/s", "`0`", "a sinusoidal gust on the wind"),
    number("disturbance", "gust_period", field<&Disturbance::gust_period>, kTime, "s", "`0`",
           "the gust's period")
        .rule("> 0 with an amplitude, and at least 4 `sample_interval`s"),
    number("disturbance", "basket_area", field<&Disturbance::basket_area>, Bound{0, 100}, "m^2",
           "`2`", kDrag),
    number("disturbance", "drag_coefficient", field<&Disturbance::drag_coefficient>, Bound{0, 10},
           "", "`1.2`", kDrag),
    number("disturbance", "air_density", field<&Disturbance::air_density>, Bound{0, 10}, "kg/m^3",
           "`1.225`", kDrag),
    number("disturbance", "boom_area_per_length", field<&Disturbance::boom_area_per_length>,
           Bound{0, 10}, "m^2/m", "`0`",
           "the booms' drag per metre from the wind's normal component (0: the booms catch "
           "no wind)"),
    custom("disturbance", "payload_steps", field<&Disturbance::payload_steps>, "`[]`",
           "the plant's load from each time on; the controller's model keeps its own")
        .accepted("up to 1000 `{ time = s, load = kg }`, in increasing time within the run")
        .comment("the plant's load from each time on"),
    number("disturbance.payload_steps", "time", field<&sim::PayloadStep::time>, kTime, "s",
           "none (required)", "when the step happens")
        .rule("within the run, increasing from step to step"),
    number("disturbance.payload_steps", "load", field<&sim::PayloadStep::load>, kLoad, "kg",
           "none (required)", "the plant's load from then on"),
    // [simulation]: bounds a run can meet. A duration below a microsecond or an atol in the
    // denormals (1e-320) passed validation and always failed in the solver; below atol = 1e-20
    // the paper job needs more than max_steps even for 0.1 s (1e-22 fails at t = 0.03 s).
    number("envelope", "ground", field<&Envelope::ground>, Bound{-1e4, 1e4}, "m", "`-2`",
           "the ground's height (the boom foot at 0): no point of the booms may go below it"),
    number("envelope", "platform_speed", field<&Envelope::platform_speed>, Bound{0, 1e4}, "m/s",
           "`0`", "the platform's true speed at most this (0: none; EN 280's limit is 0.4)")
        .comment("0 = none"),
    number("envelope", "platform_accel", field<&Envelope::platform_accel>, Bound{0, 1e6}, "m/s^2",
           "`0`", "the platform's true acceleration at most this (0: none)")
        .comment("0 = none"),
    number("envelope", "min_stability_margin", field<&Envelope::min_stability_margin>, Bound{-1, 1},
           "", "`0`",
           "the smaller support reaction over the total weight at least this (with "
           "`[vehicle.chassis]`; below 0 the vehicle tips)"),
    choice("envelope", "on_violation", field<&Envelope::on_violation>, "`\"stop\"`",
           "end the run at the first sample outside the envelope (exit 5, every output written up "
           "to then); or run on and list every limit crossed")
        .comment("stop or warn"),
    number("envelope", "overload_factor", field<&Envelope::overload_factor>, Bound{1, 10}, "",
           "`1.25`",
           "`boomsim stability`: the rated load (`vehicle.load`) times this in its load cases "
           "(EN 280's style; check the standard that applies)"),
    number("envelope", "manual_force", field<&Envelope::manual_force>, Bound{0, 1e5}, "N", "`200`",
           "`boomsim stability`: a horizontal force at the platform in its load cases, toward "
           "each pad (0: none)"),
    number("envelope", "wind_speed", field<&Envelope::case_wind_speed>, Bound{0, 100}, "m/s",
           "`12.5`",
           "`boomsim stability`: wind on the basket and the booms in its load cases, toward each "
           "pad, with `[disturbance]`'s areas and drag (0: none)"),
    number("envelope", "stability_step", field<&Envelope::stability_step>, Bound{1e-4, 1e6}, "s",
           "`0.1`", "`boomsim stability`: the spacing of the poses along the reference")
        .rule("at most 100,000 poses over the duration (`boomsim stability` refuses more)"),
    number("simulation", "duration", field<&Solver::duration>, Bound{1e-6, 1e6}, "s", "`20`",
           "simulated time")
        .read_rank(-1),
    number("simulation", "sample_interval", field<&Solver::sample_interval>, Bound{0, 1e6, true},
           "s", "`0.01`",
           "output sample spacing; samples come from the method's dense output (erk: a step "
           "of the same method to the sample time), so the steps, and the results, do not "
           "depend on it")
        .rule("at most `duration`; at most 2,000,000 samples")
        .read_rank(-1),
    choice("simulation", "method", field<&Solver::method>, "`\"auto\"`",
           "the integrator. `bdf`, `adams`: CVODE's multistep methods (Newton iteration with "
           "a direct solve of the 6x6 reduced system); `erk`: explicit embedded Runge-Kutta "
           "(ARKODE's tables); `auto` picks `bdf` or `erk` per run from the linearised loop "
           "and records the pick and its figures in `manifest.json` (see "
           "[Integrators](docs/INTEGRATORS.md))")
        .comment("auto, bdf, adams or erk")
        .read_rank(-1),
    // bdf's orders are 1-5, adams' 1-12 (with auto the bound is bdf's, the method auto may pick
    // that has one); erk's order is its table's.
    custom("simulation", "max_order", field<&Solver::max_order>, "`0`",
           "the highest order the multistep method may use; 0: its own (5, 12)")
        .rule("0 to 12 with `adams`, 0 with `erk`")
        .comment("bdf, adams; 0 = the method's highest")
        .integers(IntegerBound{0, 5}),
    choice("simulation", "erk_table", field<&Solver::erk_table>, "`\"fehlberg-13-7-8\"`",
           "the table of `erk` (and of `auto` when it picks `erk`): orders 5, 6 and 8")
        .read_rank(-1),
    number("simulation", "rtol", field<&Solver::rtol>, Bound{1e-14, 0.1}, "", "`1e-8`",
           "relative tolerance"),
    number("simulation", "atol", field<&Solver::atol>, Bound{1e-20, 1}, "", "`1e-10`",
           "absolute tolerance (below 1e-20 no run finishes)"),
    number("simulation", "max_step", field<&Solver::max_step>, kTime, "s", "`0`",
           "largest internal step (0: no limit)")
        .comment("0 = no limit"),
    // Each step is a row of steps.csv (about 35 bytes) and 24 bytes of memory while the run
    // lasts: 20 million steps are 700 MB of file and 480 MB of memory, the most a job may ask for.
    custom("simulation", "max_steps", field<&Solver::max_steps>, "`2000000`",
           "internal steps allowed over the whole run; more is a solver failure (exit 3). "
           "Each step is a row of `steps.csv` (about 35 bytes) and 24 bytes of memory, so "
           "this bounds both")
        .integers(IntegerBound{1, kMaxSteps})
        .read_rank(1),
    number("simulation", "divergence_deflection", field<&Solver::divergence_deflection>,
           Bound{0, 10}, "", "`0.1`",
           "a boom deflecting more than this fraction of its length (the exact peak of its "
           "two modes, checked after every internal step) ends the run as diverged (exit 3, "
           "the message names the boom, the deflection and where): an unstable loop stops "
           "within a fraction of a second instead of grinding on to `max_steps`. An "
           "`[initial]` deflection already past it is a validation error (0: never)")
        .comment("of a boom's length: more ends the run as diverged; 0 = never"),
    custom("csv", "columns", field<&Job::csv_columns>, "`[]`",
           "columns `trajectory.csv` adds after its own, each from the model at the sample "
           "(never by differences of samples): `cross_track` (the platform's distance from its "
           "path, m) and `along_track` (its closest point's arc less the reference's, m), for "
           "a `platform-path` reference; `platform_speed`, `platform_accel` (the norms of the "
           "platform's true velocity J(x1) x1' and acceleration J x1'' + J' x1', m/s, m/s^2) "
           "and their components `platform_vx`, `platform_vy`, `platform_ax`, `platform_ay`; "
           "`platform_error` (its distance from the reference position, m); `joint2` (θ2 − θ1, "
           "rad); `sway_x`, `sway_y` (its displacement from the rigid kinematics, m: written "
           "anyway with clamped-free booms, zero with pinned-pinned ones)")
        .accepted("distinct values of `\"cross_track\"`, `\"along_track\"`, `\"platform_speed\"`, "
                  "`\"platform_accel\"`, `\"platform_vx\"`, `\"platform_vy\"`, "
                  "`\"platform_ax\"`, `\"platform_ay\"`, `\"platform_error\"`, `\"joint2\"`, "
                  "`\"sway_x\"`, `\"sway_y\"`")
        .rule("`cross_track`, `along_track` need `reference.kind = \"platform-path\"`"),
    custom("figures", "sets", field<&render::FigureSpec::sets>, "`[\"paper\"]`",
           "which figures a run draws (`vehicle`: the joint torques applied and commanded "
           "with the limits, the wind force, the feedback error; `sway`: the platform's sway "
           "and the booms' tip deflections against time, for clamped-free booms; with "
           "pinned-pinned ones its figures say that the platform does not sway; "
           "`stability`: the outrigger pads' reactions; `hydraulics`: the chamber pressures "
           "with the relief, the spools, the cylinder speeds with the valves' limits and the "
           "lengths with the strokes, for hydraulic drives; without cylinders its figures say "
           "so)")
        .accepted("distinct values of `\"paper\"`, `\"modes\"`, `\"forces\"`, `\"energy\"`, "
                  "`\"solver\"`, `\"vehicle\"`, `\"sway\"`, `\"stability\"`, "
                  "`\"hydraulics\"`"),
    custom("figures", "formats", field<&render::FigureSpec::formats>, "`[\"png\", \"svg\"]`",
           "the files each figure is written as: PNG (with the dpi recorded) and SVG")
        .accepted("distinct values of `\"png\"`, `\"svg\"`"),
    integer("figures", "width", nested<&render::FigureSpec::canvas, &render::Canvas::width>,
            IntegerBound{200, 8000}, "px", "`1600`", "size"),
    integer("figures", "height", nested<&render::FigureSpec::canvas, &render::Canvas::height>,
            IntegerBound{200, 8000}, "px", "`1000`", "size"),
    integer("figures", "dpi", nested<&render::FigureSpec::canvas, &render::Canvas::dpi>,
            IntegerBound{50, 1200}, "", "`200`",
            "sets the text size in points and the PNG's recorded resolution"),
    integer("figures", "png_compression",
            nested<&render::FigureSpec::canvas, &render::Canvas::png_compression>,
            IntegerBound{0, 9}, "", "`1`",
            "zlib's level for the PNGs: at 1, OpenCV's fast path (the Sub filter on every row), "
            "the six paper figures' PNGs encode 2.4 times faster than libpng's own filter choice, "
            "for 672 kB against 536 kB (399 kB at 6); 9 is the smallest and slowest"),
    // [video]: H.264 yuv420p halves the colour planes, so its frame needs even sizes.
    custom("video", "width", field<&Video::width>, "`1280`",
           "frame size (H.264 yuv420p needs even sizes)")
        .rule("even")
        .comment("even")
        .unit("px")
        .integers(IntegerBound{64, 3840}),
    custom("video", "height", field<&Video::height>, "`720`",
           "frame size (H.264 yuv420p needs even sizes)")
        .rule("even")
        .comment("even")
        .unit("px")
        .integers(IntegerBound{64, 2160}),
    integer("video", "fps", field<&Video::fps>, IntegerBound{1, 120}, "", "`30`",
            "frames per second of video"),
    number_or_auto(
        "video", "speed", flagged<&Video::speed, &Video::auto_speed>, Bound{1e-3, 1e3},
        "simulated s per video s", "`1`",
        "the video lasts duration / speed (`0.1` slows the 0.3 s transient down tenfold). "
        "`\"auto\"`: the video lasts as long as the run and its clock slows where the "
        "picture changes fast (the tracking errors' and, above 1 µm, the deflections' "
        "rates) and runs fast where nothing happens, at most 20 times faster than its "
        "slowest; the frame shows the real time and the current factor, and "
        "`manifest.json` records every frame's time (`video.frame_times`) and the range "
        "(`slowest`, `fastest`). For the paper job over 5 s, the 0.3 s transient takes 65 "
        "of the 150 frames instead of 9. Not the default: a clock whose pace changes must "
        "be read from the frame")
        .comment("or \"auto\"")
        .read_rank(1),
    number_or_auto(
        "video", "exaggeration", field<&Video::exaggeration>, Bound{0, 1e9, true}, "", "`\"auto\"`",
        "deflections are drawn this many times larger; `\"auto\"` draws the run's largest "
        "deflection as 4 % of its boom's length, at most 1e5 times, and draws the booms "
        "straight when the run's peak deflection is below max(1 µm, 100 · atol), what the "
        "solver resolves (the paper job: \"deflection below 1 um: drawn straight\"). The "
        "factor (0: straight) is on every frame and in `manifest.json`")
        .comment("deflection scale")
        .read_rank(1),
    choice("video", "camera", field<&Video::camera>, "`\"side\"`",
           "side: straight at the boom plane; three-quarter: from the cab side, above; "
           "follow: three-quarter view that tracks the platform")
        .read_rank(3),
    number("video", "fov", field<&Video::fov>, Bound{5, 150}, "degrees", "`40`",
           "vertical field of view")
        .comment("vertical")
        .read_rank(2),
    number_or_auto("video", "distance", field<&Video::distance>, Bound{0.5, 1e4}, "m", "`\"auto\"`",
                   "camera to target; auto fits the whole run in the frame (follow: 14 m)")
        .comment("camera to target")
        .read_rank(1),
    boolean("video", "insets", field<&Video::insets>, "`true`",
            "live plots of e_θ2 and q11 (bottom right) whose cursor follows the frame clock")
        .read_rank(4),
    choice("video", "antialias", field<&Video::antialias>, "`\"fxaa\"`",
           "edge smoothing: with a fixed camera the still background is drawn once with 4x "
           "MSAA and FXAA runs only around what moves (see Speed)")
        .read_rank(3)
        .write_rank(1),
    custom("video", "stills", field<&Video::stills>, "`[0, 0.1, 0.5, duration]`",
           "instants also written as `still_<t>.png` (t to the millisecond)")
        .accepted("up to 64 distinct times from 0 to `duration`, apart by a millisecond")
        .unit("s")
        .read_rank(4)
        .write_rank(1),
    integer("video", "queue_frames", field<&Video::queue_frames>, IntegerBound{2, 64}, "", "`6`",
            "frames rendered ahead of the encoder (memory is this many frames, whatever the "
            "duration)")
        .write_rank(1),
    number("video", "basket_opacity", field<&Video::basket_opacity>, Bound{0.05, 1}, "", "`0.75`",
           "how opaque the basket is drawn: below 1 the platform's path and the reference "
           "show through it where it covers them (1: solid)")
        .comment("below 1 the paths show through the basket")
        .read_rank(2),
};

template <std::size_t... N>
constexpr auto concatenated(const JobKey (&... parts)[N]) {
  std::array<JobKey, (N + ...)> out{};
  std::size_t at = 0;
  ((std::copy(std::begin(parts), std::end(parts), out.begin() + at), at += N), ...);
  return out;
}

constexpr auto kJobKeys = concatenated(kKeysBeforeActuators, kActuatorKeys, kKeysAfterActuators);

constexpr JobSection kJobSections[] = {
    {"vehicle", "", "the plant"},
    {"initial", "", "state at t = 0", "rad, m and their rates", false},
    {"reference", "", "r(t) for θ1, θ2 (the modal references are zero)", "", false},
    {"controller", "", ""},
    {"actuators", "none",
     "the joint drives between the law and the plant ([docs/VEHICLE.md](docs/VEHICLE.md))",
     "0 = none"},
    {"sensors", "exact", "what the controller sees"},
    {"disturbance", "none", "the environment"},
    {"envelope", "", "the vehicle's limits during the run ([docs/VEHICLE.md](docs/VEHICLE.md))"},
    {"simulation", "", ""},
    {"csv", "", "what `trajectory.csv` adds to its own columns"},
    {"figures", "", ""},
    {"video", "", ""},
};

}  // namespace

KeyTargets reference_targets(sim::Reference& reference, sim::Draft& draft) {
  KeyTargets targets(reference, draft);
  targets.set(std::get_if<sim::Ramp>(&reference.form))
      .set(std::get_if<sim::Quintic>(&reference.form))
      .set(reference.path())
      .set(reference.shaping());
  return targets;
}

JobLimitBounds job_limit_bounds() {
  const IntegerBound width = *job_key("video", "width").integers;
  const IntegerBound height = *job_key("video", "height").integers;
  return {Bound{1e-3, job_key("simulation", "duration").bound->hi},
          IntegerBound{width.lo * height.lo, 1'000'000'000}, IntegerBound{1, 1000},
          IntegerBound{1, 1'000'000'000}, *job_key("simulation", "max_steps").integers};
}

std::span<const JobKey> job_keys() {
  return kJobKeys;
}

std::span<const JobSection> job_sections() {
  return kJobSections;
}

bool takes(const JobKey& key, std::string_view kind) {
  if (key.kinds.empty()) return true;
  std::string_view rest = key.kinds;
  while (!rest.empty()) {
    const std::size_t space = rest.find(' ');
    if (rest.substr(0, space) == kind) return true;
    rest = space == std::string_view::npos ? std::string_view{} : rest.substr(space + 1);
  }
  return false;
}

std::vector<const JobKey*> keys_of(std::string_view section, std::string_view kind,
                                   std::int8_t JobKey::*rank) {
  std::vector<const JobKey*> keys;
  for (const JobKey& key : kJobKeys) {
    if (key.section == section && takes(key, kind)) keys.push_back(&key);
  }
  std::stable_sort(keys.begin(), keys.end(),
                   [&](const JobKey* a, const JobKey* b) { return a->*rank < b->*rank; });
  return keys;
}

const JobKey& job_key(std::string_view section, std::string_view name, std::string_view kind) {
  for (const JobKey& key : kJobKeys) {
    if (key.section == section && key.name == name && (kind.empty() || takes(key, kind)))
      return key;
  }
  throw std::logic_error("no job key row " + std::string(section) + "." + std::string(name));
}

std::vector<std::string_view> accepted_keys(std::string_view section, std::string_view kind) {
  std::vector<std::string_view> keys;
  for (const JobKey& key : kJobKeys) {
    if (key.section != section || !takes(key, kind)) continue;
    if (std::find(keys.begin(), keys.end(), key.name) == keys.end()) keys.push_back(key.name);
  }
  if (section.empty()) {
    for (const JobSection& s : kJobSections) keys.push_back(s.name);
  }
  return keys;
}

}  // namespace boomsim::server
