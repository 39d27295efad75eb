// Crop Mode (paper 000 §2.2): the image cut into a grid of overlapping tiles for the detector, and the tiles'
// predictions merged back by union into full-image masks. Tiles cover whole pixels; a tile's pixel (x, y) is
// the image's (x + rect.x, y + rect.y).
#pragma once
#include <opencv2/core.hpp>
#include <vector>

#include "masks.h"

namespace dm::detect {

struct Tile {
  int index = 0, row = 0, col = 0;
  cv::Rect rect;  // in image pixels
};

// rows x cols tiles of about equal size, each grown by `overlap` pixels into its neighbours (clamped to the image).
std::vector<Tile> tileGrid(int width, int height, int rows, int cols, int overlap);

struct TilePrediction {
  Tile tile;
  std::vector<MaskInstance> instances;  // in the tile's pixel coordinates (e.g. readYoloSeg with the tile's size)
};

// Instances in the coordinates of the width x height image (raster masks placed into image-sized masks).
// Rasterized together (rasterize ORs by class: a union), a defect cut by tile borders becomes one region: the
// tiles' parts of it, ORed, give the pixels of the untiled mask. (Tested exactly with raster parts and with
// polygons a tile sees whole. Polygons the detector draws separately per tile can differ from an untiled one
// by outline pixels: new vertices where a border cuts it, and fillPoly's boundary rule.)
std::vector<MaskInstance> mergeTiles(const std::vector<TilePrediction>& predictions, int width, int height);

}  // namespace dm::detect
