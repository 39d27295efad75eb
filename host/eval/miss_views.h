// Why a defect was missed, from the scene's images: in how many frames the ground truth's instance image
// (gt_masks/NNNNNN.png, defect id + 1) holds it, in how many the detector's label map beside it (masks/NNNNNN.png,
// class + 1, 0 background, 255 ignore) covers at least `minCover` of its pixels, and in how many of those with the defect's own class. A
// defect detected in views enough to pass the simulator's defect-level proxy can still be lost by the point vote:
// seen in too few views for it (the vote's min_views), or detected with classes that disagree.
#pragma once
#include <filesystem>
#include <map>
#include <vector>

namespace dm::eval {

struct MissViews {
  int holding = 0;    // frames whose ground truth holds the defect
  int detected = 0;   // of those, frames where the detector's masks cover at least minCover of it
  int withClass = 0;  // of those, frames where most of the covered pixels have the defect's class
};

// Whether the frames agree on a defect as a vote can use: masked with its class in two frames or more, and in half
// the frames that hold it or more. The simulator's proxy also counts a defect one frame of one or two detects, which
// a vote cannot tell from a false detection of one view; a vote that needs two views to agree should keep every
// defect this holds for (and keeps more: a frame's mask may cover less than `minCover` of a defect and still vote).
inline bool viewsAgree(const MissViews& v) { return v.withClass >= 2 && 2 * v.withClass >= v.holding; }

// Per GT id in `ids` (their classes `cls`, same order): the counts over the frames of `sceneDir`. Empty where the
// scene has no gt_masks/ or masks/ (a scene without the simulator's images); a frame whose two images cannot be
// read, or differ in size, is skipped.
std::map<int, MissViews> missViews(const std::filesystem::path& sceneDir, const std::vector<int>& ids,
                                   const std::vector<int>& cls, double minCover = 0.3);

}  // namespace dm::eval
