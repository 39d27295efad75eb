#include "tiles.h"

#include <algorithm>
#include <string>

namespace dm::detect {

std::vector<Tile> tileGrid(int width, int height, int rows, int cols, int overlap) {
  if (width <= 0 || height <= 0)
    throw MaskError("tiles: image size " + std::to_string(width) + "x" + std::to_string(height) + " is not positive");
  if (rows < 1 || cols < 1 || rows > height || cols > width)
    throw MaskError("tiles: a " + std::to_string(rows) + "x" + std::to_string(cols) + " grid does not fit a " +
                    std::to_string(width) + "x" + std::to_string(height) + " image");
  if (overlap < 0) throw MaskError("tiles: overlap must be >= 0 pixels");
  std::vector<Tile> out;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int x0 = c * width / cols, x1 = (c + 1) * width / cols;
      const int y0 = r * height / rows, y1 = (r + 1) * height / rows;
      const int ax = std::max(0, x0 - overlap), bx = std::min(width, x1 + overlap);
      const int ay = std::max(0, y0 - overlap), by = std::min(height, y1 + overlap);
      out.push_back({static_cast<int>(out.size()), r, c, cv::Rect(ax, ay, bx - ax, by - ay)});
    }
  return out;
}

std::vector<MaskInstance> mergeTiles(const std::vector<TilePrediction>& predictions, int width, int height) {
  std::vector<MaskInstance> out;
  for (const TilePrediction& p : predictions) {
    if ((p.tile.rect & cv::Rect(0, 0, width, height)) != p.tile.rect)
      throw MaskError("tiles: tile " + std::to_string(p.tile.index) + " lies outside the " + std::to_string(width) +
                      "x" + std::to_string(height) + " image");
    for (const MaskInstance& inst : p.instances) {
      MaskInstance m;
      m.cls = inst.cls;
      m.confidence = inst.confidence;
      for (const auto& poly : inst.polygons) {
        m.polygons.emplace_back();
        for (const auto& q : poly) m.polygons.back().emplace_back(q.x + p.tile.rect.x, q.y + p.tile.rect.y);
      }
      if (!inst.pixels.empty()) {
        if (inst.pixels.size() != p.tile.rect.size())
          throw MaskError("tiles: tile " + std::to_string(p.tile.index) + " has a " + std::to_string(inst.pixels.cols) +
                          "x" + std::to_string(inst.pixels.rows) + " raster mask for a " +
                          std::to_string(p.tile.rect.width) + "x" + std::to_string(p.tile.rect.height) + " tile");
        m.pixels = cv::Mat::zeros(height, width, CV_8U);
        cv::Mat target = m.pixels(p.tile.rect);
        inst.pixels.copyTo(target);
      }
      out.push_back(std::move(m));
    }
  }
  return out;
}

}  // namespace dm::detect
