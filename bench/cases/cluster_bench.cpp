// Clustering (host, CPU): our DBSCAN over FLANN and the full direction-aware clustering, against Open3D's
// PointCloud::ClusterDBSCAN (when built with it) on the same points and eps. Each implementation runs in a
// forked child, so its peak memory (max RSS above the child's starting RSS) is its own.
#include "cases/cluster_bench.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>

#include "cluster/dbscan.h"
#include "cluster/instances.h"

#ifdef DEFECTMAP_HAVE_OPEN3D
#include <open3d/geometry/PointCloud.h>
#endif

namespace dm::bench {

namespace {

// A wall of cracks: straight and gently curved lines of points, 2 points per 1.5 mm across a 2 mm band,
// plus 2 % scattered noise; about n points.
std::vector<Eigen::Vector3f> crackWall(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<Eigen::Vector3f> pts;
  const float wall = std::sqrt(static_cast<float>(n)) * 30.0f;  // the same crack density at every n
  while (pts.size() < n * 0.98) {
    const Eigen::Vector2f a(u(rng) * wall, u(rng) * wall);
    const float heading = u(rng) * 3.14159f, bend = (u(rng) - 0.5f) * 0.004f, len = 150 + 500 * u(rng);
    float h = heading;
    Eigen::Vector2f p = a;
    for (float s = 0; s < len; s += 1.5f) {
      h += bend * 1.5f;
      p += 1.5f * Eigen::Vector2f(std::cos(h), std::sin(h));
      const Eigen::Vector2f nrm(-std::sin(h), std::cos(h));
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2f q = p + (u(rng) * 2 - 1) * nrm;
        pts.emplace_back(q.x(), q.y(), (u(rng) - 0.5f) * 0.6f);
      }
    }
  }
  while (pts.size() < n) pts.emplace_back(u(rng) * wall, u(rng) * wall, (u(rng) - 0.5f) * 50);
  pts.resize(n);
  return pts;
}

long rssKb() {
  std::ifstream in("/proc/self/statm");
  long size = 0, resident = 0;
  in >> size >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

struct Measured {
  double ms = 0, peakMb = 0;
  std::vector<int> labels;
  bool ok = false;
};

// Runs f (returning labels) in a child; returns its time, peak memory above its start, and labels.
template <class F>
Measured inChild(F&& f, std::size_t n) {
  int fd[2];
  Measured m;
  if (pipe(fd) != 0) return m;
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const long start = rssKb();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<int> labels = f();
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const double peak = (ru.ru_maxrss - start) / 1024.0;
    labels.resize(n, -2);
    if (write(fd[1], &ms, sizeof ms) < 0 || write(fd[1], &peak, sizeof peak) < 0 ||
        write(fd[1], labels.data(), labels.size() * sizeof(int)) < 0)
      _exit(1);
    _exit(0);
  }
  close(fd[1]);
  m.labels.resize(n);
  auto readAll = [&](void* p, std::size_t bytes) {
    char* c = static_cast<char*>(p);
    while (bytes > 0) {
      const ssize_t r = read(fd[0], c, bytes);
      if (r <= 0) return false;
      c += r;
      bytes -= static_cast<std::size_t>(r);
    }
    return true;
  };
  m.ok =
      readAll(&m.ms, sizeof m.ms) && readAll(&m.peakMb, sizeof m.peakMb) && readAll(m.labels.data(), n * sizeof(int));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  m.ok = m.ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return m;
}

// Cluster-for-cluster agreement: the fraction of points that are noise in both, or whose cluster maps
// one-to-one (each of our clusters to the Open3D cluster holding most of its points, and back).
double agreement(const std::vector<int>& a, const std::vector<int>& b, int& clustersA, int& clustersB) {
  std::map<std::pair<int, int>, int> joint;
  std::map<int, int> sizeA, sizeB;
  for (std::size_t i = 0; i < a.size(); ++i) ++joint[{a[i], b[i]}];
  std::map<int, std::pair<int, int>> bestAB, bestBA;  // cluster -> (partner, count)
  for (auto& [k, c] : joint) {
    if (c > bestAB[k.first].second) bestAB[k.first] = {k.second, c};
    if (c > bestBA[k.second].second) bestBA[k.second] = {k.first, c};
  }
  std::size_t agree = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] < 0 || b[i] < 0) {
      agree += a[i] < 0 && b[i] < 0;
      continue;
    }
    agree += bestAB[a[i]].first == b[i] && bestBA[b[i]].first == a[i];
  }
  clustersA = clustersB = 0;
  for (auto& [k, v] : bestAB) clustersA += k >= 0;
  for (auto& [k, v] : bestBA) clustersB += k >= 0;
  return static_cast<double>(agree) / a.size();
}

}  // namespace

std::vector<ClusterRow> runClusterBench(const std::vector<std::size_t>& sizes) {
  std::vector<ClusterRow> rows;
  for (std::size_t n : sizes) {
    std::fprintf(stderr, "bench: cluster %zu points\n", n);
    const auto pts = crackWall(n, 17);
    const double eps = 3.0;
    const int minPts = 5;
    ClusterRow r;
    r.points = n;
    r.eps = eps;
    const Measured ours = inChild([&] { return cluster::dbscan(pts, {eps, minPts}).label; }, n);
    const Measured full = inChild(
        [&] {
          cluster::ClusterOptions o;
          o.eps = eps;
          o.minPts = minPts;
          return cluster::clusterDefects(pts, std::vector<int>(pts.size(), 0), o).instanceOf;
        },
        n);
    r.dbscanMs = ours.ms;
    r.dbscanPeakMb = ours.peakMb;
    r.fullMs = full.ms;
    r.fullPeakMb = full.peakMb;
    for (int l : ours.labels) r.clusters = std::max(r.clusters, l + 1);
    for (int l : full.labels) r.instances = std::max(r.instances, l + 1);
#ifdef DEFECTMAP_HAVE_OPEN3D
    const Measured o3d = inChild(
        [&] {
          open3d::geometry::PointCloud pc;
          pc.points_.reserve(pts.size());
          for (const auto& p : pts) pc.points_.push_back(p.cast<double>());
          return pc.ClusterDBSCAN(eps, minPts, false);
        },
        n);
    if (o3d.ok) {
      r.peer = "open3d";
      r.peerMs = o3d.ms;
      r.peerPeakMb = o3d.peakMb;
      r.agreement = agreement(ours.labels, o3d.labels, r.clusters, r.peerClusters);
    }
#endif
    rows.push_back(r);
  }
  return rows;
}

}  // namespace dm::bench
