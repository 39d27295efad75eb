#include "colmap_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "colmap_diagnosis.h"

extern char** environ;

namespace dm::sfm {

namespace fs = std::filesystem;

namespace {

struct Result {
  int exitCode = -1;
  bool started = false;
  std::string error;
};

// Runs argv with stdout and stderr into one pipe; every line goes to `log` and to `onLine`.
Result run(const std::vector<std::string>& argv, std::ofstream& log, const std::function<void(const std::string&)>& onLine) {
  Result r;
  int fds[2];
  if (::pipe(fds) != 0) {
    r.error = std::strerror(errno);
    return r;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  log << "$";
  for (const auto& a : argv) log << ' ' << a;
  log << '\n';
  const int rc = posix_spawnp(&pid, argv[0].c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    r.error = std::strerror(rc);
    return r;
  }
  r.started = true;
  std::string pending;
  std::array<char, 4096> buf;
  while (true) {
    const ssize_t n = ::read(fds[0], buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    log.write(buf.data(), n);
    pending.append(buf.data(), static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = pending.find_first_of("\n\r")) != std::string::npos) {
      if (nl > 0 && onLine) onLine(pending.substr(0, nl));
      pending.erase(0, nl + 1);
    }
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  log.flush();
  return r;
}

std::string join(const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(12);
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
  return s.str();
}

struct Session {
  const ColmapOptions& o;
  fs::path work;
  std::ofstream log;
  ColmapProgress progress;
  Session(const ColmapOptions& opt, const fs::path& w, const ColmapProgress& p) : o(opt), work(w), progress(p) {
    fs::create_directories(work);
    log.open(work / "colmap.log", std::ios::app);
    if (!log) throw std::runtime_error("cannot write " + (work / "colmap.log").string());
  }
  void step(const std::string& name, std::vector<std::string> args, int total) {
    args.insert(args.begin(), {o.executable, name});
    int done = 0;
    static const std::regex processed(R"(Processed file \[(\d+)/(\d+)\])");
    static const std::regex registering(R"(Registering image #\d+ \((\d+)\))");
    static const std::regex matching(R"(Matching (?:block|image) \[(\d+)/(\d+)\])");
    if (progress) progress(name, 0, total);
    StepDiagnosis why;
    const Result r = run(args, log, [&](const std::string& line) {
      why.line(line);
      std::smatch m;
      if (std::regex_search(line, m, processed) || std::regex_search(line, m, matching)) {
        done = std::stoi(m[1]);
        if (progress) progress(name, done, std::stoi(m[2]));
      } else if (std::regex_search(line, m, registering)) {
        done = std::stoi(m[1]);
        if (progress) progress(name, done, total);
      }
    });
    if (!r.started)
      throw std::runtime_error("COLMAP could not be started ('" + o.executable + "': " + r.error +
                               "); install the colmap package or set reconstruct.colmap");
    if (r.exitCode != 0) {
      const std::string reason = why.reason();
      throw std::runtime_error("COLMAP " + name + " failed (exit " + std::to_string(r.exitCode) + ")" +
                               (reason.empty() ? "" : ": " + reason) + "; " + colmapAdvice(name) + "; the whole output is in " +
                               (work / "colmap.log").string());
    }
  }
};

void prepareImages(const fs::path& work, const std::vector<ColmapImageInput>& images) {
  const fs::path dir = work / "images";
  fs::create_directories(dir);
  for (const auto& im : images) {
    const fs::path link = dir / im.name;
    std::error_code ec;
    fs::remove(link, ec);
    fs::create_symlink(fs::absolute(im.file), link, ec);
    if (ec) fs::copy_file(im.file, link, fs::copy_options::overwrite_existing);
  }
}

void extractAndMatch(Session& s, const geom::Camera& camera, const std::vector<ColmapImageInput>& images) {
  const fs::path db = s.work / "database.db";
  fs::remove(db);
  const io::ColmapCamera cc = io::fromCamera(camera);
  const int threads = s.o.threads;
  s.step("feature_extractor",
         {"--database_path", db.string(), "--image_path", (s.work / "images").string(), "--ImageReader.single_camera", "1",
          "--ImageReader.camera_model", cc.model, "--ImageReader.camera_params", join(cc.params),
          "--SiftExtraction.use_gpu", "0", "--SiftExtraction.max_image_size", std::to_string(s.o.maxImageSize),
          "--SiftExtraction.num_threads", std::to_string(threads)},
         static_cast<int>(images.size()));
  if (s.o.matcher == "exhaustive")
    s.step("exhaustive_matcher", {"--database_path", db.string(), "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads",
                                  std::to_string(threads)},
           0);
  else
    s.step("sequential_matcher", {"--database_path", db.string(), "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads",
                                  std::to_string(threads), "--SequentialMatching.overlap", std::to_string(s.o.sequentialOverlap)},
           0);
}

}  // namespace

io::ColmapModel runColmapMapper(const ColmapOptions& o, const fs::path& work, const geom::Camera& camera,
                                const std::vector<ColmapImageInput>& images, const ColmapProgress& progress) {
  Session s(o, work, progress);
  prepareImages(work, images);
  extractAndMatch(s, camera, images);
  const fs::path sparse = work / "sparse";
  fs::remove_all(sparse);
  fs::create_directories(sparse);
  s.step("mapper",
         {"--database_path", (work / "database.db").string(), "--image_path", (work / "images").string(), "--output_path",
          sparse.string(), "--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point", "0",
          "--Mapper.ba_refine_extra_params", "0", "--Mapper.num_threads", std::to_string(o.threads)},
         static_cast<int>(images.size()));
  io::ColmapModel best;
  bool any = false;
  for (const auto& e : fs::directory_iterator(sparse)) {
    if (!e.is_directory()) continue;
    io::ColmapModel m = io::readColmapModel(e.path());
    if (!any || m.images.size() > best.images.size()) best = std::move(m), any = true;
  }
  if (!any || best.images.empty())
    throw std::runtime_error("COLMAP mapper made no model from " + std::to_string(images.size()) +
                             " images (no pair with enough matches); " + colmapAdvice("mapper") +
                             "; the whole output is in " + (work / "colmap.log").string());
  return best;
}

io::ColmapModel runColmapTriangulator(const ColmapOptions& o, const fs::path& work, const geom::Camera& camera,
                                      const std::vector<ColmapImageInput>& images, const ColmapProgress& progress) {
  Session s(o, work, progress);
  prepareImages(work, images);
  extractAndMatch(s, camera, images);
  // The known model: COLMAP matches image names to the database's, and image ids must agree with it; the
  // database numbers images in the order the extractor met them (sorted by name), so ids follow that order.
  std::vector<const ColmapImageInput*> sorted;
  for (const auto& im : images) sorted.push_back(&im);
  std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->name < b->name; });
  io::ColmapModel known;
  known.cameras[1] = io::fromCamera(camera);
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (!sorted[i]->pose) throw std::invalid_argument("triangulation needs a pose for every image (" + sorted[i]->name + ")");
    io::ColmapImage im;
    im.pose = *sorted[i]->pose;
    im.camera = 1;
    im.name = sorted[i]->name;
    known.images[static_cast<std::uint32_t>(i + 1)] = im;
  }
  io::writeColmapModel(known, work / "known", io::ColmapFormat::Text);
  const fs::path out = work / "triangulated";
  fs::remove_all(out);
  fs::create_directories(out);
  s.step("point_triangulator",
         {"--database_path", (work / "database.db").string(), "--image_path", (work / "images").string(), "--input_path",
          (work / "known").string(), "--output_path", out.string(), "--Mapper.ba_refine_focal_length", "0",
          "--Mapper.ba_refine_principal_point", "0", "--Mapper.ba_refine_extra_params", "0"},
         static_cast<int>(images.size()));
  return io::readColmapModel(out);
}

std::string colmapVersion(const std::string& executable) {
  std::ofstream devnull("/dev/null");
  std::string version;
  const Result r = run({executable, "help"}, devnull, [&](const std::string& line) {
    if (version.empty() && line.find("COLMAP") != std::string::npos) version = line;
  });
  return r.started ? version : "";
}

}  // namespace dm::sfm
