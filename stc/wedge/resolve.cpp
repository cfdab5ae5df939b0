// Wedge resolution after weaving (paper Section 5): every wedge the weave left is driven or
// collapsed to the surface, one at a time or, for knots, by a bounded search over single steps;
// degree-2 2-cells are removed, and the surface changes are listed.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "stc/check/check.h"
#include "stc/geom/surface_place.h"
#include "stc/wedge/cavity.h"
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
        // A drive step the validator refused was undone by the step itself; the steps before
        // it stay after a failed drive: undo them.
        if (st == Status::invalid_stc) ++r.invalid_steps_undone;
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
    if (st == Status::invalid_stc) ++r.invalid_steps_undone;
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

// What resolve_wedges needs after the wedges are gone, and to undo everything.
struct Context {
  const ResolveOptions* o = nullptr;
  const WedgeOptions* wo = nullptr;
  const StcSnapshot* original = nullptr;
  const Vec<KeyedQuad>* input = nullptr;
  uint32_t input_nodes = 0;
};

// The end of a resolution once no wedge is left: degree-2 2-cells and face digons removed, the
// surface compared with the input, a changed boundary put on the input surface, compaction and
// the strict check. On failure s is left as it is (the caller restores it).
Status finish_resolution(Stc& s, const Context& cx, ResolutionReport& r, Diag& d) {
  const ResolveOptions& o = *cx.o;
  r.degree2_found = r.degree2_removed = r.pillows = 0;
  r.quads_removed = r.quads_added = 0;
  r.surface_nodes_restored = r.surface_nodes_placed = 0;
  r.changes.clear();
  if (o.remove_degree2) {
    // Face digons without a degree-2 2-cell are left by a crossed pair (two wedges meeting out
    // of line): its shared face shrinks to one edge, and two faces around it share two edges.
    Degree2Count before;
    STC_TRY(count_degree2(s, before, d, true));
    r.degree2_found = before.two_cells;
    if (before.two_cells || before.face_digons > before.surface_digons) {
      uint32_t found = 0;
      const Status st = remove_degree2(s, *cx.wo, &found, &r.pillows, d);
      if (st == Status::invalid_stc) ++r.invalid_steps_undone;  // a pillow refused, undone
      if (st != Status::ok) return st;
    }
    Degree2Count after;
    STC_TRY(count_degree2(s, after, d));
    r.degree2_removed = r.degree2_found - after.two_cells;
  }
  // The surface against the input (before compaction renumbers nodes; merged nodes keep an
  // input id): merge of two sorted lists.
  Vec<KeyedQuad> output(s.alloc());
  STC_TRY(sorted_quads(s, output, d));
  const Vec<KeyedQuad>& input = *cx.input;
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
  // A surface-preserving resolution is only one that leaves every input quad.
  if (o.preserve_surface && !r.changes.empty())
    return d.fail(Status::unsupported, "resolving the wedges this way changes the surface (%u "
                  "input quads removed, %u added)", r.quads_removed, r.quads_added);
  // Node ids below input_nodes are still the nodes they were (the operations append nodes and
  // merge into kept ids; only compaction renumbers), so the changed boundary can be put on the
  // input surface now: kept input nodes exactly where they were, the others projected.
  if (!r.changes.empty() && o.place_surface_nodes) {
    geom::SurfacePlaceReport pr;
    Vec<Hex8> live(s.alloc());
    for (HexId h : s.hex_nodes.ids())
      if ((s.hex_flags[h] & kHexAlive) && !live.push_back(s.hex_nodes[h]))
        return d.fail(Status::out_of_memory, "out of memory listing hexes");
    STC_TRY(geom::place_on_input_surface(s.node_xyz, s.quad_nodes, &live, cx.input_nodes,
                                         cx.original->node_xyz(), cx.original->quad_nodes(),
                                         geom::SurfacePlaceOptions(), pr, d));
    r.surface_nodes_restored = pr.restored;
    r.surface_nodes_placed = pr.placed;
  }
  STC_TRY(compact_stc(s, d));
  const Status st = check_stc(s, o.remove_degree2 ? uint32_t(kCheckStrict) : 0u, d);
  if (st != Status::ok) {
    if (st == Status::invalid_stc) ++r.invalid_finishes;
    d.prefix("after wedge resolution: ");
  }
  return st;
}

// The one-at-a-time pass: the first wedge (in hex order) that resolves by resolve_one goes, then
// the next. On failure s may hold the wedges that went; r.failed names the one reported.
Status resolve_in_turn(Stc& s, const ResolveOptions& o, const WedgeOptions& wo,
                       ResolutionReport& r, Diag& d) {
  Vec<Wedge> ws(s.alloc());
  STC_TRY(find_wedges(s, ws, d));
  // Each resolution removes at least the wedge it starts from; the bound is only a guard.
  for (uint32_t guard = 0; !ws.empty(); ++guard) {
    if (guard > 4 * r.wedges + 4)
      return d.fail(Status::wedge_stuck,
                    "wedge resolution did not finish: %zu wedges left after %u resolutions",
                    ws.size(), guard);
    // A wedge that cannot go first may go once another has gone. When none does, the first
    // one's failure is reported.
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
      if (st == Status::out_of_memory) return st;
      if (first_failure == Status::ok) {
        first_failure = st;
        first_wedge = w;
        first_diag.fail(st, "%s", d.message());
      }
      d.clear();
    }
    if (!done) {
      // A refused move (invalid_argument: the collapse would glue a hex to itself or pinch the
      // surface) is a way that is closed, not a bad argument: with no way left for any wedge,
      // the resolution is stuck.
      // A step the validator refused (invalid_stc, undone) is a refused move as well.
      if (first_failure == Status::invalid_argument || first_failure == Status::invalid_stc)
        first_failure = Status::wedge_stuck;
      d.fail(first_failure, "%s", first_diag.message());
      d.prefix("resolving the wedge at hex %u (apex node %u, %s; none of the %zu wedges left "
               "resolves): ",
               first_wedge.hex.idx() + 1, first_wedge.apex.idx() + 1,
               resolve_strategy_name(o.strategy), ws.size());
      r.failed = first_wedge;
      if (!r.left.copy_from(ws)) return d.fail(Status::out_of_memory, "out of memory listing the wedges left");
      return first_failure;
    }
    STC_TRY(find_wedges(s, ws, d));
  }
  return Status::ok;
}

// ---- The knot search -------------------------------------------------------------------------
//
// Wedges glued to each other (a knot: one wedge's base face a side face of another, two wedges
// whose collapse would glue a hex to itself or pinch the surface) are often resolvable only by
// interleaving single steps of different wedges: a drive of one moves its side faces off the
// other's base chord, after which that one collapses. The search tries, depth first with an
// iteratively deepened bound on the steps, every wedge and every operation for it (collapse one
// hex, the same to the surface even when it leaves a node of surface valence two, open the
// blade on the surface, drive straight, left, right or by another candidate),
// each step validated and undone when the path below it fails; a state with no wedge left is a
// success only if finish_resolution accepts it. Bounded by a count of steps tried.

enum class MoveKind : uint8_t {
  open = 0, collapse = 1, drive = 2, pillow_hex = 3, pillow_surface = 4, collapse_pair = 5,
  collapse_knot = 6
};

struct Move {
  MoveKind kind = MoveKind::collapse;
  uint8_t rank = 0;  // tried in rank order, then in order of listing
  Wedge w;
  DriveCandidate c;
  HexId pillow;  // pillow_hex: the hex a collapse of w would glue to itself
  Wedge w2;      // collapse_pair: the other wedge
  bool doublets = false;  // collapse: a node of surface valence two may be left (see moves)
  uint8_t knot_n = 0;  // collapse_knot: the knot's wedges
  Wedge knot[8];
};

constexpr uint32_t kMaxMoves = 64;
constexpr uint32_t kDrivesPerWedge = 4;
constexpr uint32_t kMaxPillows = 2;
// Restores of the input surface tried at the knot search's leaves (preserve_surface).
constexpr uint32_t kMaxKnotRestores = 2;

// On the heap: a level holds up to kMaxMoves moves of a few hundred bytes each.
struct MoveList {
  explicit MoveList(Alloc& a) : v(a) {}
  Vec<Move> v;
  bool out_of_memory = false;
  void add(const Move& x) {
    if (v.size() < kMaxMoves && !v.push_back(x)) out_of_memory = true;
  }
  uint32_t size() const { return static_cast<uint32_t>(v.size()); }
  Move& operator[](uint32_t i) { return v[i]; }
};

// An order-free hash of the state (live hexes by their sorted corners and wedge flag): states
// reached by the same steps in another order (collapses keep node ids) are expanded once per
// bound.
uint64_t state_hash(const Stc& s) {
  uint64_t key = 0;
  for (HexId h : s.hex_nodes.ids()) {
    if (!(s.hex_flags[h] & kHexAlive)) continue;
    uint32_t c[8];
    for (int k = 0; k < 8; ++k) c[k] = s.hex_nodes[h].n[k].idx();
    std::sort(c, c + 8);
    uint64_t x = (s.hex_flags[h] & kHexWedge) ? 0x51ed27a3c9f1b4e5ull : 0x9e3779b97f4a7c15ull;
    for (uint32_t v : c) x = (x ^ v) * 0x100000001b3ull;
    key += x ^ (x >> 29);
  }
  return key ^ (uint64_t(s.quad_nodes.size()) << 48);
}

// Whether wedge v lies across a side or the base of wedge w.
bool touches(const Stc& s, const Wedge& w, const Wedge& v) {
  if (w.hex == v.hex) return false;
  for (int k = 0; k < 5; ++k) {
    const Link l = s.link[half_face(w.hex, k < 4 ? w.sides[k] : w.base_face)];
    if (l.is_half_face() && hex_of(l.half_face()) == v.hex) return true;
  }
  return false;
}

class KnotSearch {
 public:
  KnotSearch(Stc& s, const Context& cx, ResolutionReport& r, uint32_t trials)
      : s_(s), cx_(cx), r_(r), trials_left_(trials), seen_(s.alloc()) {}

  // Whether a path resolved every wedge but changed a surface that must be preserved, and the
  // first such path's counts of input quads removed and boundary quads added.
  bool surface_refused() const { return refused_; }
  uint32_t refused_removed() const { return refused_removed_; }
  uint32_t refused_added() const { return refused_added_; }

  // Searches with step bounds 1, 2, ... up to max_depth while trials are left. *found: the
  // wedges are gone and finish_resolution succeeded (s is the finished mesh).
  Status run(uint32_t max_depth, bool* found, Diag& d) {
    *found = false;
    for (uint32_t limit = 1; limit <= max_depth && trials_left_ > 0 && !*found; ++limit) {
      seen_.clear();
      STC_TRY(expand(0, limit, found, d));
    }
    return Status::ok;
  }
  uint32_t trials_used(uint32_t budget) const { return budget - trials_left_; }

 private:
  Status moves(MoveList& ml, Diag& d) {
    ml.v.clear();
    Vec<Wedge> ws(s_.alloc());
    STC_TRY(find_wedges(s_, ws, d));
    const ResolveOptions& o = *cx_.o;
    const bool doublets = o.policy.allow_doublets || o.retry_with_doublets;
    // Two wedges glued across a side pair go together (collapse_wedge_pair; it refuses others).
    if (o.strategy != ResolveStrategy::drive_only)
      for (size_t i = 0; i < ws.size(); ++i)
        for (size_t j = i + 1; j < ws.size(); ++j) {
          const Link l = s_.link[half_face(ws[i].hex, ws[i].sides[0])];
          const Link l2 = s_.link[half_face(ws[i].hex, ws[i].sides[2])];
          const bool touch = (l.is_half_face() && hex_of(l.half_face()) == ws[j].hex) ||
                             (l2.is_half_face() && hex_of(l2.half_face()) == ws[j].hex);
          if (!touch) continue;
          Move m;
          m.kind = MoveKind::collapse_pair;
          m.rank = 1;
          m.w = ws[i];
          m.w2 = ws[j];
          ml.add(m);
        }
    // Knots: wedges glued to each other across side or base faces (connected components of at
    // least two), each collapsed at once (collapse_wedge_knot; it refuses what it cannot do).
    Vec<uint8_t> knot_label_(s_.alloc());
    if (o.strategy != ResolveStrategy::drive_only && ws.size() <= 64) {
      if (!knot_label_.assign(ws.size(), uint8_t(0xff)))
        return d.fail(Status::out_of_memory, "out of memory");
      uint8_t labels = 0;
      for (size_t i = 0; i < ws.size(); ++i) {
        if (knot_label_[i] != 0xff) continue;
        knot_label_[i] = labels;
        size_t members = 1;
        for (bool grew = true; grew;) {
          grew = false;
          for (size_t a = 0; a < ws.size(); ++a) {
            if (knot_label_[a] != labels) continue;
            for (size_t b = 0; b < ws.size(); ++b) {
              if (knot_label_[b] != 0xff || !(touches(s_, ws[a], ws[b]) || touches(s_, ws[b], ws[a]))) continue;
              knot_label_[b] = labels;
              ++members;
              grew = true;
            }
          }
        }
        if (members >= 2 && members <= 8) {
          Move m;
          m.kind = MoveKind::collapse_knot;
          m.rank = 1;
          m.w = ws[i];
          for (size_t a = 0; a < ws.size(); ++a)
            if (knot_label_[a] == labels) m.knot[m.knot_n++] = ws[a];
          ml.add(m);
        }
        ++labels;
      }
    }
    for (const Wedge& w : ws) {
      if (o.strategy != ResolveStrategy::drive_only) {
        // A collapse that reaches the surface or meets another wedge ends a wedge: first.
        const Link ly = s_.link[half_face(w.hex, w.base_face)];
        const bool ends = ly.is_quad() ||
                          (ly.is_half_face() && (s_.hex_flags[hex_of(ly.half_face())] & kHexWedge));
        Move m;
        m.kind = MoveKind::collapse;
        m.rank = ends ? 0 : 1;
        m.w = w;
        ml.add(m);
        // A collapse to the surface that leaves a node of surface valence two, last: the
        // collapse of another wedge may take a quad from the node's other side as well (two
        // wedges glued side to side under the surface, each collapse refused alone). A doublet
        // still there at the end fails finish_resolution's strict check (a digon of two
        // surface quads), hence only with that check.
        if (ly.is_quad() && o.remove_degree2) {
          m.rank = 3;
          m.doublets = true;
          ml.add(m);
        }
      }
      if (o.strategy == ResolveStrategy::collapse_only) continue;
      DriveCandidates c;
      Diag scratch;
      if (drive_candidates(s_, w, c, scratch) != Status::ok) continue;
      if (c.can_open && (!c.open_doublet || doublets)) {
        Move m;
        m.kind = MoveKind::open;
        m.rank = c.open_doublet ? 3 : 0;
        m.w = w;
        ml.add(m);
      }
      // The policy's direction, the other two, then the other candidates; doublets last.
      int32_t order[kMaxDriveCandidates + 3];
      uint32_t no = 0;
      const int32_t named[3] = {
          o.policy.direction == DriveDirection::left    ? c.left
          : o.policy.direction == DriveDirection::right ? c.right : c.straight,
          c.left, c.right};
      order[no++] = named[0];
      order[no++] = c.straight;
      order[no++] = named[1];
      order[no++] = named[2];
      for (uint32_t k = 0; k < c.count; ++k) order[no++] = int32_t(k);
      uint32_t used = 0;
      bool taken[kMaxDriveCandidates] = {};
      for (int pass = 0; pass < 2; ++pass)
        for (uint32_t i = 0; i < no && used < kDrivesPerWedge; ++i) {
          const int32_t k = order[i];
          if (k < 0 || taken[k] || c.c[k].doublet != (pass == 1)) continue;
          if (pass == 1 && !doublets) continue;
          taken[k] = true;
          ++used;
          Move m;
          m.kind = MoveKind::drive;
          m.rank = pass == 1 ? 3 : 2;
          m.w = w;
          m.c = c.c[k];
          ml.add(m);
        }
    }
    // Pillows, last and at most kMaxPillows on a path: the hex a collapse would glue to itself
    // (its two faces then lie on two pillow hexes), and a layer under the whole surface (no
    // collapse then pinches the surface: no node of the old hexes is on it).
    if (pillows_ < kMaxPillows && o.strategy != ResolveStrategy::drive_only) {
      for (const Wedge& w : ws)
        for (int pair = 0; pair < 2; ++pair) {
          const Link l1 = s_.link[half_face(w.hex, w.sides[2 * pair])];
          const Link l2 = s_.link[half_face(w.hex, w.sides[2 * pair + 1])];
          if (!l1.is_half_face() || !l2.is_half_face()) continue;
          const HexId h = hex_of(l1.half_face());
          if (h != hex_of(l2.half_face()) || h == w.hex) continue;
          bool dup = false;
          for (uint32_t i = 0; i < ml.size(); ++i) dup |= ml[i].kind == MoveKind::pillow_hex && ml[i].pillow == h;
          if (dup) continue;
          Move m;
          m.kind = MoveKind::pillow_hex;
          m.rank = 4;
          m.w = w;
          m.pillow = h;
          ml.add(m);
        }
      Move m;
      m.kind = MoveKind::pillow_surface;
      m.rank = 5;
      ml.add(m);
    }
    // Stable by rank.
    if (ml.out_of_memory) return d.fail(Status::out_of_memory, "out of memory listing moves");
    for (uint32_t i = 1; i < ml.size(); ++i)  // insertion sort: stable, allocates nothing
      for (uint32_t j = i; j > 0 && ml[j].rank < ml[j - 1].rank; --j) {
        const Move t = ml[j];
        ml[j] = ml[j - 1];
        ml[j - 1] = t;
      }
    return Status::ok;
  }

  Status apply(const Move& m, uint32_t depth, WedgeStep& step, Diag& d) {
    step = WedgeStep{};
    step.index = depth;
    switch (m.kind) {
      case MoveKind::open: return open_face(s_, m.w, *cx_.wo, step, d);
      case MoveKind::collapse: {
        if (!m.doublets) return collapse_wedge(s_, m.w, *cx_.wo, step, d);
        WedgeOptions o = *cx_.wo;
        o.allow_surface_doublets = true;
        return collapse_wedge(s_, m.w, o, step, d);
      }
      case MoveKind::drive: return drive_wedge(s_, m.w, m.c, *cx_.wo, step, d);
      case MoveKind::pillow_hex: return pillow_hex(s_, m.pillow, *cx_.wo, step, d);
      case MoveKind::collapse_pair: return collapse_wedge_pair(s_, m.w, m.w2, *cx_.wo, step, d);
      case MoveKind::collapse_knot: return collapse_wedge_knot(s_, m.knot, m.knot_n, *cx_.wo, step, d);
      case MoveKind::pillow_surface: {
        Vec<HexId> all(s_.alloc());
        for (HexId h : s_.hex_nodes.ids())
          if ((s_.hex_flags[h] & kHexAlive) && !all.push_back(h))
            return d.fail(Status::out_of_memory, "out of memory listing hexes");
        return pillow_hexes(s_, all.data(), all.size(), *cx_.wo, step, d);
      }
    }
    return Status::invalid_argument;
  }

  // Whether this state (hash) was expanded with at least `left` steps to go in this bound, in
  // *was. A state that cannot be recorded is out_of_memory: expanding it again later would
  // spend trials the search without a memory limit spends elsewhere.
  Status seen(uint64_t h, uint32_t left, bool* was, Diag& d) {
    *was = false;
    for (size_t i = 0; i < seen_.size(); i += 2)
      if (seen_[i] == h) {
        if (seen_[i + 1] >= left) *was = true;
        else seen_[i + 1] = left;
        return Status::ok;
      }
    if (!seen_.push_back(h)) return d.fail(Status::out_of_memory, "out of memory in the knot search");
    if (!seen_.push_back(left)) {
      seen_.pop_back();
      return d.fail(Status::out_of_memory, "out of memory in the knot search");
    }
    return Status::ok;
  }

  Status expand(uint32_t depth, uint32_t limit, bool* found, Diag& d) {
    if (count_wedge_hexes(s_) == 0) {
      StcSnapshot leaf(s_.alloc());
      STC_TRY(leaf.save(s_, d));
      Diag why;
      Status st = finish_resolution(s_, cx_, r_, why);
      // Surface-preserving mode: a path that resolves the wedges but changes the surface is
      // handed to restore_input_surface (as the one-at-a-time pass is), on the first few such
      // leaves only (a restore tries up to a thousand steps).
      if (st == Status::unsupported && cx_.o->preserve_surface && !r_.changes.empty()) {
        if (!refused_) {
          refused_ = true;
          refused_removed_ = r_.quads_removed;
          refused_added_ = r_.quads_added;
        }
        if (restores_left_ > 0) {
          --restores_left_;
          STC_TRY(leaf.restore(s_, d));
          RestoreOptions ro;
          RestoreReport rr;
          Diag rwhy;
          const Status rs = restore_input_surface(s_, cx_.original->quad_nodes(), cx_.input_nodes,
                                                  cx_.original->node_xyz(), *cx_.wo, ro, rr, rwhy);
          r_.invalid_steps_undone += rr.invalid_steps_undone;
          r_.invalid_finishes += rr.invalid_finishes;
          if (rs == Status::out_of_memory) return d.fail(rs, "%s", rwhy.message());
          if (rs == Status::ok) {
            why.clear();
            st = finish_resolution(s_, cx_, r_, why);
          }
        }
      }
      // Degree-2 2-cells with no column segment to pillow (a surface face across every one):
      // a layer under the whole surface makes those faces interior, then the removal again.
      if (st == Status::unsupported && cx_.o->remove_degree2 && pillows_ < kMaxPillows &&
          trials_left_ > 0) {
        STC_TRY(leaf.restore(s_, d));
        --trials_left_;
        WedgeStep step;
        Diag scratch;
        Move m;
        m.kind = MoveKind::pillow_surface;
        st = apply(m, 0, step, scratch);
        if (st == Status::invalid_stc) ++r_.invalid_steps_undone;
        if (st == Status::ok) {
          ++r_.pillows_before;
          why.clear();
          st = finish_resolution(s_, cx_, r_, why);
          if (st != Status::ok && st != Status::out_of_memory) --r_.pillows_before;
        }
      }
      if (st == Status::out_of_memory) return d.fail(st, "%s", why.message());
      *found = st == Status::ok;
      return Status::ok;
    }
    if (depth >= limit || trials_left_ == 0) return Status::ok;
    bool was_seen = false;
    STC_TRY(seen(state_hash(s_), limit - depth, &was_seen, d));
    if (was_seen) return Status::ok;
    MoveList ml(s_.alloc());
    {
      // A state whose wedges cannot be listed is a dead end, not the answer.
      Diag why;
      const Status st = moves(ml, why);
      if (st == Status::out_of_memory) return d.fail(st, "%s", why.message());
      if (st != Status::ok) return Status::ok;
    }
    if (ml.size() == 0) return Status::ok;
    StcSnapshot here(s_.alloc());
    STC_TRY(here.save(s_, d));
    const ResolutionCounts counts = r_;
    const uint32_t hexes = count_live_hexes(s_), wedges = count_wedge_hexes(s_);
    for (uint32_t i = 0; i < ml.size() && trials_left_ > 0; ++i) {
      const Move& m = ml[i];
      --trials_left_;
      WedgeStep step;
      Diag why;
      const Status st = apply(m, depth, step, why);
      if (st == Status::out_of_memory) return d.fail(st, "%s", why.message());
      if (st == Status::invalid_stc) ++r_.invalid_steps_undone;
      if (st != Status::ok) continue;  // refused or undone: nothing changed
      const bool pillow = m.kind == MoveKind::pillow_hex || m.kind == MoveKind::pillow_surface;
      if (pillow) {
        ++pillows_;
        ++r_.pillows_before;
      } else {
        // The wedges this step removed (a meet or a pair: two).
        const uint32_t after = count_wedge_hexes(s_);
        const uint32_t gone = wedges > after ? wedges - after : 0;
        if (m.kind == MoveKind::open) r_.driven += gone;
        else if (m.kind == MoveKind::collapse && gone == 2) {
          ++r_.collapsed;
          ++r_.met;
        } else r_.collapsed += gone;
      }
      r_.hexes_delta += int32_t(count_live_hexes(s_)) - int32_t(hexes);
      STC_TRY(expand(depth + 1, limit, found, d));
      if (*found) return Status::ok;
      if (pillow) --pillows_;
      static_cast<ResolutionCounts&>(r_) = counts;
      STC_TRY(here.restore(s_, d));
    }
    return Status::ok;
  }

  Stc& s_;
  const Context& cx_;
  ResolutionReport& r_;
  uint32_t trials_left_;
  uint32_t restores_left_ = kMaxKnotRestores;
  bool refused_ = false;
  uint32_t refused_removed_ = 0, refused_added_ = 0;
  uint32_t pillows_ = 0;  // on the current path
  Vec<uint64_t> seen_;  // (hash, steps left) pairs
};

}  // namespace

Status resolve_wedges(Stc& s, const ResolveOptions& o, ResolutionReport& r, Diag& d) {
  r.wedges = r.collapsed = r.driven = r.met = r.drives_undone = r.steps = 0;
  memset(r.cases, 0, sizeof r.cases);
  r.degree2_max = r.degree2_found = r.degree2_removed = r.pillows = 0;
  r.quads_removed = r.quads_added = r.quads_collapsed = r.quads_opened = 0;
  r.hexes_delta = 0;
  r.surface_nodes_restored = r.surface_nodes_placed = 0;
  r.search_trials = r.pillows_before = 0;
  r.invalid_steps_undone = r.invalid_finishes = 0;
  r.cavity_removed = r.cavity_added = 0;
  r.searched = false;
  r.changes.clear();
  r.failed = Wedge{};
  r.pass = ResolutionCounts{};
  r.left.clear();
  if (!s.dual_valid) STC_TRY(build_wedge_dual(s, d));
  StcSnapshot original(s.alloc());
  STC_TRY(original.save(s, d));
  Vec<KeyedQuad> input(s.alloc());
  STC_TRY(sorted_quads(s, input, d));
  Context cx;
  cx.o = &o;
  cx.original = &original;
  cx.input = &input;
  // The input surface, for placing the nodes of a changed boundary on it: the snapshot's.
  cx.input_nodes = static_cast<uint32_t>(s.node_xyz.size());
  Counter counter;
  counter.host = &o.wedge;
  counter.rep = &r;
  WedgeOptions wo = o.wedge;
  wo.fold_knot_faces = o.knot_folds;
  wo.on_step = &Counter::on_step;
  wo.user = &counter;
  cx.wo = &wo;
  {
    Vec<Wedge> ws(s.alloc());
    STC_TRY(find_wedges(s, ws, d));
    r.wedges = static_cast<uint32_t>(ws.size());
  }
  const auto restore_original = [&]() {
    Diag scratch;
    if (original.restore(s, scratch) != Status::ok)
      return d.fail(Status::out_of_memory, "%s", scratch.message());
    return Status::ok;
  };

  // One wedge at a time first (its results are kept as they were before the knot search).
  Status st = resolve_in_turn(s, o, wo, r, d);
  r.pass = static_cast<const ResolutionCounts&>(r);
  bool surface_refused = false;  // resolved, but changing a surface that must be preserved
  // Surface-preserving mode: the changed sites of that resolution undone in pairs
  // (restore.cpp); when no restoring path is found s stays as the pass left it.
  char restore_note[200] = "";
  if (st == Status::ok && o.preserve_surface) {
    RestoreOptions ro;
    RestoreReport rr;
    Diag why;
    const Status rs = restore_input_surface(s, original.quad_nodes(), cx.input_nodes,
                                            original.node_xyz(), wo, ro, rr, why);
    r.invalid_steps_undone += rr.invalid_steps_undone;
    r.invalid_finishes += rr.invalid_finishes;
    if (rs == Status::out_of_memory) {
      STC_TRY(restore_original());
      return d.fail(rs, "%s", why.message());
    }
    if (rs != Status::ok)
      snprintf(restore_note, sizeof restore_note, "; restoring the input surface: %s",
               why.message());
  }
  if (st == Status::ok) {
    st = finish_resolution(s, cx, r, d);
    if (st == Status::ok) return Status::ok;
    surface_refused = o.preserve_surface && !r.changes.empty();
  }
  if (st == Status::out_of_memory) {
    STC_TRY(restore_original());
    return st;
  }
  // It failed: the knot search from the start.
  Diag first;
  first.fail(st, "%s", d.message());
  const Wedge failed = r.failed;
  uint32_t removed = r.quads_removed, added = r.quads_added;
  STC_TRY(restore_original());
  if (o.search_trials > 0 && r.wedges > 0) {
    r.searched = true;
    static_cast<ResolutionCounts&>(r) = ResolutionCounts{};
    uint32_t trials = o.search_trials;
    const uint32_t hexes = count_live_hexes(s);
    if (o.search_work && hexes && o.search_work / hexes < trials)
      trials = std::max(o.search_work / hexes, std::min(trials, 16u));
    KnotSearch ks(s, cx, r, trials);
    bool found = false;
    d.clear();
    const Status ss = ks.run(o.search_depth ? o.search_depth : 4 * r.wedges + 4, &found, d);
    r.search_trials = ks.trials_used(trials);
    if (ss != Status::ok) {
      STC_TRY(restore_original());
      return ss;
    }
    if (found) {
      r.left.clear();
      return Status::ok;
    }
    STC_TRY(restore_original());
    if (!surface_refused && ks.surface_refused()) {
      // One at a time did not resolve the wedges, but a knot search path did, changing the
      // surface: the failure is the preserved surface, not a stuck wedge.
      surface_refused = true;
      removed = ks.refused_removed();
      added = ks.refused_added();
    }
  }
  char cavity_note[300] = "";
  if (o.reweave_cavity && r.wedges > 0) {  // the last resort (cavity.h); keeps the surface
    CavityOptions co;
    co.total = o.cavity_limit;
    CavityReport cr;
    Diag cd;
    const Status cs = reweave_cavity(s, co, cr, cd);
    // A host's limit reached in the tries ends the resolution as it ends the weave.
    if (cs == Status::out_of_memory || cs == Status::limit_exceeded) return d.fail(cs, "%s", cd.message());
    if (cs == Status::ok) {
      r.cavity_removed = cr.hexes_removed;
      r.cavity_added = cr.hexes_added;
      r.quads_removed = r.quads_added = 0;
      r.changes.clear();
      r.left.clear();
      return Status::ok;
    }
    snprintf(cavity_note, sizeof cavity_note, "%.290s; ", cd.message());
  }
  r.failed = failed;
  d.clear();
  // On failure quads_removed and quads_added are nonzero only when the wedges resolved but the
  // surface had to be preserved (the weave rates its closings by that).
  r.quads_removed = r.quads_added = 0;
  r.changes.clear();
  if (surface_refused) {
    r.quads_removed = removed;
    r.quads_added = added;
    Vec<Wedge> orig(s.alloc());
    STC_TRY(find_wedges(s, orig, d));
    char names[400];
    name_wedges(orig, names, sizeof names);
    if (!r.left.copy_from(orig)) return d.fail(Status::out_of_memory, "out of memory listing the wedges");
    d.fail(Status::unsupported,
                  "the surface must be preserved, but resolving the %zu wedges changes it (%u "
                  "input quads removed, %u added; no surface-preserving resolution was found, %u "
                  "knot search trials%s):%s",
                  orig.size(), removed, added, r.search_trials, restore_note, names);
    if (cavity_note[0]) d.prefix("%s", cavity_note);
    return Status::unsupported;
  }
  // A move refused inside (invalid_argument: a collapse that would glue a hex to itself, an
  // edge that cannot be opened) is a way that is closed, not a bad argument of this call; so is
  // a step or a finished resolution the validator refused (invalid_stc: undone, s is as it was):
  // the input was valid, only this way of resolving it is not.
  const Status code =
      first.code() == Status::invalid_argument || first.code() == Status::invalid_stc
          ? Status::wedge_stuck : first.code();
  // Unless the STC given was invalid already (every validated step then fails): that is the
  // one invalid_stc of this call, naming the invariant. Checked on failure only (s is as given).
  if (o.wedge.validate && (r.invalid_steps_undone || r.invalid_finishes)) {
    Diag why;
    const Status v = check_wedge_state(s, why);
    if (v == Status::out_of_memory) return d.fail(v, "%s", why.message());
    if (v != Status::ok)
      return d.fail(Status::invalid_stc, "the STC given to the wedge resolution is invalid: %s",
                    why.message());
  }
  d.fail(code, "%s", first.message());
  if (r.searched)
    d.prefix("(no knot search path resolves in %u trials) ", r.search_trials);
  if (cavity_note[0]) d.prefix("%s", cavity_note);
  return code;
}

}  // namespace stc
