// `defectmap synth`: generate a synthetic inspection dataset with exact ground truth (see synth/synth.h).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <regex>

#include "commands.h"
#include "run/progress.h"
#include "synth/synth.h"

namespace dm::cli {

namespace {

void parseSize(const std::string& text, const char* what, int& w, int& h) {
  std::smatch m;
  if (!std::regex_match(text, m, std::regex(R"((\d+)[xX](\d+))")))
    throw UsageError(std::string(what) + " '" + text + "': expected WIDTHxHEIGHT, e.g. 1920x1080");
  w = std::stoi(m[1]);
  h = std::stoi(m[2]);
}

}  // namespace

Handler addSynth(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth", "Generate a synthetic RGB-D inspection scene with ground truth and simulated detections");
  cmd->footer("Example:\n  defectmap synth --preset abutment --seed 7 --frames 48 --rgb 1920x1080 --out abutment-7");
  struct Args {
    synth::SynthOptions o;
    std::string out, rgb, depth, standoff;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--preset", a->o.preset, "abutment, diaphragm or ci (small and quick)")->capture_default_str();
  cmd->add_option("--seed", a->o.seed, "random seed: same seed and options give byte-identical files")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "output folder (must not exist, unless --force and it is a synth folder)")
      ->required();
  cmd->add_option("--frames", a->o.trajectory.frames, "number of frames (default: the preset's)");
  cmd->add_option("--trajectory", a->o.trajectory.kind, "robot (stations with up/level/down tilts) or handheld")
      ->capture_default_str();
  cmd->add_option("--rgb", a->rgb, "RGB size WxH (default 3840x2160; ci 768x432)");
  cmd->add_option("--depth", a->depth, "depth size WxH (default 512x512; ci 256x256)");
  cmd->add_option("--standoff", a->standoff, "camera standoff range MIN:MAX in mm (default 500:700)");
  cmd->add_option("--samples", a->o.rgbSamples, "supersampling grid side near defects and edges")
      ->capture_default_str();
  cmd->add_option("--threads", a->o.threads, "worker threads (default: all cores)");
  cmd->add_flag("--force", a->o.force, "replace an existing synth output folder");
  auto& d = a->o.detector;
  cmd->add_option("--detect-prob", d.detectProb, "detector: per-view probability for a large, frontal, visible defect")
      ->capture_default_str();
  cmd->add_option("--miss", d.systematicMiss, "detector: fraction of defects never detected")->capture_default_str();
  cmd->add_option("--confusion", d.confusion, "detector: probability of a class swap")->capture_default_str();
  cmd->add_option("--distractor-rate", d.distractorRate,
                  "detector: per-view false-positive rate on stains, joints, tie holes")
      ->capture_default_str();
  cmd->add_option("--fp-per-image", d.randomFpPerImage, "detector: random false positives per image")
      ->capture_default_str();
  cmd->add_option("--jitter", d.jitterPx, "detector: mask boundary jitter (px at the model's 640-px input)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 50.0));
  cmd->add_option("--dilate", d.dilatePx, "detector: mask dilation (px at the model's 640-px input; negative erodes)")
      ->capture_default_str();
  cmd->add_option("--transfer", a->o.photometry.transfer,
                  "images' transfer curve: random (one of linear, srgb, gamma 1.8-2.4), linear, srgb or gamma:G")
      ->capture_default_str();
  cmd->add_option("--blur", a->o.photometry.blur, "optics' Gaussian blur sigma in px, or random (0.4-1.5)")
      ->capture_default_str();
  cmd->add_option("--jpeg", a->o.photometry.jpeg, "JPEG quality of the RGB images, 0 for PNG, or random (PNG or 70-95)")
      ->capture_default_str();
  cmd->add_option("--depth-sigma", a->o.depthNoise.baseMm, "depth noise: sigma at zero range (mm)")
      ->capture_default_str();
  cmd->add_option("--depth-sigma-rel", a->o.depthNoise.relative, "depth noise: sigma growth per mm of range")
      ->capture_default_str();
  return [a] {
    synth::SynthOptions o = a->o;
    if (!a->rgb.empty()) parseSize(a->rgb, "--rgb", o.rgbWidth, o.rgbHeight);
    if (!a->depth.empty()) parseSize(a->depth, "--depth", o.depthWidth, o.depthHeight);
    if (!a->standoff.empty()) {
      std::smatch m;
      if (!std::regex_match(a->standoff, m, std::regex(R"((\d+(?:\.\d*)?):(\d+(?:\.\d*)?))")))
        throw UsageError("--standoff '" + a->standoff + "': expected MIN:MAX in mm, e.g. 500:700");
      o.trajectory.standoffMin = std::stod(m[1]);
      o.trajectory.standoffMax = std::stod(m[2]);
    }
    run::Progress bar("synth", 0);
    const auto s = synth::generateDataset(o, a->out, [&bar](int done, int total) {
      bar.set(static_cast<std::size_t>(done), static_cast<std::size_t>(total));
    });
    bar.done();
    std::FILE* out = humanOut();
    std::fprintf(out, "synth: %s, %d frames, %d defects, %.1f s (%.2f s per frame)\n", s.out.string().c_str(), s.frames,
                 s.defects, s.seconds, s.seconds / std::max(1, s.frames));
    std::fprintf(out,
        "simulated detector (defect-level proxy): without voting precision %.2f recall %.2f; "
        "with voting precision %.2f recall %.2f\n",
        s.stats.precisionNoVote, s.stats.recallNoVote, s.stats.precisionVote, s.stats.recallVote);
    return 0;
  };
}

}  // namespace dm::cli
