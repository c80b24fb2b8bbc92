#pragma once
// Topology of a set of faces (a chart, or a candidate union of charts) in one pass over
// its faces, with scratch buffers that are reused between calls (no allocation once warm).
#include <cstdint>
#include <vector>

#include "core/mesh/mesh.hpp"
#include "core/segment/face_graph.hpp"
#include "core/segment/segment.hpp"

namespace coverit::detail {

class RegionTopology {
public:
  /// `faces`: the set; `inside(f)`: membership test consistent with it.
  template <class Inside>
  ChartTopology compute(const Mesh& m, const FaceGraph& g, const std::vector<std::uint32_t>& faces, Inside inside) {
    ChartTopology t;
    t.faces = faces.size();
    if (faces.empty()) return t;
    if (vstamp_.size() < m.vertices.size()) {
      vstamp_.assign(m.vertices.size(), 0);
      vhead_.assign(m.vertices.size(), 0);
    }
    if (++stamp_ == 0) {
      std::fill(vstamp_.begin(), vstamp_.end(), 0);
      stamp_ = 1;
    }
    std::size_t vertices = 0;
    bfrom_.clear();
    bto_.clear();
    for (std::uint32_t f : faces) {
      const Triangle& tri = m.faces[f];
      for (int k = 0; k < 3; ++k) {
        if (vstamp_[tri[k]] != stamp_) {
          vstamp_[tri[k]] = stamp_;
          vhead_[tri[k]] = kNoFace;
          ++vertices;
        }
        const std::uint32_t n = g.neighbour[f][k];
        if (n == kNoFace || !inside(n)) {
          bfrom_.push_back(tri[k]);
          bto_.push_back(tri[(k + 1) % 3]);
        }
      }
    }
    const std::size_t b = bfrom_.size();
    const std::size_t edges = (3 * faces.size() - b) / 2 + b;
    t.euler_characteristic = static_cast<int>(vertices) - static_cast<int>(edges) + static_cast<int>(faces.size());
    // Boundary loops: chain boundary half-edges head to tail.
    bnext_.assign(b, kNoFace);
    used_.assign(b, 0);
    for (std::size_t i = 0; i < b; ++i) {
      bnext_[i] = vhead_[bfrom_[i]];
      vhead_[bfrom_[i]] = static_cast<std::uint32_t>(i);
    }
    for (std::size_t i = 0; i < b; ++i) {
      if (used_[i]) continue;
      ++t.boundary_loops;
      std::uint32_t cur = static_cast<std::uint32_t>(i);
      while (cur != kNoFace && !used_[cur]) {
        used_[cur] = 1;
        std::uint32_t nx = vhead_[bto_[cur]];
        while (nx != kNoFace && used_[nx]) nx = bnext_[nx];
        cur = nx;
      }
    }
    // Connectivity.
    if (fmark_.size() < g.num_faces()) fmark_.assign(g.num_faces(), 0);
    if (++fstamp_ == 0) {
      std::fill(fmark_.begin(), fmark_.end(), 0);
      fstamp_ = 1;
    }
    stack_.clear();
    stack_.push_back(faces.front());
    fmark_[faces.front()] = fstamp_;
    std::size_t reached = 0;
    while (!stack_.empty()) {
      const std::uint32_t f = stack_.back();
      stack_.pop_back();
      ++reached;
      for (std::uint32_t n : g.neighbour[f])
        if (n != kNoFace && fmark_[n] != fstamp_ && inside(n)) {
          fmark_[n] = fstamp_;
          stack_.push_back(n);
        }
    }
    t.connected = reached == faces.size();
    return t;
  }

private:
  std::vector<std::uint32_t> vstamp_, vhead_, bfrom_, bto_, bnext_, fmark_, stack_;
  std::vector<char> used_;
  std::uint32_t stamp_ = 0, fstamp_ = 0;
};

}  // namespace coverit::detail
