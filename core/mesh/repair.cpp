#include "core/mesh/repair.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

#include "core/common/error.hpp"
#include "core/mesh/validate.hpp"

namespace coverit {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

bool repeats_vertex(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

std::string count_of(std::size_t n, const char* singular, const char* plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

/// Shortest round-trip text of a double, independent of the locale ("1e-06").
std::string number(double d) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, d);
  return std::string(buf, res.ptr);
}

/// Keeps the faces for which keep(f) is true, in order; returns how many were dropped.
template <class Keep>
std::size_t filter_faces(Mesh& m, Keep keep) {
  std::size_t out = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    if (keep(f)) m.faces[out++] = m.faces[f];
  const std::size_t dropped = m.faces.size() - out;
  m.faces.resize(out);
  return dropped;
}

std::size_t drop_duplicate_faces(Mesh& m) {
  struct Sorted {
    Triangle v;
    std::uint32_t face;
    bool operator<(const Sorted& o) const { return v != o.v ? v < o.v : face < o.face; }
  };
  std::vector<Sorted> s(m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    Triangle t = m.faces[f];
    std::sort(t.begin(), t.end());
    s[f] = {t, static_cast<std::uint32_t>(f)};
  }
  std::sort(s.begin(), s.end());
  std::vector<std::uint8_t> duplicate(m.faces.size(), 0);
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s[i].v == s[i - 1].v) duplicate[s[i].face] = 1;  // a later copy of an earlier face
  return filter_faces(m, [&](std::size_t f) { return !duplicate[f]; });
}

/// For each half-edge 3f+k (from corner k to corner k+1 of face f), the half-edge of the
/// other face on the same edge when exactly two faces share it; kNone otherwise.
/// Faces repeating a vertex have no partners.
std::vector<std::uint32_t> manifold_partners(const Mesh& m) {
  struct HalfEdge {
    std::uint64_t key;
    std::uint32_t he;
    bool operator<(const HalfEdge& o) const { return key != o.key ? key < o.key : he < o.he; }
  };
  std::vector<HalfEdge> hes;
  hes.reserve(3 * m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Triangle& t = m.faces[f];
    if (repeats_vertex(t)) continue;
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint64_t a = t[k], b = t[(k + 1) % 3];
      hes.push_back({a < b ? (a << 32 | b) : (b << 32 | a), static_cast<std::uint32_t>(3 * f + k)});
    }
  }
  std::sort(hes.begin(), hes.end());
  std::vector<std::uint32_t> partner(3 * m.faces.size(), kNone);
  for (std::size_t i = 0; i < hes.size();) {
    std::size_t j = i + 1;
    while (j < hes.size() && hes[j].key == hes[i].key) ++j;
    if (j - i == 2) {
      partner[hes[i].he] = hes[i + 1].he;
      partner[hes[i + 1].he] = hes[i].he;
    }
    i = j;
  }
  return partner;
}

void flip(Triangle& t) { std::swap(t[1], t[2]); }

/// Orientation and outward steps on faces connected through manifold edges.
struct OrientOutcome {
  std::size_t orient_flips = 0;
  std::size_t oriented_components = 0;  ///< components where orient flipped something
  std::size_t outward_flips = 0;
  std::size_t outward_components = 0;
  std::size_t unorientable = 0;
  std::vector<std::uint8_t> flipped;  ///< per face: orientation now differs from before
};

OrientOutcome orient_faces(Mesh& m, bool orient, bool outward) {
  OrientOutcome out;
  const std::size_t nf = m.faces.size();
  out.flipped.assign(nf, 0);
  const std::vector<std::uint32_t> partner = manifold_partners(m);

  // BFS over manifold edges: parity[g] = whether g must be flipped relative to the seed
  // of its component for the two faces of every edge to traverse it in opposite ways.
  std::vector<std::int8_t> parity(nf, -1);
  std::vector<std::uint32_t> order;  // faces by component, each component contiguous
  order.reserve(nf);
  for (std::size_t seed = 0; seed < nf; ++seed) {
    if (parity[seed] >= 0 || repeats_vertex(m.faces[seed])) continue;
    const std::size_t begin = order.size();
    parity[seed] = 0;
    order.push_back(static_cast<std::uint32_t>(seed));
    bool contradiction = false;  // no consistent orientation exists
    bool conflicts = false;      // the faces as they are disagree somewhere
    bool closed = true;          // every edge has a partner
    std::size_t ones = 0;
    for (std::size_t q = begin; q < order.size(); ++q) {
      const std::uint32_t f = order[q];
      for (std::uint32_t k = 0; k < 3; ++k) {
        const std::uint32_t h = 3 * f + k, o = partner[h];
        if (o == kNone) {
          closed = false;
          continue;
        }
        const std::uint32_t g = o / 3;
        const bool same_direction = m.faces[f][k] == m.faces[g][o % 3];
        conflicts = conflicts || same_direction;
        const auto want = static_cast<std::int8_t>(parity[f] ^ (same_direction ? 1 : 0));
        if (parity[g] < 0) {
          parity[g] = want;
          ones += static_cast<std::size_t>(want);
          order.push_back(g);
        } else if (parity[g] != want) {
          contradiction = true;
        }
      }
    }
    const auto faces = std::span(order).subspan(begin);
    if (contradiction) {
      ++out.unorientable;
      continue;  // left as it is
    }
    if (orient && ones > 0) {
      // Flip the smaller side so that the fewest faces change.
      const std::int8_t flip_parity = 2 * ones <= faces.size() ? 1 : 0;
      for (std::uint32_t f : faces)
        if (parity[f] == flip_parity) {
          flip(m.faces[f]);
          out.flipped[f] ^= 1;
          ++out.orient_flips;
        }
      ++out.oriented_components;
      conflicts = false;
    }
    if (outward && closed && !conflicts) {
      double six_volume = 0;
      for (std::uint32_t f : faces) {
        const Triangle& t = m.faces[f];
        six_volume += dot(m.vertices[t[0]], cross(m.vertices[t[1]], m.vertices[t[2]]));
      }
      if (six_volume < 0) {
        for (std::uint32_t f : faces) {
          flip(m.faces[f]);
          out.flipped[f] ^= 1;
        }
        out.outward_flips += faces.size();
        ++out.outward_components;
      }
    }
  }
  return out;
}

std::size_t remove_isolated_vertices(Mesh& m) {
  std::vector<VertexIndex> map(m.vertices.size(), std::numeric_limits<VertexIndex>::max());
  for (const Triangle& t : m.faces)
    for (VertexIndex v : t) map[v] = 0;
  VertexIndex n = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    if (map[v] == 0) {
      map[v] = n;
      m.vertices[n++] = m.vertices[v];
    }
  const std::size_t removed = m.vertices.size() - n;
  m.vertices.resize(n);
  for (Triangle& t : m.faces)
    for (VertexIndex& v : t) v = map[v];
  return removed;
}

}  // namespace

RepairResult repair(const Mesh& m, const RepairOptions& o) {
  if (3 * m.faces.size() >= kNone)
    throw InternalError("repair: too many faces (" + std::to_string(m.faces.size()) + ")");
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (VertexIndex v : m.faces[f])
      if (v >= m.vertices.size())
        throw InternalError("repair: face " + std::to_string(f) + " uses vertex " + std::to_string(v) +
                            " of " + std::to_string(m.vertices.size()));
  RepairResult r;
  r.mesh = m;
  Mesh& mesh = r.mesh;

  if (o.weld) {
    r.welded_vertices = weld_vertices(mesh, o.weld_tolerance_mm);
    if (r.welded_vertices > 0)
      r.actions.push_back("welded " + count_of(r.welded_vertices, "duplicate vertex", "duplicate vertices") +
                          " (tolerance " + number(o.weld_tolerance_mm) + " mm)");
  }
  if (o.drop_degenerate) {
    r.dropped_degenerate = filter_faces(
        mesh, [&](std::size_t f) { return !is_degenerate_face(mesh, f, o.degenerate_relative_area); });
    if (r.dropped_degenerate > 0)
      r.actions.push_back("dropped " + count_of(r.dropped_degenerate, "degenerate face", "degenerate faces"));
  }
  if (o.drop_duplicates) {
    r.dropped_duplicates = drop_duplicate_faces(mesh);
    if (r.dropped_duplicates > 0)
      r.actions.push_back("dropped " + count_of(r.dropped_duplicates, "duplicate face", "duplicate faces"));
  }
  if (o.orient || o.outward) {
    const OrientOutcome oo = orient_faces(mesh, o.orient, o.outward);
    r.unorientable_components = oo.unorientable;
    r.flipped_faces = static_cast<std::size_t>(std::count(oo.flipped.begin(), oo.flipped.end(), 1));
    if (oo.orient_flips > 0)
      r.actions.push_back("flipped " + count_of(oo.orient_flips, "face", "faces") +
                          " so that neighbouring faces agree (" +
                          count_of(oo.oriented_components, "component", "components") + ")");
    if (oo.outward_flips > 0)
      r.actions.push_back("turned " + count_of(oo.outward_components, "closed component", "closed components") +
                          " outward (" + count_of(oo.outward_flips, "face", "faces") + " flipped)");
  }
  if (o.remove_isolated) {
    r.removed_isolated = remove_isolated_vertices(mesh);
    if (r.removed_isolated > 0)
      r.actions.push_back("removed " + count_of(r.removed_isolated, "isolated vertex", "isolated vertices"));
  }
  return r;
}

}  // namespace coverit
