#include "devices/plan/order.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coverit::devices {
namespace {

double dist(PointMm a, PointMm b) { return std::hypot(a.x - b.x, a.y - b.y); }

PointMm start_of(const OrderItem& it, std::size_t s) { return it.starts[s]; }
PointMm end_of(const OrderItem& it, std::size_t s) { return it.kind == ItemKind::Closed ? it.starts[s] : it.ends[s]; }

struct Seq {
  const std::vector<OrderItem>& items;
  std::vector<std::size_t> order, start;
  PointMm home;
  PointMm S(std::size_t pos) const { return start_of(items[order[pos]], start[pos]); }
  PointMm E(std::size_t pos) const { return pos == SIZE_MAX ? home : end_of(items[order[pos]], start[pos]); }
  PointMm Eprev(std::size_t pos) const { return pos == 0 ? home : E(pos - 1); }
};

bool precedence_ok(const std::vector<OrderItem>& items, const std::vector<std::size_t>& order) {
  std::vector<std::size_t> pos(items.size());
  for (std::size_t k = 0; k < order.size(); ++k) pos[order[k]] = k;
  for (std::size_t k = 0; k < order.size(); ++k)
    for (std::size_t a : items[order[k]].after)
      if (a < items.size() && pos[a] > k) return false;
  return true;
}

/// Best start per item for a fixed order (exact: dynamic programme over start points).
void choose_starts(Seq& s) {
  const std::size_t n = s.order.size();
  if (n == 0) return;
  std::vector<std::vector<double>> cost(n);
  std::vector<std::vector<std::size_t>> from(n);
  for (std::size_t k = 0; k < n; ++k) {
    const OrderItem& it = s.items[s.order[k]];
    cost[k].assign(it.starts.size(), std::numeric_limits<double>::infinity());
    from[k].assign(it.starts.size(), 0);
    for (std::size_t j = 0; j < it.starts.size(); ++j) {
      if (k == 0) {
        cost[k][j] = dist(s.home, it.starts[j]);
        continue;
      }
      const OrderItem& pv = s.items[s.order[k - 1]];
      for (std::size_t i = 0; i < pv.starts.size(); ++i) {
        const double c = cost[k - 1][i] + dist(end_of(pv, i), it.starts[j]);
        if (c < cost[k][j]) cost[k][j] = c, from[k][j] = i;
      }
    }
  }
  std::size_t j = static_cast<std::size_t>(std::min_element(cost[n - 1].begin(), cost[n - 1].end()) - cost[n - 1].begin());
  for (std::size_t k = n; k-- > 0;) {
    s.start[k] = j;
    j = from[k][j];
  }
}

bool reversible(const OrderItem& it) { return it.kind != ItemKind::Fixed; }

/// Start index of an item traversed the other way round (Open: the other end).
std::size_t flipped(const OrderItem& it, std::size_t s) { return it.kind == ItemKind::Open ? 1 - s : s; }

bool two_opt(Seq& s) {
  const std::size_t n = s.order.size();
  bool any = false;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!reversible(s.items[s.order[i]])) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!reversible(s.items[s.order[j]])) break;  // so every item in [i, j] is reversible
      const PointMm a = s.Eprev(i), si = s.S(i), ej = s.E(j);
      const double before = dist(a, si) + (j + 1 < n ? dist(ej, s.S(j + 1)) : 0);
      // reversed: item j first, entered at its old end; item i last, leaving at its old start
      const double after = dist(a, ej) + (j + 1 < n ? dist(si, s.S(j + 1)) : 0);
      if (after + 1e-9 >= before) continue;
      std::vector<std::size_t> o = s.order;
      std::reverse(o.begin() + static_cast<long>(i), o.begin() + static_cast<long>(j) + 1);
      if (!precedence_ok(s.items, o)) continue;
      std::vector<std::size_t> st = s.start;
      std::reverse(st.begin() + static_cast<long>(i), st.begin() + static_cast<long>(j) + 1);
      for (std::size_t k = i; k <= j; ++k) st[k] = flipped(s.items[o[k]], st[k]);
      s.order = std::move(o);
      s.start = std::move(st);
      any = true;
    }
  }
  return any;
}

bool or_opt(Seq& s) {
  const std::size_t n = s.order.size();
  bool any = false;
  for (std::size_t len = 1; len <= 3; ++len) {
    for (std::size_t i = 0; i + len <= n; ++i) {
      const std::size_t last = i + len - 1;
      // taking [i, last] out joins its neighbours
      const PointMm before = s.Eprev(i);
      const double out_gain = dist(before, s.S(i)) + (last + 1 < n ? dist(s.E(last), s.S(last + 1)) : 0) -
                              (last + 1 < n ? dist(before, s.S(last + 1)) : 0);
      double best = 1e-9;
      std::size_t best_gap = SIZE_MAX;
      for (std::size_t g = 0; g <= n; ++g) {  // the gap before original position g
        if (g >= i && g <= last + 1) continue;
        const PointMm a = g == 0 ? s.home : s.E(g - 1);
        const double in_cost = dist(a, s.S(i)) + (g < n ? dist(s.E(last), s.S(g)) - dist(a, s.S(g)) : 0);
        if (out_gain - in_cost > best) best = out_gain - in_cost, best_gap = g;
      }
      if (best_gap == SIZE_MAX) continue;
      std::vector<std::size_t> o, st;
      for (std::size_t k = 0; k <= n; ++k) {
        if (k == best_gap)
          for (std::size_t m = i; m <= last; ++m) o.push_back(s.order[m]), st.push_back(s.start[m]);
        if (k < n && (k < i || k > last)) o.push_back(s.order[k]), st.push_back(s.start[k]);
      }
      if (!precedence_ok(s.items, o)) continue;
      s.order = std::move(o);
      s.start = std::move(st);
      any = true;
    }
  }
  return any;
}

}  // namespace

double travel_length(const std::vector<OrderItem>& items, const std::vector<std::size_t>& order, const std::vector<std::size_t>& start,
                     PointMm home) {
  double t = 0;
  PointMm at = home;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const OrderItem& it = items[order[k]];
    t += dist(at, start_of(it, start[k]));
    at = end_of(it, start[k]);
  }
  return t;
}

OrderResult order_items(const std::vector<OrderItem>& items, const OrderOptions& o) {
  OrderResult r;
  const std::size_t n = items.size();
  std::vector<char> done(n, 0);
  Seq s{items, {}, {}, o.home};
  PointMm at = o.home;
  double far = o.home.y;  // furthest y reached
  auto ready = [&](std::size_t i) {
    if (done[i] || items[i].starts.empty()) return false;
    for (std::size_t a : items[i].after)
      if (a < n && !done[a] && a != i) return false;
    return true;
  };
  std::size_t left = 0;
  for (const OrderItem& it : items) left += it.starts.empty() ? 0 : 1;
  while (left > 0) {
    std::size_t bi = SIZE_MAX, bs = 0;
    double bd = std::numeric_limits<double>::infinity();
    if (o.forward_only) {
      // Keep the sweep able to reach every part: after this one, the furthest y may not
      // pass the nearest remaining part's top by more than max_back_mm.
      for (std::size_t i = 0; i < n; ++i) {
        if (!ready(i)) continue;
        double next_top = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < n; ++k)
          if (k != i && !done[k] && !items[k].starts.empty()) next_top = std::min(next_top, items[k].max_y);
        if (std::max(far, items[i].max_y) > next_top + o.max_back_mm) continue;
        for (std::size_t j = 0; j < items[i].starts.size(); ++j) {
          if (items[i].starts[j].y < far - o.max_back_mm) continue;
          const double d = dist(at, items[i].starts[j]);
          if (d < bd) bd = d, bi = i, bs = j;
        }
      }
      if (bi == SIZE_MAX) {  // cannot happen with the rule above unless precedence blocks: take the lowest top
        for (std::size_t i = 0; i < n; ++i)
          if (ready(i) && (bi == SIZE_MAX || items[i].max_y < items[bi].max_y)) bi = i;
        if (bi == SIZE_MAX) break;  // a precedence cycle: the rest is appended below
        for (std::size_t j = 0; j < items[bi].starts.size(); ++j)
          if (items[bi].starts[j].y > items[bi].starts[bs].y) bs = j;
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        if (!ready(i)) continue;
        for (std::size_t j = 0; j < items[i].starts.size(); ++j) {
          const double d = dist(at, items[i].starts[j]);
          if (d < bd) bd = d, bi = i, bs = j;
        }
      }
      if (bi == SIZE_MAX) break;  // a precedence cycle
    }
    done[bi] = 1;
    --left;
    s.order.push_back(bi);
    s.start.push_back(bs);
    far = std::max({far, items[bi].max_y, items[bi].starts[bs].y});
    at = end_of(items[bi], bs);
  }
  for (std::size_t i = 0; i < n; ++i)  // anything a cycle blocked
    if (!done[i] && !items[i].starts.empty()) s.order.push_back(i), s.start.push_back(0);
  if (o.optimise && !o.forward_only && precedence_ok(items, s.order)) {
    for (int round = 0; round < o.rounds; ++round) {
      choose_starts(s);
      bool changed = false;
      for (int k = 0; k < 20; ++k) {
        const bool a = two_opt(s);
        const bool b = or_opt(s);
        if (!a && !b) break;
        changed = true;
      }
      if (!changed) break;
    }
    choose_starts(s);
  }
  r.order = s.order;
  r.start = s.start;
  r.travel_mm = travel_length(items, r.order, r.start, o.home);
  far = o.home.y;
  for (std::size_t k = 0; k < r.order.size(); ++k) {
    const OrderItem& it = items[r.order[k]];
    r.max_back_mm = std::max(r.max_back_mm, far - start_of(it, r.start[k]).y);
    far = std::max({far, it.max_y, start_of(it, r.start[k]).y});
  }
  return r;
}

}  // namespace coverit::devices
