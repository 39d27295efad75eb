#include "area_pieces.h"

#include <stdexcept>

#include "cluster/union_find.h"

namespace dm::quantify {

void AreaPieces::addView(const std::vector<int>& members, const std::vector<int>& components) {
  if (members.size() != components.size()) throw std::invalid_argument("AreaPieces::addView: one component per member");
  for (std::size_t a = 0; a < members.size(); ++a)
    for (std::size_t b = a + 1; b < members.size(); ++b) {
      if (components[a] == 0 || components[b] == 0 || members[a] == members[b]) continue;
      const auto key = std::minmax(members[a], members[b]);
      Pair& p = pairs_[{key.first, key.second}];
      (components[a] == components[b] ? p.together : p.apart) += 1;
    }
}

std::vector<std::vector<int>> AreaPieces::groups(int minTogether) const {
  cluster::UnionFind uf(n_);
  bool any = false;
  for (const auto& [key, p] : pairs_)
    if (p.together >= minTogether && p.apart == 0 && uf.find(key.first) != uf.find(key.second)) {
      uf.unite(key.first, key.second);
      any = true;
    }
  return any ? uf.groups() : std::vector<std::vector<int>>{};
}

}  // namespace dm::quantify
