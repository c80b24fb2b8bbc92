#include "core/mesh/weld.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace coverit {

namespace {

constexpr VertexIndex kNone = std::numeric_limits<VertexIndex>::max();

/// The splitmix64 finaliser: a cheap, well-mixed 64-bit hash.
constexpr std::uint64_t mix(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

/// Smallest power of two ≥ 2n (and ≥ 16): the open-addressing table stays at most half full.
std::size_t table_size(std::size_t n) {
  std::size_t s = 16;
  while (s < 2 * n) s <<= 1;
  return s;
}

/// Bits of a coordinate with −0 folded onto +0, so that 0.0 and −0.0 weld.
std::uint64_t coordinate_bits(double d) { return std::bit_cast<std::uint64_t>(d + 0.0); }

std::uint64_t hash_position(const Vec3& p) {
  std::uint64_t h = mix(coordinate_bits(p.x));
  h = mix(h ^ coordinate_bits(p.y));
  return mix(h ^ coordinate_bits(p.z));
}

/// Tolerance 0: vertices with equal coordinates (== on each of the three doubles).
std::vector<VertexIndex> exact_representatives(const std::vector<Vec3>& pos) {
  const std::size_t n = pos.size();
  std::vector<VertexIndex> rep(n);
  const std::size_t size = table_size(n);
  const std::size_t mask = size - 1;
  std::vector<VertexIndex> slots(size, kNone);  // a representative vertex, or empty
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = pos[i];
    rep[i] = static_cast<VertexIndex>(i);
    if (!is_finite(p)) continue;  // NaN never equals anything: its own vertex
    std::size_t s = hash_position(p) & mask;
    while (slots[s] != kNone && !(pos[slots[s]] == p)) s = (s + 1) & mask;
    if (slots[s] == kNone)
      slots[s] = static_cast<VertexIndex>(i);
    else
      rep[i] = slots[s];
  }
  return rep;
}

struct Cell {
  std::int64_t x = 0, y = 0, z = 0;
  bool operator==(const Cell&) const = default;
};

std::int64_t cell_coordinate(double d, double tolerance) {
  constexpr double limit = 2305843009213693952.0;  // 2^61: far from overflow with ±1
  return static_cast<std::int64_t>(std::clamp(std::floor(d / tolerance), -limit, limit));
}

std::uint64_t hash_cell(const Cell& c) {
  std::uint64_t h = mix(static_cast<std::uint64_t>(c.x));
  h = mix(h ^ static_cast<std::uint64_t>(c.y));
  return mix(h ^ static_cast<std::uint64_t>(c.z));
}

/// Tolerance > 0: a hash grid holding the representatives (vertices not merged into an
/// earlier one). Each vertex looks for the earliest representative closer than the
/// tolerance. Cells are 2 × tolerance wide, so the ball of radius tolerance around a
/// point meets only the 2 × 2 × 2 cells on the sides of the cell's halves it lies in:
/// 8 look-ups instead of the 27 a cell of one tolerance needs, with the same result.
/// Bit-identical copies (most corners of an STL file) are first found by the exact
/// pass and take their first occurrence's representative without a grid search: the
/// earliest representative near a position does not change once it exists.
std::vector<VertexIndex> grid_representatives(const std::vector<Vec3>& pos, double tolerance) {
  const std::size_t n = pos.size();
  std::vector<VertexIndex> rep = exact_representatives(pos);
  std::size_t unique = 0;
  for (std::size_t i = 0; i < n; ++i) unique += rep[i] == i ? 1 : 0;

  struct Slot {
    Cell cell;
    VertexIndex head = kNone;  // first representative in the cell; kNone = empty slot
  };
  const std::size_t size = table_size(unique);
  const std::size_t mask = size - 1;
  std::vector<Slot> slots(size);
  std::vector<VertexIndex> next(n, kNone);  // next representative in the same cell
  const double tol2 = tolerance * tolerance;

  // The slot of cell c: where it is, or the empty slot where it would go.
  auto find_slot = [&](const Cell& c) {
    std::size_t s = hash_cell(c) & mask;
    while (slots[s].head != kNone && !(slots[s].cell == c)) s = (s + 1) & mask;
    return s;
  };

  for (std::size_t i = 0; i < n; ++i) {
    if (rep[i] != i) {
      rep[i] = rep[rep[i]];  // a copy of an earlier position, already resolved
      continue;
    }
    const Vec3& p = pos[i];
    if (!is_finite(p)) continue;
    // In half-cell units h = floor(p / tolerance): the cell is h >> 1, and the other
    // cell to search along an axis is the one on the side of the half p is in.
    std::int64_t lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      const std::int64_t h = cell_coordinate(p[d], tolerance);
      const std::int64_t c = h >> 1;  // floor division by 2, negative values too
      lo[d] = (h & 1) ? c : c - 1;
      hi[d] = lo[d] + 1;
    }
    VertexIndex best = kNone;
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
          const std::size_t s = find_slot(Cell{x, y, z});
          for (VertexIndex r = slots[s].head; r != kNone; r = next[r])
            if (r < best && squared_norm(pos[r] - p) < tol2) best = r;
        }
    if (best != kNone) {
      rep[i] = best;
      continue;
    }
    const Cell home{cell_coordinate(p.x, tolerance) >> 1, cell_coordinate(p.y, tolerance) >> 1,
                    cell_coordinate(p.z, tolerance) >> 1};
    Slot& slot = slots[find_slot(home)];
    slot.cell = home;
    next[i] = slot.head;
    slot.head = static_cast<VertexIndex>(i);
  }
  return rep;
}

}  // namespace

std::vector<VertexIndex> weld_map(const std::vector<Vec3>& positions, double tolerance,
                                  std::size_t* distinct) {
  std::vector<VertexIndex> map = tolerance > 0 ? grid_representatives(positions, tolerance)
                                               : exact_representatives(positions);
  // Representatives are their own representative and come before the vertices merged
  // into them, so one pass numbers them in order of first appearance.
  VertexIndex count = 0;
  for (std::size_t i = 0; i < map.size(); ++i) map[i] = map[i] == i ? count++ : map[map[i]];
  if (distinct) *distinct = count;
  return map;
}

std::size_t weld_vertices(Mesh& m, double tolerance) {
  std::size_t distinct = 0;
  const std::vector<VertexIndex> map = weld_map(m.vertices, tolerance, &distinct);
  const std::size_t merged = m.vertices.size() - distinct;
  if (merged == 0) return 0;
  std::vector<Vec3> kept(distinct);
  for (std::size_t i = m.vertices.size(); i-- > 0;) kept[map[i]] = m.vertices[i];  // first wins
  m.vertices = std::move(kept);
  for (Triangle& t : m.faces)
    for (VertexIndex& v : t) v = map[v];
  return merged;
}

}  // namespace coverit
