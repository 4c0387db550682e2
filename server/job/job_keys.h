// The job language's keys, one row each: where a key stands, which kinds of its section take it,
// its type, where its value lives (the member), its bound and unit, its default and what it means.
// The parser's readers of plain keys and its lists of accepted keys, the writer of the resolved
// job and the key reference (docs/JOB-KEYS.md) all come from these rows (server/job/key_rows.h).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <variant>
#include <vector>

#include <Eigen/Dense>

#include "render/figure_spec.h"
#include "render/video_spec.h"
#include "server/job/job.h"
#include "server/job/validator.h"
#include "sim/compile.h"
#include "sim/path.h"
#include "sim/reference.h"

namespace boomsim::server {

// How a key's value is written, and so how the rows' reader checks it.
enum class KeyType : std::uint8_t {
  number,          // a finite number within `bound`
  number_pair,     // a number for both (booms, joints) or an array of two, each within `bound`
  angle_range,     // an array [lo, hi] of angles within `bound`, lo < hi
  integer,         // an integer within `integers`
  boolean,         // true or false
  choice,          // a name of the member's enum
  kind,            // a choice that says which of its table's rows apply; read before the others
  number_or_auto,  // a number within `bound`, or "auto"
  table,           // an inline table of the rows of section "SECTION.NAME", in the same structs
  custom,          // read by its section's own code: its rules are beyond a type and a bound
};

// The speed of the video: a number, or "auto" as a flag beside it.
struct FlaggedNumber {
  double* value;
  bool* automatic;
};

// Where a key's value lives, typed: what a row's member gives.
using Slot =
    std::variant<double*, std::array<double, 2>*, std::optional<std::array<double, 2>>*, int*,
                 long*, std::uint64_t*, bool*, std::string*, std::optional<double>*, FlaggedNumber,
                 std::vector<double>*, std::vector<std::string>*, std::vector<sim::PayloadStep>*,
                 std::vector<Output>*, std::vector<DerivedColumn>*,
                 std::vector<render::FigureFormat>*, std::vector<Eigen::Vector2d>*,
                 sim::ModelVariant*, sim::ModeFamily*, sim::ActuatorKind*, sim::ControllerKind*,
                 sim::TorqueMap*, sim::Actuation*, sim::JointAngle*, sim::IntegrationMethod*,
                 sim::ErkTable*, sim::PathProfile*, sim::Elbow*, sim::Shaper*, sim::OnViolation*,
                 sim::Reference*, render::CameraKind*, render::Antialias*>;

// The structs a table's values are read into (and written from): a row's member takes its own
// of them. A reader gives those of the table it reads (a [controller.model] the controller's
// model, a payload step its item, a [reference] its kind's; reference_targets).
class KeyTargets {
 public:
  template <class... S>
  explicit KeyTargets(S&... structs) {
    ((std::get<S*>(at_) = &structs), ...);
  }

  // Gives `s` (null: none) for the rows that reach an S.
  template <class S>
  KeyTargets& set(S* s) {
    std::get<S*>(at_) = s;
    return *this;
  }

  template <class S>
  S& get() const {
    S* s = std::get<S*>(at_);
    if (!s)
      throw std::logic_error("a job key's row reaches a struct its table's reader did not give");
    return *s;
  }

 private:
  std::tuple<Job*, sim::Draft*, sim::VehicleParameters*, sim::JointRanges*, sim::ChassisParameters*,
             sim::InitialState*, sim::ControllerSettings*, sim::ActuatorSettings*,
             sim::SensorSettings*, sim::DisturbanceSettings*, sim::EnvelopeSettings*,
             sim::PayloadStep*, sim::SolverSettings*, render::FigureSpec*, render::VideoSpec*,
             sim::Reference*, sim::Ramp*, sim::Quintic*, sim::PlatformPath*, sim::Shaping*>
      at_{};
};

// The targets of [reference]'s rows: the reference (its kind), its kind's struct, its path and
// its shaping where the kind has them, and the draft (the flags of what was written).
KeyTargets reference_targets(sim::Reference& reference, sim::Draft& draft);

using Member = Slot (*)(const KeyTargets&);

// Each struct a row's member may reach, default-constructed: for what the rows say of themselves
// (their members' types, their choices), in the reference and the tests; not a job's.
struct DefaultStructs {
  DefaultStructs() = default;
  DefaultStructs(const DefaultStructs&) = delete;  // `targets` points into this one
  DefaultStructs& operator=(const DefaultStructs&) = delete;

  Job job;
  sim::Draft draft;
  sim::VehicleParameters vehicle;
  sim::JointRanges ranges;
  sim::ChassisParameters chassis;
  sim::InitialState initial;
  sim::ControllerSettings controller;
  sim::ActuatorSettings actuators;
  sim::SensorSettings sensors;
  sim::DisturbanceSettings disturbance;
  sim::EnvelopeSettings envelope;
  sim::PayloadStep payload_step;
  sim::SolverSettings solver;
  render::FigureSpec figures;
  render::VideoSpec video;
  sim::Reference reference;
  sim::Ramp ramp;
  sim::Quintic quintic;
  sim::PlatformPath path;
  sim::Shaping shaping;
  KeyTargets targets{job,       draft,     vehicle,     ranges,   chassis,      initial, controller,
                     actuators, sensors,   disturbance, envelope, payload_step, solver,  figures,
                     video,     reference, ramp,        quintic,  path,         shaping};
};

struct JobKey {
  std::string_view section{};  // "" (top level), "vehicle", ..., "sensors.sigma" (an inline table)
  std::string_view name{};
  // The kinds of the section that take the key, space-separated ("quintic platform-path"); empty:
  // every kind. `[vehicle]`'s ranges are "top-level": not in `[controller.model]`.
  std::string_view kinds{};
  KeyType type = KeyType::custom;
  // Where the value lives: the rows' reader reads a plain key into it, the writer writes every
  // key that has one. Null: initial.platform (written as the angles) and controller.model (a
  // table of its own).
  Member member = nullptr;
  std::optional<Bound> bound{};            // the numbers the validator accepts
  std::optional<IntegerBound> integers{};  // the integers it accepts
  std::string_view unit{};           // "m/s^2": in the reference and the resolved job's comment
  std::string_view default_value{};  // as the reference shows it (Markdown)
  // What is accepted where the type and the bound do not say it (custom keys, the reference's
  // choices), for the reference (Markdown).
  std::string_view accepted{};
  // A further rule the reference gives after the bound: "later than `start_time`".
  std::string_view rule{};
  std::string_view meaning{};
  // number_pair: the value and the pair as messages name them ("a gain in N m/rad",
  // "[joint1, joint2]"); number_or_auto: the number, as its message names it ("a frequency in
  // Hz": "\"auto\" or a frequency in Hz > 0 and <= 1e4").
  std::string_view what{};
  std::string_view pair{};
  std::string_view comment{};  // the resolved job's comment after the unit: "0 = no clamp"
  // A list the job may leave out (reference.segment_times): the writer leaves it out when empty.
  bool absent_when_empty = false;
  // The reader checks a table's rows by (read_rank, row), the writer writes them by
  // (write_rank, row): the order their problems and lines have always come in.
  std::int8_t read_rank = 0;
  std::int8_t write_rank = 0;
};

// A table of the job file, as the reference heads it and the resolved job writes it.
struct JobSection {
  std::string_view name{};
  std::string_view default_value{};
  std::string_view meaning{};
  std::string_view comment{};  // the resolved job's comment on the table's header
  // The resolved job comments each key with its unit; false: the header's comment gives them
  // ([initial]), or the keys' own comments do ([reference], as its lines have always been).
  bool units_by_key = true;
};

// What a seed may be: any integer >= 0 (sensors.seed, a study's random.seed).
inline constexpr IntegerBound kSeeds{0, std::numeric_limits<long>::max()};

// The bounds rows share.
inline constexpr Bound kLength{0, 1000, true};
inline constexpr Bound kMass{0, 1e7, true};
inline constexpr Bound kLoad{0, 1e7};
inline constexpr Bound kGravity{0, 1000};
inline constexpr Bound kStiffness{0, 1e15, true};
inline constexpr Bound kDampingRatio{0, 100};
inline constexpr Bound kAngle{-100, 100};
inline constexpr Bound kRate{-1e4, 1e4};
inline constexpr Bound kDeflection{-10, 10};
inline constexpr Bound kGain{0, 1e12, true};
inline constexpr Bound kTime{0, 1e6};
inline constexpr Bound kTorque{0, 1e9};
inline constexpr Bound kTorqueRate{0, 1e12};
inline constexpr Bound kBandwidth{0, 1e6};

// What a server may set each of its JobLimits to (boomsimd's config, `validate --max-*`): they
// end where the job keys' own bounds do (max_duration at simulation.duration's, max_steps at
// simulation.max_steps', max_pixels from the smallest video frame).
struct JobLimitBounds {
  Bound max_duration;
  IntegerBound max_pixels;
  IntegerBound max_fps;
  IntegerBound max_frames;
  IntegerBound max_steps;
};
JobLimitBounds job_limit_bounds();

std::span<const JobKey> job_keys();
std::span<const JobSection> job_sections();

// The row of `section`.`name` that `kind` takes; throws std::logic_error when there is none.
const JobKey& job_key(std::string_view section, std::string_view name, std::string_view kind = {});

// Whether `kind` of the key's section takes the key.
bool takes(const JobKey& key, std::string_view kind);

// The rows of `section` that `kind` takes, by (`rank`, row): the reader's order
// (&JobKey::read_rank) or the writer's (&JobKey::write_rank).
std::vector<const JobKey*> keys_of(std::string_view section, std::string_view kind,
                                   std::int8_t JobKey::*rank);

// The keys a table of `section` of this kind accepts, in the rows' order (which is the order an
// unknown key's message lists them in). The top level ("") also takes every section's table.
std::vector<std::string_view> accepted_keys(std::string_view section, std::string_view kind = {});

// What a name (a job's, a study's: it names a folder) may be: server/base/text.h's valid_name.
inline constexpr std::string_view kNameRule =
    "a string of 1 to 64 letters, digits, '-', '_' or '.', not starting with '.' or '-'";
// kNameRule as a message gives it, ending with what the name names: "(it names the output
// folder)".
std::string name_rule(std::string_view names);
// `name` of `t`, when it is there: into `out` when name_rule holds, else a problem.
void read_name(Validator& v, const toml::table& t, std::string& out, std::string_view names);
// The `outputs` of a job (and of a study, which adds "metrics"): distinct names from `allowed`,
// in the file's order; nullopt when the node is not such an array.
std::optional<std::vector<std::string>> distinct_names(const toml::node& node,
                                                       const std::vector<std::string>& allowed);

// What the reference says the key accepts: its `accepted` text, or what its type, bound and
// member's choices give; then its rule.
std::string accepted_text(const JobKey& key);

// docs/JOB-KEYS.md, made from the rows.
std::string job_keys_markdown();

}  // namespace boomsim::server
