// Wedge resolution after weaving (paper Section 5): every wedge the weave left is driven or
// collapsed to the surface, degree-2 2-cells are removed, and the surface changes are listed.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "stc/check/check.h"
#include "stc/geom/surface_place.h"
#include "stc/wedge/wedge.h"

namespace stc {

const char* resolve_strategy_name(ResolveStrategy s) {
  switch (s) {
    case ResolveStrategy::drive_then_collapse: return "drive_then_collapse";
    case ResolveStrategy::collapse_only: return "collapse_only";
    case ResolveStrategy::drive_only: return "drive_only";
  }
  return "unknown";
}

namespace {

// Counts what the steps did, then calls the host's own observer.
struct Counter {
  const WedgeOptions* host = nullptr;
  ResolutionReport* rep = nullptr;
  static void on_step(void* u, const Stc& s, const WedgeStep& st) {
    Counter* c = static_cast<Counter*>(u);
    ResolutionReport& r = *c->rep;
    if (st.op == WedgeOp::collapse_wedge || st.op == WedgeOp::drive ||
        st.op == WedgeOp::open_face)
      ++r.steps;
    if (st.degree2 > r.degree2_max) r.degree2_max = st.degree2;
    const int k = static_cast<int>(st.loop_case);
    if (k >= 1 && k <= 3) ++r.cases[k];
    if (st.op == WedgeOp::collapse_wedge && st.resolved && st.loop_case != LoopCase::none)
      ++r.quads_collapsed;
    if (st.op == WedgeOp::open_face) ++r.quads_opened;
    if (c->host && c->host->on_step) c->host->on_step(c->host->user, s, st);
  }
};

// A quad as its sorted nodes: equal quads compare equal whatever their rotation.
struct QuadKey {
  uint32_t n[4];
  bool operator<(const QuadKey& o) const { return memcmp(n, o.n, sizeof n) < 0; }
  bool operator==(const QuadKey& o) const { return memcmp(n, o.n, sizeof n) == 0; }
};

QuadKey key_of(const Quad4& q) {
  QuadKey k;
  for (int i = 0; i < 4; ++i) k.n[i] = q.n[i].idx();
  std::sort(k.n, k.n + 4);
  return k;
}

struct KeyedQuad {
  QuadKey key;
  Quad4 quad;
  bool operator<(const KeyedQuad& o) const { return key < o.key; }
};

Status sorted_quads(const Stc& s, Vec<KeyedQuad>& out, Diag& d) {
  out.clear();
  for (QuadId q : s.quad_nodes.ids())
    if (!out.push_back(KeyedQuad{key_of(s.quad_nodes[q]), s.quad_nodes[q]}))
      return d.fail(Status::out_of_memory, "out of memory listing surface quads");
  std::sort(out.begin(), out.end());
  return Status::ok;
}

// Names up to four wedges (hex, apex) into buf.
void name_wedges(const Vec<Wedge>& ws, char* buf, size_t cap) {
  size_t n = 0;
  buf[0] = 0;
  for (size_t i = 0; i < ws.size() && i < 4; ++i) {
    const int w = snprintf(buf + n, cap - n, "%s hex %u (apex node %u)", i ? "," : "",
                           ws[i].hex.idx() + 1, ws[i].apex.idx() + 1);
    if (w < 0 || size_t(w) >= cap - n) return;
    n += size_t(w);
  }
  if (ws.size() > 4) snprintf(buf + n, cap - n, " and %zu more", ws.size() - 4);
}

// Resolves one wedge by the strategy. On failure the steps of this wedge are undone.
Status resolve_one(Stc& s, const Wedge& w, const ResolveOptions& o, const WedgeOptions& wo,
                   ResolutionReport& r, Diag& d) {
  StcSnapshot before(s.alloc());
  STC_TRY(before.save(s, d));
  ResolveReport rr;
  if (o.strategy != ResolveStrategy::collapse_only) {
    // The policy's direction first, then the other two (Figure 13: a wedge stuck one way may
    // get through another), then, when allowed, the same with degree-2 2-cells accepted (they
    // are removed afterwards).
    Status st = Status::ok;
    const DriveDirection dirs[3] = {o.policy.direction,
                                    o.policy.direction == DriveDirection::left
                                        ? DriveDirection::straight : DriveDirection::left,
                                    o.policy.direction == DriveDirection::right
                                        ? DriveDirection::straight : DriveDirection::right};
    const int passes = o.policy.allow_doublets || !o.retry_with_doublets ? 1 : 2;
    for (int pass = 0; pass < passes; ++pass)
      for (int k = 0; k < 3; ++k) {
        DrivePolicy p = o.policy;
        p.direction = dirs[k];
        if (pass == 1) p.allow_doublets = true;
        d.clear();
        st = drive_to_surface(s, w, p, 0, wo, rr, d);
        if (st == Status::ok) {
          ++r.driven;
          r.hexes_delta += rr.hexes_delta;
          return Status::ok;
        }
        // The steps already taken stay after a failed drive: undo them.
        Diag scratch;
        if (before.restore(s, scratch) != Status::ok)
          return d.fail(Status::out_of_memory, "%s", scratch.message());
        if (st == Status::out_of_memory) return st;
      }
    if (o.strategy == ResolveStrategy::drive_only) {
      r.failed = w;
      return st;
    }
    ++r.drives_undone;
    d.clear();
  }
  const uint32_t hexes0 = count_live_hexes(s);
  const uint32_t wedges0 = count_wedge_hexes(s);
  const Status st = collapse_to_surface(s, w, wo, rr, d);
  if (st != Status::ok) {
    r.failed = w;
    Diag scratch;
    if (before.restore(s, scratch) != Status::ok) return d.fail(Status::out_of_memory, "%s", scratch.message());
    return st;
  }
  // Two wedges that met inside both go at once.
  if (count_wedge_hexes(s) + 1 < wedges0) ++r.met;
  ++r.collapsed;
  r.hexes_delta += int32_t(count_live_hexes(s)) - int32_t(hexes0);
  return Status::ok;
}

}  // namespace

Status resolve_wedges(Stc& s, const ResolveOptions& o, ResolutionReport& r, Diag& d) {
  r.wedges = r.collapsed = r.driven = r.met = r.drives_undone = r.steps = 0;
  memset(r.cases, 0, sizeof r.cases);
  r.degree2_max = r.degree2_found = r.degree2_removed = r.pillows = 0;
  r.quads_removed = r.quads_added = r.quads_collapsed = r.quads_opened = 0;
  r.hexes_delta = 0;
  r.surface_nodes_restored = r.surface_nodes_placed = 0;
  r.changes.clear();
  r.failed = Wedge{};
  if (!s.dual_valid) STC_TRY(build_wedge_dual(s, d));
  StcSnapshot original(s.alloc());
  STC_TRY(original.save(s, d));
  Vec<KeyedQuad> input(s.alloc()), output(s.alloc());
  STC_TRY(sorted_quads(s, input, d));
  // The input surface, for placing the nodes of a changed boundary on it: the snapshot's.
  const uint32_t input_nodes = static_cast<uint32_t>(s.node_xyz.size());
  Counter counter;
  counter.host = &o.wedge;
  counter.rep = &r;
  WedgeOptions wo = o.wedge;
  wo.on_step = &Counter::on_step;
  wo.user = &counter;

  Vec<Wedge> ws(s.alloc());
  STC_TRY(find_wedges(s, ws, d));
  r.wedges = static_cast<uint32_t>(ws.size());
  const auto fail_restored = [&](Status st) {
    Diag scratch;
    if (original.restore(s, scratch) != Status::ok)
      return d.fail(Status::out_of_memory, "%s", scratch.message());
    return st;
  };
  // Each resolution removes at least the wedge it starts from; the bound is only a guard.
  for (uint32_t guard = 0; !ws.empty(); ++guard) {
    if (guard > 4 * r.wedges + 4)
      return fail_restored(d.fail(Status::wedge_stuck,
                                  "wedge resolution did not finish: %zu wedges left after %u "
                                  "resolutions", ws.size(), guard));
    // The first wedge (in hex order) that resolves; a wedge that cannot go first may go once
    // another has gone. When none does, the first one's failure is reported.
    Status first_failure = Status::ok;
    Diag first_diag;
    Wedge first_wedge;
    bool done = false;
    for (size_t k = 0; k < ws.size() && !done; ++k) {
      const Wedge w = ws[k];
      const Status st = resolve_one(s, w, o, wo, r, d);
      if (st == Status::ok) {
        done = true;
        break;
      }
      if (st == Status::out_of_memory) return fail_restored(st);
      if (first_failure == Status::ok) {
        first_failure = st;
        first_wedge = w;
        first_diag.fail(st, "%s", d.message());
      }
      d.clear();
    }
    if (!done) {
      d.fail(first_failure, "%s", first_diag.message());
      d.prefix("resolving the wedge at hex %u (apex node %u, %s; none of the %zu wedges left "
               "resolves): ",
               first_wedge.hex.idx() + 1, first_wedge.apex.idx() + 1,
               resolve_strategy_name(o.strategy), ws.size());
      r.failed = first_wedge;
      return fail_restored(first_failure);
    }
    STC_TRY(find_wedges(s, ws, d));
  }

  if (o.remove_degree2) {
    // Face digons without a degree-2 2-cell are left by a crossed pair (two wedges meeting out
    // of line): its shared face shrinks to one edge, and two faces around it share two edges.
    Degree2Count before;
    STC_TRY(count_degree2(s, before, d, true));
    r.degree2_found = before.two_cells;
    if (before.two_cells || before.face_digons > before.surface_digons) {
      uint32_t found = 0;
      const Status st = remove_degree2(s, wo, &found, &r.pillows, d);
      if (st != Status::ok) return fail_restored(st);
    }
    Degree2Count after;
    STC_TRY(count_degree2(s, after, d));
    r.degree2_removed = r.degree2_found - after.two_cells;
  }
  // The surface against the input (before compaction renumbers nodes; merged nodes keep an
  // input id): merge of two sorted lists.
  STC_TRY(sorted_quads(s, output, d));
  size_t i = 0, j = 0;
  while (i < input.size() || j < output.size()) {
    if (j == output.size() || (i < input.size() && input[i].key < output[j].key)) {
      if (!r.changes.push_back(SurfaceChange{input[i].quad, false}))
        return d.fail(Status::out_of_memory, "out of memory");
      ++r.quads_removed;
      ++i;
    } else if (i == input.size() || output[j].key < input[i].key) {
      if (!r.changes.push_back(SurfaceChange{output[j].quad, true}))
        return d.fail(Status::out_of_memory, "out of memory");
      ++r.quads_added;
      ++j;
    } else {
      ++i;
      ++j;
    }
  }
  // Node ids below input_nodes are still the nodes they were (the operations append nodes and
  // merge into kept ids; only compaction renumbers), so the changed boundary can be put on the
  // input surface now: kept input nodes exactly where they were, the others projected.
  if (!r.changes.empty() && o.place_surface_nodes) {
    geom::SurfacePlaceReport pr;
    Vec<Hex8> live(s.alloc());
    for (HexId h : s.hex_nodes.ids())
      if ((s.hex_flags[h] & kHexAlive) && !live.push_back(s.hex_nodes[h]))
        return fail_restored(d.fail(Status::out_of_memory, "out of memory listing hexes"));
    const Status st = geom::place_on_input_surface(s.node_xyz, s.quad_nodes, &live, input_nodes,
                                                   original.node_xyz(), original.quad_nodes(),
                                                   geom::SurfacePlaceOptions(), pr, d);
    if (st != Status::ok) return fail_restored(st);
    r.surface_nodes_restored = pr.restored;
    r.surface_nodes_placed = pr.placed;
  }
  {
    const Status st = compact_stc(s, d);
    if (st != Status::ok) return fail_restored(st);
  }
  {
    const Status st = check_stc(s, o.remove_degree2 ? uint32_t(kCheckStrict) : 0u, d);
    if (st != Status::ok) {
      d.prefix("after wedge resolution: ");
      return fail_restored(st);
    }
  }

  if (o.preserve_surface && !r.changes.empty()) {
    Vec<Wedge> orig(s.alloc());
    const Status st = original.restore(s, d);
    if (st != Status::ok) return st;
    STC_TRY(find_wedges(s, orig, d));
    char names[400];
    name_wedges(orig, names, sizeof names);
    const uint32_t removed = r.quads_removed, added = r.quads_added;
    return d.fail(Status::unsupported,
                  "the surface must be preserved, but resolving the %zu wedges changes it (%u "
                  "input quads removed, %u added; no surface-preserving resolution was found):%s",
                  orig.size(), removed, added, names);
  }
  return Status::ok;
}

}  // namespace stc
