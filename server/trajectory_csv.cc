// Writes the trajectory as CSV through an AtomicFile, shortest round-trip number formatting.
#include "server/trajectory_csv.h"

#include "server/atomic_file.h"
#include "server/number_format.h"

namespace boomsim::server {

const char* const kTrajectoryCsvHeader =
    "t,theta1,theta2,q11,q12,q21,q22,theta1_dot,theta2_dot,q11_dot,q12_dot,q21_dot,q22_dot,"
    "Q1,Q2,Q3,Q4,Q5,Q6,r1,r2,r3,r4,r5,r6,e_theta1,e_theta2,x,y,x_ref,y_ref,e_x,e_y,energy,"
    "lyapunov";

tl::expected<void, std::string> write_trajectory_csv(const sim::Trajectory& trajectory,
                                                     const std::filesystem::path& path) {
  AtomicFile file(path);
  file.write(kTrajectoryCsvHeader);
  file.write("\n");
  std::string row;
  row.reserve(1024);
  char buf[32];
  auto put = [&](double v) {
    row.append(buf, write_number(buf, v));
    row.push_back(',');
  };
  for (const sim::Sample& s : trajectory.samples) {
    row.clear();
    put(s.t);
    for (const auto* v : {&s.x1, &s.x2, &s.Q, &s.r}) {
      for (int i = 0; i < 6; ++i) put((*v)[i]);
    }
    put(s.x1[0] - s.r[0]);
    put(s.x1[1] - s.r[1]);
    put(s.platform.x());
    put(s.platform.y());
    put(s.platform_ref.x());
    put(s.platform_ref.y());
    put(s.platform.x() - s.platform_ref.x());
    put(s.platform.y() - s.platform_ref.y());
    put(s.energy);
    put(s.lyapunov);
    row.back() = '\n';
    file.write(row);
  }
  return file.commit();
}

}  // namespace boomsim::server
