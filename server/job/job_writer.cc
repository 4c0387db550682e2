// The resolved job: every field written out, so that a run says exactly what it simulated.
#include <sstream>
#include <variant>

#include "server/base/number_format.h"
#include "server/job/job.h"

namespace boomsim::server {
namespace {

void write_vehicle(std::ostream& out, const sim::VehicleParameters& p) {
  out << "model = \"" << sim::to_string(p.model) << "\"\n"
      << "l1 = " << format_number(p.l1) << "  # m\n"
      << "l2 = " << format_number(p.l2) << "  # m\n"
      << "m1 = " << format_number(p.m1) << "  # kg\n"
      << "m2 = " << format_number(p.m2) << "  # kg\n"
      << "load = " << format_number(p.load) << "  # kg\n"
      << "g = " << format_number(p.g) << "  # m/s^2\n"
      << "EI1 = " << format_number(p.EI1) << "  # N m^2\n"
      << "EI2 = " << format_number(p.EI2) << "  # N m^2\n"
      << "damping = [" << format_number(p.damping[0]) << ", " << format_number(p.damping[1])
      << "]  # modal damping ratio of boom 1, boom 2\n";
}

void write_line(std::ostream& out, const char* key, double v) {
  out << key << " = " << format_number(v) << "\n";
}

void write_shaping(std::ostream& out, const sim::Shaping& s) {
  out << "shaper = \"" << sim::to_string(s.shaper) << "\"  # none, zv, zvd or ei\n"
      << "shaper_frequency = " << format_number(s.frequency) << "  # Hz\n"
      << "shaper_damping = " << format_number(s.damping) << "\n";
}

// Each kind's keys, after the kind.
void write_kind(std::ostream&, const sim::PaperRamp&) {}

void write_kind(std::ostream& out, const sim::Ramp& r) {
  write_line(out, "theta1", r.theta1);
  write_line(out, "theta2", r.theta2);
  write_line(out, "theta1_rate", r.theta1_rate);
  write_line(out, "theta2_rate", r.theta2_rate);
}

void write_kind(std::ostream& out, const sim::Quintic& q) {
  write_line(out, "theta1_start", q.theta1_start);
  write_line(out, "theta1_end", q.theta1_end);
  write_line(out, "theta2_start", q.theta2_start);
  write_line(out, "theta2_end", q.theta2_end);
  write_line(out, "start_time", q.start_time);
  write_line(out, "end_time", q.end_time);
  write_shaping(out, q.shaping);
}

void write_kind(std::ostream& out, const sim::PathReference& r) {
  const sim::PlatformPath& p = r.path;
  out << "waypoints = [";
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) {
    out << (i ? ", [" : "[") << format_number(p.waypoints[i].x()) << ", "
        << format_number(p.waypoints[i].y()) << "]";
  }
  out << "]  # m, from the boom foot\n"
      << "profile = \"" << sim::to_string(p.profile) << "\"\n";
  write_line(out, "max_speed", p.max_speed);
  write_line(out, "max_accel", p.max_accel);
  if (!p.segment_times.empty()) {  // absent: each segment as fast as the limits allow
    out << "segment_times = [";
    for (std::size_t i = 0; i < p.segment_times.size(); ++i)
      out << (i ? ", " : "") << format_number(p.segment_times[i]);
    out << "]  # s\n";
  }
  write_line(out, "dwell", p.dwell);
  write_line(out, "start_time", p.start_time);
  out << "elbow = \"" << sim::to_string(p.elbow) << "\"\n";
  write_shaping(out, r.shaping);
}

void write_reference(std::ostream& out, const sim::Reference& r) {
  out << "kind = \"" << sim::to_string(r.kind()) << "\"\n";
  std::visit([&](const auto& kind) { write_kind(out, kind); }, r.form);
}

std::string pair_text(const std::array<double, 2>& x) {
  std::string text = "[";
  text += format_number(x[0]);
  text += ", ";
  text += format_number(x[1]);
  return text + "]";
}

// The gains of the controller's kind, and only those (the others are refused for it).
std::string controller_gains(const sim::ControllerSettings& c) {
  std::ostringstream out;
  switch (c.kind) {
    case sim::ControllerKind::backstepping:
    case sim::ControllerKind::none:
      out << "c1 = " << format_number(c.c1) << "\n"
          << "c2 = " << format_number(c.c2) << "\n";
      break;
    case sim::ControllerKind::pd:
      out << "kp = " << pair_text(c.kp) << "  # N m/rad\n"
          << "kd = " << pair_text(c.kd) << "  # N m s/rad\n"
          << "ki = " << pair_text(c.ki) << "  # N m/(rad s)\n"
          << "integral_limit = " << pair_text(c.integral_limit) << "  # N m, 0 = no clamp\n"
          << "gravity_compensation = " << (c.gravity_compensation ? "true" : "false") << "\n";
      break;
    case sim::ControllerKind::computed_torque:
      out << "kp = " << pair_text(c.kp) << "  # 1/s^2\n"
          << "kd = " << pair_text(c.kd) << "  # 1/s\n";
      break;
  }
  return out.str();
}

// [actuators] and [sensors].
void write_drives(std::ostream& out, const sim::Scenario& s) {
  const auto pair = pair_text;
  const sim::ActuatorSettings& a = s.actuators;
  out << "\n[actuators]  # 0 = none\n"
      << "torque_limit = " << pair(a.torque_limit) << "  # N m\n"
      << "rate_limit = " << pair(a.rate_limit) << "  # N m/s\n"
      << "bandwidth = " << pair(a.bandwidth) << "  # rad/s\n";
  const sim::SensorSettings& se = s.sensors;
  out << "\n[sensors]\n"
      << "sigma = { theta = " << format_number(se.sigma_theta)
      << ", theta_dot = " << format_number(se.sigma_theta_dot)
      << ", q = " << format_number(se.sigma_q) << ", q_dot = " << format_number(se.sigma_q_dot)
      << " }  # rad, rad/s, m, m/s\n"
      << "seed = " << se.seed << "\n"
      << "counts_per_rev = " << se.counts_per_rev << "  # 0 = exact angles\n"
      << "joint_angle = \"" << sim::to_string(se.joint_angle) << "\"  # chord or root-tangent\n";
}

void write_disturbance(std::ostream& out, const sim::Scenario& s) {
  const sim::DisturbanceSettings& d = s.disturbance;
  std::string steps;
  for (const sim::PayloadStep& p : d.payload_steps) {
    if (!steps.empty()) steps += ", ";
    steps += "{ time = ";
    steps += format_number(p.time);
    steps += ", load = ";
    steps += format_number(p.load);
    steps += " }";
  }
  out << "\n[disturbance]\n"
      << "wind_speed = " << format_number(d.wind_speed) << "  # m/s, + along x\n"
      << "wind_start = " << format_number(d.wind_start) << "  # s\n"
      << "gust_amplitude = " << format_number(d.gust_amplitude) << "  # m/s\n"
      << "gust_period = " << format_number(d.gust_period) << "  # s\n"
      << "basket_area = " << format_number(d.basket_area) << "  # m^2\n"
      << "drag_coefficient = " << format_number(d.drag_coefficient) << "\n"
      << "air_density = " << format_number(d.air_density) << "  # kg/m^3\n"
      << "boom_area_per_length = " << format_number(d.boom_area_per_length) << "  # m^2/m\n"
      << "payload_steps = [" << steps << "]  # the plant's load from each time on\n";
}

void write_simulation(std::ostream& out, const sim::Scenario& s) {
  const sim::SolverSettings& v = s.solver;
  out << "\n[simulation]\n"
      << "duration = " << format_number(v.duration) << "  # s\n"
      << "sample_interval = " << format_number(v.sample_interval) << "  # s\n"
      << "method = \"" << sim::to_string(v.method) << "\"  # auto, bdf, adams or erk\n"
      << "max_order = " << v.max_order << "  # bdf, adams; 0 = the method's highest\n"
      << "erk_table = \"" << sim::to_string(v.erk_table) << "\"\n"
      << "rtol = " << format_number(v.rtol) << "\n"
      << "atol = " << format_number(v.atol) << "\n"
      << "max_step = " << format_number(v.max_step) << "  # s, 0 = no limit\n"
      << "max_steps = " << v.max_steps << "\n"
      << "divergence_deflection = " << format_number(v.divergence_deflection)
      << "  # of a boom's length: more ends the run as diverged; 0 = never\n";
}

void write_figures(std::ostream& out, const Job& job) {
  const render::FigureSpec& f = job.figures;
  auto list = [&](const auto& items, auto name) {
    std::string text;
    for (const auto& item : items)
      text += (text.empty() ? "\"" : ", \"") + std::string(name(item)) + "\"";
    return "[" + text + "]";
  };
  out << "\n[figures]\n"
      << "sets = " << list(f.sets, [](const std::string& s) { return s; }) << "\n"
      << "formats = "
      << list(f.formats, [](render::FigureFormat x) { return render::to_string(x); }) << "\n"
      << "width = " << f.canvas.width << "  # px\n"
      << "height = " << f.canvas.height << "  # px\n"
      << "dpi = " << f.canvas.dpi << "\n";
}

void write_video(std::ostream& out, const Job& job) {
  const render::VideoSpec& video = job.video;
  auto number_or_auto = [](const std::optional<double>& x) {
    return x ? format_number(*x) : std::string("\"auto\"");
  };
  std::string stills;
  for (double t : video.stills) stills += (stills.empty() ? "" : ", ") + format_number(t);
  out << "\n[video]\n"
      << "width = " << video.width << "  # px, even\n"
      << "height = " << video.height << "  # px, even\n"
      << "fps = " << video.fps << "\n"
      << "speed = " << (video.auto_speed ? std::string("\"auto\"") : format_number(video.speed))
      << "  # simulated s per video s, or \"auto\"\n"
      << "exaggeration = " << number_or_auto(video.exaggeration) << "  # deflection scale\n"
      << "camera = \"" << render::to_string(video.camera) << "\"\n"
      << "fov = " << format_number(video.fov) << "  # degrees, vertical\n"
      << "distance = " << number_or_auto(video.distance) << "  # m, camera to target\n"
      << "insets = " << (video.insets ? "true" : "false") << "\n"
      << "basket_opacity = " << format_number(video.basket_opacity)
      << "  # below 1 the paths show through the basket\n"
      << "antialias = \"" << render::to_string(video.antialias) << "\"\n"
      << "stills = [" << stills << "]  # s\n"
      << "queue_frames = " << video.queue_frames << "\n";
}

}  // namespace

std::string resolved_job_toml(const Job& job) {
  const sim::Scenario& s = job.scenario;
  std::ostringstream out;
  out << "# boomsim resolved job: every field, defaults filled in.\n"
      << "name = \"" << job.name << "\"\n";
  std::string outputs;
  for (Output o : job.outputs) {
    outputs += outputs.empty() ? "\"" : ", \"";
    outputs += to_string(o);
    outputs += '"';
  }
  out << "outputs = [" << outputs << "]  # what `boomsim run` writes\n"
      << "\n[vehicle]\n";
  write_vehicle(out, s.vehicle);
  for (auto [key, range] : {std::pair{"theta1_range", &s.joint_ranges.theta1},
                            {"theta2_range", &s.joint_ranges.theta2}}) {
    if (*range) out << key << " = " << pair_text(**range) << "  # rad, along a platform path\n";
  }
  out << "\n[initial]  # rad, m and their rates\n";
  for (int i = 0; i < 6; ++i) {
    out << sim::kCoordinateNames[i] << " = " << format_number(s.initial.x1[i]) << "\n";
  }
  for (int i = 0; i < 6; ++i) {
    out << sim::kCoordinateNames[i] << "_dot = " << format_number(s.initial.x2[i]) << "\n";
  }
  out << "\n[reference]\n";
  write_reference(out, s.reference);
  out << "\n[controller]\n"
      << "kind = \"" << sim::to_string(s.controller.kind) << "\"\n"
      << controller_gains(s.controller) << "actuation = \""
      << sim::to_string(s.controller.actuation) << "\"\n"
      << "sample_period = " << format_number(s.sampled() ? s.sampled()->period : 0)
      << "  # s, 0 = continuous\n"
      << "delay = " << format_number(s.sampled() ? s.sampled()->delay : 0)
      << "  # s, sample to application\n"
      << "\n[controller.model]\n";
  write_vehicle(out, s.controller.model);
  write_drives(out, s);
  write_disturbance(out, s);
  write_simulation(out, s);
  write_figures(out, job);
  write_video(out, job);
  return out.str();
}

}  // namespace boomsim::server
