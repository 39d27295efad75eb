#include "trajectory.h"

#include <cmath>
#include <stdexcept>

namespace dm::synth {

using Eigen::AngleAxisd;
using Eigen::Vector3d;
using geom::Pose;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A camera at `c` looking along the horizontal direction `ahead`, turned by yaw about world up and pitched
// (positive = up) about its right axis.
Pose aim(const Vector3d& c, const Vector3d& ahead, double yawDeg, double pitchDeg) {
  const Vector3d up(0, 1, 0);
  Vector3d f = AngleAxisd(yawDeg * kDeg, up) * ahead.normalized();
  const Vector3d right = f.cross(up).normalized();
  f = AngleAxisd(pitchDeg * kDeg, right) * f;  // right = f x up: a positive turn about it tips f up
  return geom::lookAt(c, f, up);
}

// A straight pass: camera centres from a to b, looking along `ahead`.
struct Pass {
  Vector3d a, b, ahead;
  double weight;
};

std::vector<Pass> passes(const Scene& sc) {
  if (sc.preset == "diaphragm") {
    const double W = sc.surfaces[0].width, L = sc.length, h = sc.cameraHeight;
    return {{Vector3d(0, h, L - 700), Vector3d(0, h, 900), Vector3d(-1, 0, 0), 0.4},  // x set by standoff
            {Vector3d(W, h, 900), Vector3d(W, h, L - 700), Vector3d(1, 0, 0), 0.4},
            {Vector3d(350, h, 0), Vector3d(W - 350, h, 0), Vector3d(0, 0, -1), 0.2}};
  }
  const double margin = 350;
  return {{Vector3d(margin, sc.cameraHeight, 0), Vector3d(sc.length - margin, sc.cameraHeight, 0), Vector3d(0, 0, -1),
           1.0}};
}

// Camera centre at parameter u of a pass, `standoff` in front of the face it looks at.
Vector3d centreAt(const Scene& sc, const Pass& p, double u, double standoff) {
  Vector3d c = p.a + u * (p.b - p.a);
  if (sc.preset == "diaphragm") {
    if (p.ahead.x() < 0)
      c.x() = standoff;  // facing the left wall at X = 0
    else if (p.ahead.x() > 0)
      c.x() = sc.surfaces[0].width - standoff;  // the right wall at X = W
    else
      c.z() = standoff;  // the diaphragm at Z = 0
  } else {
    c.z() = sc.faceZ(c.x()) + standoff;
  }
  return c;
}

}  // namespace

int defaultFrames(const std::string& preset, const std::string& kind) {
  if (preset == "ci") return kind == "robot" ? 18 : 16;
  if (preset == "diaphragm") return 72;
  return 60;
}

std::vector<Pose> makeTrajectory(const Scene& sc, const TrajectoryOptions& o, std::mt19937_64& rng) {
  if (o.kind != "robot" && o.kind != "handheld")
    throw std::invalid_argument("unknown trajectory '" + o.kind + "' (expected robot or handheld)");
  if (!(o.standoffMin > 0) || o.standoffMax < o.standoffMin)
    throw std::invalid_argument("standoff range must satisfy 0 < min <= max");
  const int frames = o.frames > 0 ? o.frames : defaultFrames(sc.preset, o.kind);
  std::uniform_real_distribution<double> standoff(o.standoffMin, o.standoffMax);
  std::normal_distribution<double> n(0, 1);
  const auto ps = passes(sc);
  double total = 0;
  for (const auto& p : ps) total += p.weight;
  std::vector<Pose> poses;
  for (std::size_t pi = 0; pi < ps.size(); ++pi) {
    const Pass& p = ps[pi];
    int count = pi + 1 == ps.size() ? frames - static_cast<int>(poses.size())
                                    : static_cast<int>(std::lround(frames * p.weight / total));
    if (count <= 0) continue;
    if (o.kind == "robot") {
      const int stations = (count + 2) / 3;
      for (int k = 0; k < stations && count > 0; ++k) {
        const double u = stations == 1 ? 0.5 : static_cast<double>(k) / (stations - 1);
        const Vector3d c = centreAt(sc, p, u, standoff(rng)) + Vector3d(0, 10 * n(rng), 0);
        const double yaw = 2.0 * n(rng);
        for (double tilt : {o.tiltDeg, 0.0, -o.tiltDeg}) {
          if (count-- <= 0) break;
          poses.push_back(aim(c, p.ahead, yaw, tilt + 0.7 * n(rng)));
        }
      }
    } else {
      const double mid = 0.5 * (o.standoffMin + o.standoffMax), amp = 0.5 * (o.standoffMax - o.standoffMin);
      for (int k = 0; k < count; ++k) {
        const double u = count == 1 ? 0.5 : static_cast<double>(k) / (count - 1);
        Vector3d c = centreAt(sc, p, u, mid + amp * std::sin(2 * 3.14159265 * 1.3 * u));
        c.y() += 220 * std::sin(2 * 3.14159265 * 0.9 * u + 0.5);
        c += Vector3d(5 * n(rng), 5 * n(rng), 5 * n(rng));
        const double yaw = 8 * std::sin(2 * 3.14159265 * 0.7 * u) + 0.7 * n(rng);
        const double pitch = -12 * std::sin(2 * 3.14159265 * 0.9 * u + 0.5) + 0.7 * n(rng);
        poses.push_back(aim(c, p.ahead, yaw, pitch));
      }
    }
  }
  return poses;
}

}  // namespace dm::synth
