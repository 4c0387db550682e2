// The job language's keys, one row each (job_keys.h).
#include "server/job/job_keys.h"

#include <algorithm>
#include <sstream>

namespace boomsim::server {
namespace {

// In the order the parser lists a table's keys; a key whose meaning differs by kind has a row
// for each (reference.start_time).
constexpr JobKey kJobKeys[] = {
    {"", "name", "", "`\"paper\"`", "1-64 of `A-Z a-z 0-9 - _ .`, not starting with `.` or `-`",
     "names the output folder"},
    {"", "outputs", "", "`[\"csv\", \"figures\", \"video\", \"report\"]`",
     "distinct values of those",
     "what `boomsim run` (and so the daemon) writes; `--only` overrides. `metrics.json` and "
     "`manifest.json` are always written"},
    {"vehicle", "model", "", "`\"paper\"`", "`\"paper\"`, `\"consistent\"`, `\"full\"`",
     "equations as printed; with the two errata corrections (energy-consistent); the complete "
     "assumed-mode Lagrangian (modal gravity, q-dependent inertia)"},
    {"vehicle", "l1", "", "`7.5`", "> 0, ≤ 1000", "boom 1's length [m]"},
    {"vehicle", "l2", "", "`8.5`", "> 0, ≤ 1000", "boom 2's length [m]"},
    {"vehicle", "m1", "", "`650`", "> 0, ≤ 1e7", "boom 1's mass [kg]"},
    {"vehicle", "m2", "", "`550`", "> 0, ≤ 1e7", "boom 2's mass [kg]"},
    {"vehicle", "load", "", "`150`", "≥ 0, ≤ 1e7", "platform and load at the tip [kg]"},
    {"vehicle", "g", "", "`9.8`", "≥ 0, ≤ 1000", "gravity [m/s²]"},
    {"vehicle", "EI1", "", "`6e8`", "> 0, ≤ 1e15", "boom 1's bending stiffness [N·m²]"},
    {"vehicle", "EI2", "", "`5e8`", "> 0, ≤ 1e15", "boom 2's bending stiffness [N·m²]"},
    {"vehicle", "damping", "", "`[0, 0]`",
     "a number (both booms) or `[boom1, boom2]`, each ≥ 0, ≤ 100", "modal damping ratio ζ"},
    {"vehicle", "theta1_range", "top-level", "none",
     "`[lo, hi]` [rad], lo < hi; top-level `[vehicle]` only",
     "joint limits, checked along a platform path (each segment at 400 points and its ends)"},
    {"vehicle", "theta2_range", "top-level", "none",
     "`[lo, hi]` [rad], lo < hi; top-level `[vehicle]` only",
     "joint limits, checked along a platform path (each segment at 400 points and its ends)"},
    {"initial", "theta1", "", "`2.0943951023931953` (2π/3)", "within ±100",
     "boom angles from the horizontal [rad]"},
    {"initial", "theta2", "", "`0.52`", "within ±100", "boom angles from the horizontal [rad]"},
    {"initial", "q11", "", "`0`", "within ±10", "modal coordinates [m]"},
    {"initial", "q12", "", "`0`", "within ±10", "modal coordinates [m]"},
    {"initial", "q21", "", "`0`", "within ±10", "modal coordinates [m]"},
    {"initial", "q22", "", "`0`", "within ±10", "modal coordinates [m]"},
    {"initial", "theta1_dot", "", "`0`", "within ±1e4", "their rates"},
    {"initial", "theta2_dot", "", "`0`", "within ±1e4", "their rates"},
    {"initial", "q11_dot", "", "`0`", "within ±1e4", "their rates"},
    {"initial", "q12_dot", "", "`0`", "within ±1e4", "their rates"},
    {"initial", "q21_dot", "", "`0`", "within ±1e4", "their rates"},
    {"initial", "q22_dot", "", "`0`", "within ±1e4", "their rates"},
    {"initial", "platform", "", "absent", "`[x, y]` within reach; not with `theta1`, `theta2`",
     "the initial pose from the platform's position (the path's elbow, or up)"},
    {"reference", "kind", "", "`\"paper-ramp\"`", "`\"paper-ramp\"`, `\"ramp\"`, `\"quintic\"`",
     "the paper's r = [2π/3, πt/180, 0, 0, 0, 0] (takes no other key); a ramp; a rest-to-rest "
     "quintic move"},
    {"reference", "theta1", "ramp", "`2π/3`", "within ±100", "`ramp`: values at t = 0 [rad]"},
    {"reference", "theta2", "ramp", "`0`", "within ±100", "`ramp`: values at t = 0 [rad]"},
    {"reference", "theta1_rate", "ramp", "`0`", "within ±1e4", "`ramp`: rates [rad/s]"},
    {"reference", "theta2_rate", "ramp", "`π/180`", "within ±1e4", "`ramp`: rates [rad/s]"},
    {"reference", "theta1_start", "quintic", "`2π/3`", "within ±100",
     "`quintic`: θ1 before and after the move [rad]"},
    {"reference", "theta1_end", "quintic", "`2π/3`", "within ±100",
     "`quintic`: θ1 before and after the move [rad]"},
    {"reference", "theta2_start", "quintic", "`0.52`", "within ±100",
     "`quintic`: θ2 before and after [rad]"},
    {"reference", "theta2_end", "quintic", "`0.8`", "within ±100",
     "`quintic`: θ2 before and after [rad]"},
    {"reference", "start_time", "quintic", "`0`", "0 to 1e6, end > start",
     "`quintic`: when the move happens [s]"},
    {"reference", "end_time", "quintic", "`10`", "0 to 1e6, end > start",
     "`quintic`: when the move happens [s]"},
    {"reference", "waypoints", "platform-path", "none (required)",
     "2 to 1000 points `[x, y]` [m], each within reach (\\|l1 − l2\\| < \\|p\\| < l1 + l2) and "
     "every segment keeping \\|sin(θ1 − θ2)\\| ≥ 0.1 (checked exactly)",
     "`platform-path`: the platform's straight segments, in `trajectory.csv`'s platform "
     "coordinates (boom plane, from the boom foot)"},
    {"reference", "profile", "platform-path", "`\"quintic\"`", "`\"quintic\"`, `\"trapezoid\"`",
     "`platform-path`: each segment's time law (rest to rest; the quintic smooth to the second "
     "derivative)"},
    {"reference", "max_speed", "platform-path", "`0.4`", "> 0",
     "`platform-path`: the platform's speed and acceleration limits [m/s, m/s²] (EN 280 uses 0.4 "
     "m/s); each segment is as fast as they allow"},
    {"reference", "max_accel", "platform-path", "`0.5`", "> 0",
     "`platform-path`: the platform's speed and acceleration limits [m/s, m/s²] (EN 280 uses 0.4 "
     "m/s); each segment is as fast as they allow"},
    {"reference", "segment_times", "platform-path", "absent",
     "one duration > 0 a segment, within the limits",
     "`platform-path`: each segment's duration instead [s]"},
    {"reference", "dwell", "platform-path", "`0`", "0 to 1e6",
     "`platform-path`: the wait at each intermediate waypoint [s]"},
    {"reference", "start_time", "platform-path", "`0`", "0 to 1e6",
     "`platform-path`: when the first segment starts [s]"},
    {"reference", "elbow", "platform-path", "the initial pose's", "`\"up\"`, `\"down\"`",
     "`platform-path`: the knuckle above (θ1 > θ2) or below the line from the foot to the "
     "platform"},
    {"reference", "shaper", "quintic platform-path", "`\"none\"`",
     "`\"none\"`, `\"zv\"`, `\"zvd\"`, `\"ei\"`",
     "`quintic`, `platform-path`: convolve the reference (a platform path: in the platform's "
     "space) with a shaper's impulses"},
    {"reference", "shaper_frequency", "quintic platform-path", "`1`", "> 0, or `\"auto\"`",
     "the mode to cancel [Hz]; `\"auto\"`: the loop's lowest lightly damped mode, linearised at "
     "the initial state (the resolved job holds the number)"},
    {"reference", "shaper_damping", "quintic platform-path",
     "boom 2's `damping` (auto: the mode's)", "0 to 0.99", "its damping ratio"},
    {"controller", "kind", "", "`\"backstepping\"`",
     "`\"backstepping\"`, `\"pd\"`, `\"computed-torque\"`, `\"none\"`",
     "law (6) of the paper; joint PD with gravity compensation; computed torque on the rigid "
     "two-link model; or no control (Q = 0). The baselines apply Q1, Q2 only (`actuation` defaults "
     "to, and must be, `\"joints\"`)"},
    {"controller", "actuation", "", "`\"full\"`", "`\"full\"`, `\"joints\"`",
     "all six Q applied (the paper); only the joint torques Q1, Q2 (a real vehicle)"},
    {"controller", "sample_period", "", "`0`",
     "0 to 1e6, less than `duration`; at most `max_steps` ticks",
     "0: the law acts continuously; > 0: it is evaluated every period and held (zero-order hold) "
     "[s]"},
    {"controller", "delay", "", "`0`", "0 to 1e6, less than `duration`; needs `sample_period` > 0",
     "each command reaches the drives this long after its sample [s]"},
    {"controller", "model", "", "the plant's values",
     "a table of any `[vehicle]` key but the ranges",
     "the controller's own model, to simulate model uncertainty (e.g. plant `load = 200`, "
     "controller `load = 150`)"},
    {"controller", "c1", "backstepping none", "`20`", "> 0, ≤ 1e6", "backstepping gains"},
    {"controller", "c2", "backstepping none", "`20`", "> 0, ≤ 1e6", "backstepping gains"},
    {"controller", "kp", "pd computed-torque",
     "pd: 401 and 40 × the rigid inertia each joint sees at the initial pose (N m/rad, N m s/rad); "
     "computed-torque: `[401, 401]`",
     "a number or `[joint1, joint2]` > 0",
     "the baselines' gains; the defaults give the rigid error dynamics ë + 40 ė + 401 e = 0, the "
     "same as law (6)'s at c1 = c2 = 20 (ω 20 1/s, ζ 1): a fair match"},
    {"controller", "kd", "pd computed-torque", "`[40, 40]` (1/s², 1/s)",
     "a number or `[joint1, joint2]` > 0",
     "the baselines' gains; the defaults give the rigid error dynamics ë + 40 ė + 401 e = 0, the "
     "same as law (6)'s at c1 = c2 = 20 (ω 20 1/s, ζ 1): a fair match"},
    {"controller", "ki", "pd", "`[0, 0]`", "≥ 0; ki needs `sample_period` > 0",
     "pd: a discrete integral of the joint error, clamped so that \\|ki ∫e\\| ≤ integral_limit "
     "(anti-windup; 0: no clamp)"},
    {"controller", "integral_limit", "pd", "`[0, 0]`", "≥ 0; ki needs `sample_period` > 0",
     "pd: a discrete integral of the joint error, clamped so that \\|ki ∫e\\| ≤ integral_limit "
     "(anti-windup; 0: no clamp)"},
    {"controller", "gravity_compensation", "pd", "`true`", "`true`, `false`",
     "pd: add the rigid booms' gravity torques"},
    {"actuators", "torque_limit", "", "`[0, 0]`",
     "a number (both joints) or `[Q1max, Q2max]`, each 0 to 1e9; 0 = none",
     "saturation of the commanded Q1, Q2 [N m]"},
    {"actuators", "rate_limit", "", "`[0, 0]`",
     "as above, 0 to 1e12; needs the joint's `bandwidth`", "slew-rate limit of the drive [N m/s]"},
    {"actuators", "bandwidth", "", "`[0, 0]`", "as above, 0 to 1e6; needs `sample_period` > 0",
     "a first-order lag of the drive [rad/s]"},
    {"sensors", "sigma", "", "`{ theta = 0, theta_dot = 0, q = 0, q_dot = 0 }`",
     "inline table, each ≥ 0; needs `sample_period` > 0",
     "white Gaussian noise on angles [rad], their rates [rad/s], modal coordinates [m] (strain "
     "gauges) and theirs [m/s], one draw per controller sample"},
    {"sensors", "seed", "", "`1`", "integer ≥ 0",
     "the noise generator's seed: the same seed gives the same run bit for bit"},
    {"sensors", "counts_per_rev", "", "`0`", "integer 0 to 2^40; needs `sample_period` > 0",
     "encoder resolution on θ (0: exact)"},
    {"sensors", "joint_angle", "", "`\"chord\"`", "`\"chord\"`, `\"root-tangent\"`",
     "the model's θ_j (the paper), or the bent boom's tangent at its joint, θ_j + Σ_i (iπ/l_j) "
     "q_ji (what a joint encoder reads)"},
    {"sensors.sigma", "theta", "", "`0`", "≥ 0; needs `sample_period` > 0",
     "noise on the angles [rad]"},
    {"sensors.sigma", "theta_dot", "", "`0`", "≥ 0; needs `sample_period` > 0",
     "noise on the angle rates [rad/s]"},
    {"sensors.sigma", "q", "", "`0`", "≥ 0; needs `sample_period` > 0",
     "noise on the modal coordinates [m]"},
    {"sensors.sigma", "q_dot", "", "`0`", "≥ 0; needs `sample_period` > 0",
     "noise on their rates [m/s]"},
    {"disturbance", "wind_speed", "", "`0`", "within ±100",
     "horizontal wind in the boom plane, + along x [m/s]"},
    {"disturbance", "wind_start", "", "`0`", "0 to 1e6, before the end",
     "when the wind begins [s]"},
    {"disturbance", "gust_amplitude", "", "`0`", "within ±100; > 0 with an amplitude",
     "a sinusoidal gust on the wind [m/s, s]"},
    {"disturbance", "gust_period", "", "`0`", "within ±100; > 0 with an amplitude",
     "a sinusoidal gust on the wind [m/s, s]"},
    {"disturbance", "basket_area", "", "`2`", "0 to 100, 0 to 10, 0 to 10",
     "the basket's drag ½ ρ Cd A \\|v\\| v, v the air relative to the basket [m², -, kg/m³]"},
    {"disturbance", "drag_coefficient", "", "`1.2`", "0 to 100, 0 to 10, 0 to 10",
     "the basket's drag ½ ρ Cd A \\|v\\| v, v the air relative to the basket [m², -, kg/m³]"},
    {"disturbance", "air_density", "", "`1.225`", "0 to 100, 0 to 10, 0 to 10",
     "the basket's drag ½ ρ Cd A \\|v\\| v, v the air relative to the basket [m², -, kg/m³]"},
    {"disturbance", "boom_area_per_length", "", "`0`", "0 to 10",
     "the booms' drag per metre from the wind's normal component (0: the booms catch no wind) "
     "[m²/m]"},
    {"disturbance", "payload_steps", "", "`[]`",
     "up to 1000 `{ time = s, load = kg }`, in increasing time within the run",
     "the plant's load from each time on; the controller's model keeps its own"},
    {"disturbance.payload_steps", "time", "", "none (required)",
     "0 to the run's end, increasing from step to step", "when the step happens [s]"},
    {"disturbance.payload_steps", "load", "", "none (required)", "≥ 0",
     "the plant's load from then on [kg]"},
    {"simulation", "duration", "", "`20`", "≥ 1e-6, ≤ 1e6", "simulated time [s]"},
    {"simulation", "sample_interval", "", "`0.01`", "> 0, ≤ duration; at most 2,000,000 samples",
     "output sample spacing [s]; samples come from the method's dense output (erk: a step of the "
     "same method to the sample time), so the steps, and the results, do not depend on it"},
    {"simulation", "method", "", "`\"auto\"`", "`\"auto\"`, `\"bdf\"`, `\"adams\"`, `\"erk\"`",
     "the integrator. `bdf`, `adams`: CVODE's multistep methods (Newton iteration with a direct "
     "solve of the 6x6 reduced system); `erk`: explicit embedded Runge-Kutta (ARKODE's tables); "
     "`auto` picks `bdf` or `erk` per run from the linearised loop and records the pick and its "
     "figures in `manifest.json` (see [Integrators](docs/INTEGRATORS.md))"},
    {"simulation", "max_order", "", "`0`",
     "integer 0 to 5 (`bdf`, `auto`), 0 to 12 (`adams`); 0 with `erk`",
     "the highest order the multistep method may use; 0: its own (5, 12)"},
    {"simulation", "erk_table", "", "`\"fehlberg-13-7-8\"`",
     "`\"fehlberg-13-7-8\"` (order 8), `\"verner-8-5-6\"` (6), `\"dormand-prince-7-4-5\"` (5)",
     "the table of `erk` (and of `auto` when it picks `erk`)"},
    {"simulation", "rtol", "", "`1e-8`", "1e-14 to 0.1", "relative tolerance"},
    {"simulation", "atol", "", "`1e-10`", "≥ 1e-20, ≤ 1",
     "absolute tolerance (below 1e-20 no run finishes)"},
    {"simulation", "max_step", "", "`0`", "0 to 1e6; 0 = no limit", "largest internal step [s]"},
    {"simulation", "max_steps", "", "`2000000`", "integer 1 to 2e7",
     "internal steps allowed over the whole run; more is a solver failure (exit 3). Each step is a "
     "row of `steps.csv` (about 35 bytes) and 24 bytes of memory, so this bounds both"},
    {"simulation", "divergence_deflection", "", "`0.1`", "0 to 10; 0 = never",
     "a boom deflecting more than this fraction of its length (the exact peak of its two modes, "
     "checked after every internal step) ends the run as diverged (exit 3, the message names the "
     "boom, the deflection and where): an unstable loop stops within a fraction of a second "
     "instead of grinding on to `max_steps`. An `[initial]` deflection already past it is a "
     "validation error"},
    {"figures", "sets", "", "`[\"paper\"]`",
     "distinct values of `\"paper\"`, `\"modes\"`, `\"forces\"`, `\"energy\"`, `\"solver\"`, "
     "`\"vehicle\"`",
     "which figures a run draws (`vehicle`: the joint torques applied and commanded with the "
     "limits, the wind force, the feedback error)"},
    {"figures", "formats", "", "`[\"png\", \"svg\"]`", "distinct values of `\"png\"`, `\"svg\"`",
     "the files each figure is written as: PNG (with the dpi recorded) and SVG"},
    {"figures", "width", "", "`1600`", "integer 200 to 8000", "size in pixels"},
    {"figures", "height", "", "`1000`", "integer 200 to 8000", "size in pixels"},
    {"figures", "dpi", "", "`200`", "integer 50 to 1200",
     "sets the text size in points and the PNG's recorded resolution"},
    {"video", "width", "", "`1280`", "even integer, 64 to 3840 and 64 to 2160",
     "frame size in pixels (H.264 yuv420p needs even sizes)"},
    {"video", "height", "", "`720`", "even integer, 64 to 3840 and 64 to 2160",
     "frame size in pixels (H.264 yuv420p needs even sizes)"},
    {"video", "fps", "", "`30`", "integer 1 to 120", "frames per second of video"},
    {"video", "speed", "", "`1`", "0.001 to 1000, or `\"auto\"`",
     "simulated seconds per second of video: the video lasts duration / speed (`0.1` slows the 0.3 "
     "s transient down tenfold). `\"auto\"`: the video lasts as long as the run and its clock "
     "slows where the picture changes fast (the tracking errors' and, above 1 µm, the deflections' "
     "rates) and runs fast where nothing happens, at most 20 times faster than its slowest; the "
     "frame shows the real time and the current factor, and `manifest.json` records every frame's "
     "time (`video.frame_times`) and the range (`slowest`, `fastest`). For the paper job over 5 s, "
     "the 0.3 s transient takes 65 of the 150 frames instead of 9. Not the default: a clock whose "
     "pace changes must be read from the frame"},
    {"video", "exaggeration", "", "`\"auto\"`", "`\"auto\"` or a number > 0",
     "deflections are drawn this many times larger; `\"auto\"` draws the run's largest deflection "
     "as 4 % of its boom's length, at most 1e5 times, and draws the booms straight when the run's "
     "peak deflection is below max(1 µm, 100 · atol), what the solver resolves (the paper job: "
     "\"deflection below 1 um: drawn straight\"). The factor (0: straight) is on every frame and "
     "in `manifest.json`"},
    {"video", "camera", "", "`\"side\"`", "`\"side\"`, `\"three-quarter\"`, `\"follow\"`",
     "side: straight at the boom plane; three-quarter: from the cab side, above; follow: "
     "three-quarter view that tracks the platform"},
    {"video", "fov", "", "`40`", "5 to 150", "vertical field of view [degrees]"},
    {"video", "distance", "", "`\"auto\"`", "`\"auto\"` or 0.5 to 1e4",
     "camera to target [m]; auto fits the whole run in the frame (follow: 14 m)"},
    {"video", "insets", "", "`true`", "`true`, `false`",
     "live plots of e_θ2 and q11 (bottom right) whose cursor follows the frame clock"},
    {"video", "antialias", "", "`\"fxaa\"`", "`\"fxaa\"`, `\"msaa2\"`, `\"msaa4\"`, `\"none\"`",
     "edge smoothing: with a fixed camera the still background is drawn once with 4x MSAA and FXAA "
     "runs only around what moves (see Speed)"},
    {"video", "stills", "", "`[0, 0.1, 0.5, duration]`",
     "up to 64 distinct times from 0 to `duration`",
     "instants also written as `still_<t>.png` (t to the millisecond)"},
    {"video", "queue_frames", "", "`6`", "integer 2 to 64",
     "frames rendered ahead of the encoder (memory is this many frames, whatever the duration)"},
    {"video", "basket_opacity", "", "`0.75`", "0.05 to 1",
     "how opaque the basket is drawn: below 1 the platform's path and the reference show through "
     "it where it covers them (1: solid)"},
};

constexpr JobSection kJobSections[] = {
    {"vehicle", "", "the plant"},
    {"initial", "", "state at t = 0"},
    {"reference", "", "r(t) for θ1, θ2 (the modal references are zero)"},
    {"controller", "", ""},
    {"actuators", "none",
     "the joint drives between the law and the plant ([docs/VEHICLE.md](docs/VEHICLE.md))"},
    {"sensors", "exact", "what the controller sees"},
    {"disturbance", "none", "the environment"},
    {"simulation", "", ""},
    {"figures", "", ""},
    {"video", "", ""},
};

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

std::span<const JobKey> job_keys() {
  return kJobKeys;
}

std::span<const JobSection> job_sections() {
  return kJobSections;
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

std::string job_keys_markdown() {
  std::ostringstream out;
  out << "# Job file keys\n\n"
      << "Made from the job language's rows (`server/job/job_keys.cc`), from which the parser's\n"
      << "lists of accepted keys come too; the test suite checks that this file matches them\n"
      << "(`job_keys_test`; it writes the file to match into its build folder when it does "
         "not).\n\n"
      << "Every key is optional; a missing key takes the default below, which is the paper's\n"
      << "Section IV. Unknown keys are errors (they are usually typos: boomsim suggests the "
         "closest\n"
      << "key). Numbers may be written as integers or floats; `nan` and `inf` are rejected.\n"
      << "`assets/jobs/paper.toml` is the paper job written out with comments.\n\n"
      << "| key | default | accepted | meaning |\n|---|---|---|---|\n";
  auto row = [&](const JobKey& key, std::string_view prefix) {
    const std::string note = kinds_note(key);
    out << "| `" << prefix << key.name << "` | " << key.default_value << " | " << key.accepted
        << " | " << (note.empty() ? "" : "(" + note + ") ") << key.meaning << " |\n";
  };
  for (const JobKey& key : kJobKeys) {
    if (key.section.empty()) row(key, "");
  }
  for (const JobSection& s : kJobSections) {
    out << "| **`[" << s.name << "]`** | " << s.default_value << " | | " << s.meaning << " |\n";
    for (const JobKey& key : kJobKeys) {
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
