// The weave driver: surface checks, one front per volume, the choice of operation (a bucket
// queue of front vertices keyed by the score of their best ideal operation, a scan for the best
// non-ideal one when none is ideal, and a bounded look-ahead search on copies of a small stuck
// front), closings with wedges tested by resolving them on a copy, then node resolution, the
// dual and the validator.
#include "stc/weave/weave.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>

#include "stc/check/check.h"
#include "stc/core/clock.h"
#include "stc/core/hex_table.h"
#include "stc/weave/folds.h"
#include "stc/weave/surface_check.h"
#include "stc/wedge/wedge.h"

namespace stc {
namespace {

// Developer knobs from the environment (STC_WEAVE_TRACE: log searches, closings and ways to
// stderr; STC_WEAVE_VALIDATE_SEARCH: validate every search state; STC_WEAVE_DUPS: report
// a face on three hex sides after each step; STC_WEAVE_STOP_STUCK: stop at the first stuck
// front; STC_WEAVE_FOLDS: count folds after each step and print them per operation kind,
// stc/weave/folds.h), read once per process rather than on every step.
struct Knobs {
  bool trace, validate_search, dups, stop_stuck, folds;
};
const Knobs& knobs() {
  static const Knobs k{getenv("STC_WEAVE_TRACE") != nullptr,
                       getenv("STC_WEAVE_VALIDATE_SEARCH") != nullptr,
                       getenv("STC_WEAVE_DUPS") != nullptr, getenv("STC_WEAVE_STOP_STUCK") != nullptr,
                       getenv("STC_WEAVE_FOLDS") != nullptr};
  return k;
}

constexpr int kBuckets = 64;
// A stuck front larger than this that the search does not close is stepped to the smallest
// front the search reached, and searched again from there.
constexpr size_t kStepFront = 16;
constexpr uint32_t kNone = 0xffffffffu;
// Price of a wedge (in hexes) in the search that looks again for a closing whose wedges
// resolve, after the first closings found (at the usual price, 4) did not.
constexpr float kRetryWedgeCost = 12;
// When neither finds one, the search from the surface of a small volume runs once more from a
// layer of hexes on the whole front (every closing then starts with Op layer). The closings
// from the surface tie their wedges into knots within a few hexes next to the surface (a
// collapse would glue a hex to itself or pinch the surface); those from a layer have more
// hexes and their wedges resolve far more often. That search may test closings past the
// volume's trial budget (up to these), and goes on for half its state budget after its first
// closing (going on for a tenth, as the other searches do, 63 of the 74 plantri c3 surfaces
// gave valid meshes; for half, 68).
constexpr uint32_t kLayerTrials = 32;
constexpr uint32_t kLayerTrialHexes = 2048;

// Rank of each kind among equally good operations: joins first (they shrink the front and
// complete chords), then the placements that finish the most edges.
int base_rank(OpKind k) {
  switch (k) {
    case OpKind::glue: return 0;
    case OpKind::close5: return 1;
    case OpKind::cap: return 2;
    case OpKind::ring: return 2;
    case OpKind::cross: return 3;
    case OpKind::strip: return 4;
    case OpKind::blind: return 5;
    case OpKind::pillow: return 12;
    case OpKind::collapse: return 30;
    case OpKind::wedge_glue: return 24;
    case OpKind::layer: return 40;
    case OpKind::none: break;
  }
  return kBuckets - 1;
}

// Price of a placement flat or inverted at the front's positions (OpEffect::flat, measured by
// the fill way once it placed one): such a placement is never ideal.
constexpr int kFlatPrice = 8;
// The same for a placement whose new corners lie outside the volume's input surface
// (OpEffect::outside, WeaveOptions::inside_checks). 40 instead gave no smaller front on
// bentrod_fine (the greedy past the fill, no search: 924-1064 quads against 850-1026).
constexpr int kOutsidePrice = 8;

// Lower is better. An operation is ideal when every edge it finishes gets its target degree,
// no edge is pushed past its target, and a join's merged nodes lie close together.
// w_irr: the price of an interior edge finished with degree 3 or 5 (4 counts it as a degree
// error; less lets the greedy close fronts with irregular edges).
int score_of(OpKind k, const OpEffect& fx, int w_irr) {
  int s = base_rank(k) + 4 * fx.degree_error + w_irr * fx.irregular + 2 * fx.overshoot;
  if (k == OpKind::glue && fx.merges > 0 && fx.geometry > 1.5)
    s += 2 + static_cast<int>(fx.geometry > 8 ? 8 : fx.geometry);
  s += kFlatPrice * fx.flat + kOutsidePrice * fx.outside;
  return s < kBuckets - 1 ? s : kBuckets - 1;
}

bool ideal(OpKind k, const OpEffect& fx, int w_irr) { return score_of(k, fx, w_irr) == base_rank(k); }

// Priority queue of front vertices: FIFO buckets by score, lazy deletion by a per-node key.
class BucketQueue {
 public:
  explicit BucketQueue(Alloc& a) : key_(a), op_(a) {
    for (auto& b : buckets_) b.set_alloc(a);
  }
  bool reset(size_t nodes) {
    for (auto& b : buckets_) b.clear();
    for (auto& h : head_) h = 0;
    lowest_ = kBuckets;
    return key_.assign(nodes, int8_t(-1)) && op_.resize(nodes);
  }
  bool grow(size_t nodes) {
    return nodes <= key_.size() || (key_.resize(nodes, int8_t(-1)) && op_.resize(nodes));
  }
  // Sets (or clears, with score < 0) the entry of node v.
  bool set(uint32_t v, int score, Op op) {
    if (score < 0) {
      key_[v] = -1;
      return true;
    }
    const bool same = key_[v] == score;
    key_[v] = int8_t(score);
    op_[v] = op;
    if (same) return true;  // already queued in that bucket
    if (score < lowest_) lowest_ = score;
    return buckets_[score].push_back(v);
  }
  // Pops the best node; false when empty.
  bool pop(uint32_t* v, Op* op) {
    for (; lowest_ < kBuckets; ++lowest_) {
      Vec<uint32_t>& b = buckets_[lowest_];
      while (head_[lowest_] < b.size()) {
        const uint32_t x = b[head_[lowest_]++];
        if (key_[x] == lowest_) {
          key_[x] = -1;
          *v = x;
          *op = op_[x];
          compact(lowest_);
          return true;
        }
      }
      b.clear();
      head_[lowest_] = 0;
    }
    return false;
  }

 private:
  void compact(int s) {
    Vec<uint32_t>& b = buckets_[s];
    if (head_[s] < 4096 || head_[s] * 2 < b.size()) return;
    const size_t n = b.size() - head_[s];
    memmove(b.data(), b.data() + head_[s], n * sizeof(uint32_t));
    (void)b.resize(n);
    head_[s] = 0;
  }
  Vec<uint32_t> buckets_[kBuckets];
  size_t head_[kBuckets] = {};
  int lowest_ = kBuckets;
  Vec<int8_t> key_;
  Vec<Op> op_;
};

struct Candidate {
  Op op;
  int score = kBuckets;
};

// What evaluate() may propose: only ideal operations (the bucket queue), operations that
// grow the front (refused once the front has grown too much: a spiral of blind chords or pillows
// that never closes), and wedge joins.
// Candidates evaluate() rules out without checking them, checked anyway
// (WeaveOptions::check_shortcuts): how many, and the first that passed its check.
struct ShortcutCheck {
  size_t checks = 0, passed = 0;
  Op first;
};

struct EvalMode {
  bool ideal_only = true;
  bool allow_growth = true;
  bool allow_wedges = false;
  int w_irr = 4;  // see score_of
  ShortcutCheck* check = nullptr;  // null: the shortcuts are trusted
};

// The ways a volume is tried, in order, each within a bound on operations: the plain greedy
// (exact targets: boxes and tiny surfaces), then two that accept irregular interior edges and
// start over with a pillowed front once the greedy has no ideal operation (curved surfaces),
// with and without slack on interior edges.
struct Tuning {
  int w_irr;
  int slack;
  int layers;
  bool fill_search = false;  // the search once the hexes fill the volume (kFillWay)
};
constexpr Tuning kTunings[] = {{4, 0, 0}, {0, 1, 1}, {0, 0, 1}};
constexpr int kNumTunings = sizeof kTunings / sizeof kTunings[0];
// The fill way, tried when all of those fail (so every volume they close is woven as before):
// the plain greedy until its hexes hold kFillFraction of the enclosed volume (measured while the
// front is below the growth cap), then the search at every step (kFillSearches at most), each
// time stepping to the smallest front it reaches. There the fronts have met in space: the
// greedy's next placements are mostly inverted at once (bentrod_coarse: 26 of 43 placements at
// 238-289 hexes) and its front grows again; the search shrinks it instead (bentrod_coarse
// 188 -> 18 quads). The small fronts it leaves fall apart into closed components of a few quads
// that the search of the whole front does not close within its budget (the product of their
// states); each is then searched alone, the others frozen. In that way's searches: partial
// states are sized by front quads plus kVal2Weight per valence-2 node, states holding a dead
// pair (dead_pair) are not expanded (without both, components of two or three quads were left
// that close only by putting a face on a third hex side, or not at all), and wedges cost
// kFillWedgeCost hexes (bentrod_coarse: 4 -> 15 wedges, 12 -> 8, 24 -> 6, 48: no closing).
constexpr Tuning kFillWay = {4, 0, 0, true};
constexpr double kFillFraction = 0.9;
// Steps between two measures of the hexes' volume in that way (a pass over the way's hexes).
constexpr uint64_t kFillEvery = 32;
// Searches the fill way may run after the fill (each within the search's state budget).
constexpr uint32_t kFillSearches = 64;
constexpr float kFillWedgeCost = 12;
// Fronts larger than this when the volume is filled are not searched (each state replays its
// path on a copy of the whole front): bentrod_fine, filled with a front of 2772 quads, took
// 121 s for the first search and 14 more shrinking it to 462 quads in 6 minutes, no closer to
// a closing. The fronts that close were 188-446 quads at the fill.
constexpr size_t kFillMaxFront = 1024;

// Inlined: evaluate calls it a few times per dart, and most calls end at the first test.
__attribute__((always_inline)) inline void consider(const Front& f, OpKind k, uint32_t dart,
                                                  bool ideal_only, const EvalMode& m,
                                                  Candidate& best) {
  // Every score is at least the kind's rank and only a lower score replaces the best: an
  // operation of a rank not below the best score cannot win and is not checked.
  if (base_rank(k) >= best.score) return;
  const Op op{k, dart};
  OpEffect fx;
  // An ideal operation is an exact one (no degree error, overshoot or priced irregular edge):
  // check_exact gives up on the others early, without deciding their validity.
  if (ideal_only && k != OpKind::glue && m.w_irr >= 0) {
    if (!f.check_exact(op, m.w_irr > 0, fx)) return;
  } else {
    fx = f.check(op);
  }
  if (fx.refusal != Refusal::ok) return;
  if (ideal_only && !ideal(k, fx, m.w_irr)) return;
  if (!m.allow_growth && fx.front_change > 0) return;
  // Outside the ideal queue a placement that grows the front pays for it.
  const int s = score_of(k, fx, m.w_irr) + (m.ideal_only ? 0 : 2 * (fx.front_change > 0 ? fx.front_change : 0));
  if (s < best.score) {
    best.op = op;
    best.score = s;
  }
}

// The best operation anchored at node v. Ideal-only evaluation tries only the configurations
// that can be ideal (cheap: a few plans per vertex); the full one tries every kind at every
// dart of the vertex. Written to `best` (reset first) rather than returned: the returned
// 12 bytes were assembled on the stack from a byte and a word store and read back at once as
// one quad word (a store-forwarding stall: 11.5% of evaluate's perf samples at 100^3 sat on its
// epilogue; the weave proper took 0.98 of the time after, median of 6 alternated runs at 60^3).
void evaluate(const Front& f, NodeId v, const EvalMode& m, Candidate& best) {
  best = Candidate{};
  const uint32_t d0 = f.node_dart(v);
  if (d0 == kNoDart) return;
  const bool io = m.ideal_only;
  // One walk around v (Front::valence's): the first 16 darts and the remaining hexes of their
  // edges, kept for the loop below.
  uint32_t darts[16];
  int rem[16];
  uint32_t val = 0;
  int convex = 0;
  for (uint32_t dd = d0;;) {
    if (val < 16) {
      darts[val] = dd;
      rem[val] = f.remaining(dd);
      convex += rem[val] == 1;
    }
    ++val;
    dd = f.rotate(dd);
    if (dd == d0 || val >= kFanBound) break;
  }
  const uint32_t nv = val < 16 ? val : 16;
  for (uint32_t n = 0; n < nv; ++n) {
    const uint32_t dd = darts[n];
    const int r = rem[n];
    if (val == 2 || r <= 0 || !io) consider(f, OpKind::glue, dd, false, m, best);
    if (m.allow_wedges && (val == 2 || !io)) consider(f, OpKind::wedge_glue, dd, false, m, best);
    if (val == 2 && io) continue;
    if (val == 3 && n == 0 && (convex == 3 || !io)) {
      consider(f, OpKind::cross, dd, io, m, best);
      // A quad at v whose corners all have valence 3: the hex closes five of its faces.
      // Without irregular edges each side of the quad must be one hex short of its target
      // (check_exact's first test of a close5): a side whose remaining() is neither 1 nor 4
      // (4: no record, which passes) fails it, known here without the call (box 20^3: 116k
      // close5 checks, 242 exact). The quad's two sides at v are edges of the walk, one short
      // here (convex == 3): only the two far sides are read.
      for (int k = 0; k < 3; ++k) {
        if (io && m.w_irr > 0) {
          const uint32_t dk = darts[k], q4 = dk & ~3u;
          const int r1 = f.remaining(q4 | ((dk + 1) & 3)), r2 = f.remaining(q4 | ((dk + 2) & 3));
          if ((r1 != 1 && r1 != 4) || (r2 != 1 && r2 != 4)) {
            if (m.check) {
              Candidate c;
              consider(f, OpKind::close5, darts[k], io, m, c);
              ++m.check->checks;
              if (c.op.kind != OpKind::none && m.check->passed++ == 0) m.check->first = c.op;
            }
            continue;
          }
        }
        consider(f, OpKind::close5, darts[k], io, m, best);
      }
    }
    if (r == 1 || !io) {
      consider(f, OpKind::blind, dd, io, m, best);
      // A cap's fans close around v in three (plan_hex's test): not tried at other valences.
      if (val == 3 || val == 1) consider(f, OpKind::cap, dd, io, m, best);
      if (f.remaining((dd & ~3u) | ((dd + 2) & 3)) == 1 || !io)
        consider(f, OpKind::strip, dd, io, m, best);
    }
    // Without irregular edges a ring needs the side of its quad ending at v one hex short of
    // its target (Front::ring_sides_exact): that is the edge of the next dart of the walk, whose
    // rem is known (4 may be an edge without a record, which passes: then the full check).
    const int next_rem = val <= 16 ? rem[n + 1 < val ? n + 1 : 0] : 1;
    if (!io || m.w_irr <= 0 || next_rem == 1 || next_rem == 4)
      consider(f, OpKind::ring, dd, io, m, best);
    if (!io) consider(f, OpKind::pillow, dd, false, m, best);
  }
}

// ---- Look-ahead search on copies of a small stuck front -----------------------------------
//
// Best-first over front states: a state is stored as (parent, operation) and rebuilt by
// replaying its path on a copy of the root, so a state costs 16 bytes; states equal up to the
// order of their operations are visited once (Front::canonical_hash). The cost of a path is its
// hexes plus a heavy price per wedge; states are taken by cost + front size, so the search
// prefers short closings of small fronts. Deterministic: ties go to the older state.

struct SearchNode {
  uint32_t parent;
  Op op;
  float cost;
  float key;
};

// Rates a closing the search found (the operations from the search's root that empty the
// front): *rank 0 is taken at once, higher ranks are kept while the search goes on for a lower
// one; *stop ends the search with the best closing so far.
// The rank of a closing whose STC breaks an invariant (or of a path that does not close): never
// kept, by the searches or the ways.
constexpr int kRankInvalid = 4;

struct ClosingJudge {
  Status (*rate)(void* user, const Vec<Op>& path, int* rank, bool* stop) = nullptr;
  void* user = nullptr;
  int accept_rank = 0;  // a closing of at most this rank ends the search
  // After the first closing the search goes on for at most `more_factor` times the states it
  // took to find it, plus `more_states` (and within its budget): the closings it meets later
  // are mostly the same volumes again.
  uint32_t more_factor = 1;
  uint32_t more_states = 0;
};

// Front nodes of valence 2 (a front with one takes no layer).
size_t valence2_nodes(const Front& f) {
  size_t n = 0;
  for (uint32_t q = 0; q < f.num_quad_slots(); ++q) {
    if (!f.quad_alive(q)) continue;
    for (uint32_t i = 0; i < 4; ++i) {
      const uint32_t d = 4 * q + i;
      n += f.node_dart(f.dart_node(d)) == d && f.rotate(f.rotate(d)) == d;
    }
  }
  return n;
}
// A front component of two quads on the same four nodes that may not be joined (an edge would
// be left with fewer than three hexes): any hex on either puts their face on a third hex side,
// so no valid closing follows.
bool dead_pair(const Front& f) {
  for (uint32_t q = 0; q < f.num_quad_slots(); ++q) {
    if (!f.quad_alive(q)) continue;
    const uint32_t p = f.twin(4 * q) >> 2;
    if (p == q || (f.twin(4 * q + 1) >> 2) != p || (f.twin(4 * q + 2) >> 2) != p ||
        (f.twin(4 * q + 3) >> 2) != p || p < q)
      continue;
    if (f.check(Op{OpKind::glue, 4 * q}).refusal != Refusal::ok) return true;
  }
  return false;
}
// The fill way's partial states are sized by their front quads plus this many per node of
// valence 2 (such fronts split into tiny components that close only with wedges, or not).
constexpr size_t kVal2Weight = 4;

class FrontSearch {
 public:
  explicit FrontSearch(Alloc& a)
      : alloc_(a), nodes_(a), heap_(a), table_(a), root_(a), cur_(a), child_(a),
        cache_{Front(a), Front(a), Front(a), Front(a), Front(a), Front(a), Front(a), Front(a)},
        cs_(a), ops_(a), path_(a), cand_(a) {}

  struct Limits {
    uint32_t budget = 0;      // states expanded at most
    uint32_t max_front = 0;   // children with a larger front are not kept
    bool wedges = false;      // wedge operations allowed
    float wedge_cost = 4;     // price of one wedge, in hexes
    float front_weight = 5;   // weight of the front size in the order states are taken
    bool root_layer = false;  // search from the root with a layer on it (see kLayerTrials)
    bool lazy = false;        // children built when taken (run_lazy), for larger fronts
    // Quad slots of the root that no operation may touch (nonzero entries; null: none): the
    // other components of a front whose one component is searched alone. A state whose front
    // holds only those is a closing.
    const Vec<uint8_t>* frozen = nullptr;
    // run_lazy's best partial state is the smallest by front quads plus kVal2Weight per node
    // of valence 2 (not by front quads alone).
    bool partial_val2 = false;
    // States with a dead pair (dead_pair) are not expanded.
    bool prune_dead = false;
    // The weave's time limits (null: none); reaching one stops the search with timed_out set.
    const TimeLimit* limit = nullptr;
  };
  bool timed_out = false;
  uint32_t best_partial = kNone;  // run_lazy: state of the smallest front taken, or kNone
  // Without a judge the first closing found is the result; with one, every closing is rated
  // and the best (the first among equals) is the result.
  ClosingJudge judge;
  int best_rank = -1;  // rank of the closing in `out` after run (-1: none, or no judge)

  // The operations leading to the best partial state (false when there is none).
  Status partial_path(Vec<Op>& out, bool* have, Diag& d) {
    *have = false;
    out.clear();
    if (prefix_layer_) return Status::ok;  // its paths start after the layer
    if (best_partial == kNone || best_partial >= nodes_.size()) return Status::ok;
    STC_TRY(path_to(best_partial) == Status::ok ? Status::ok : oom(d));
    for (size_t k = path_.size(); k-- > 0;)
      if (!out.push_back(path_[k])) return oom(d);
    *have = !out.empty();
    return Status::ok;
  }

  // The next state to expand (the best key; ties to the older), or false when the heap is
  // empty, the budget spent or the deadline passed (then timed_out is set).
  template <class Later>
  bool take(const Limits& lim, const Later& later, size_t expanded, uint32_t* s) {
    if (heap_.empty() || expanded >= lim.budget || expanded >= stop_at_) return false;
    if ((expanded & 15) == 0 && lim.limit && lim.limit->set() &&
        lim.limit->reached() != TimeLimit::none) {
      timed_out = true;
      return false;
    }
    std::pop_heap(heap_.begin(), heap_.end(), later);
    *s = heap_.back();
    heap_.pop_back();
    return true;
  }

  // The same best-first order, but children are not built when they are generated: their key
  // comes from the operation's checked effect (hexes it adds, front change), and a state is
  // built by replaying its path only when it is taken, then dropped if its canonical hash was
  // seen. Generating a child costs one check instead of a copy of the front.
  template <class Later>
  Status run_lazy(const Limits& lim, Vec<Op>& out, bool* found, size_t* expanded,
                  const Later& later, Diag& d) {
    bool root_done = false;
    best_partial = kNone;
    const auto partial_size = [&](const Front& f) {
      size_t n = f.num_front_quads();
      if (lim.partial_val2) n += kVal2Weight * valence2_nodes(f);
      return n;
    };
    size_t best_front = partial_size(root_);
    float best_cost = 0;
    uint32_t s;
    while (take(lim, later, *expanded, &s)) {
      const Status rs = replay(s, cur_, d);
      if (rs == Status::out_of_memory) return rs;  // not a state to skip: the search fails
      if (rs != Status::ok) {
        d.clear();
        continue;
      }
      if (root_done) {
        bool fresh = false;
        STC_TRY(visit(cur_, &fresh, d));
        if (!fresh) continue;  // seen
      }
      if (root_done && lim.prune_dead && dead_pair(cur_)) continue;
      root_done = true;
      ++*expanded;
      // The smallest front taken (cheapest among equals): where a search that does not close
      // the front can leave it.
      const size_t size = partial_size(cur_);
      if (((cur_.num_front_quads() ^ root_.num_front_quads()) & 1) == 0 &&
          (size < best_front ||
          (best_partial != kNone && size == best_front && nodes_[s].cost < best_cost))) {
        best_front = size;
        best_cost = nodes_[s].cost;
        best_partial = s;
      }
      STC_TRY(candidates(cur_, lim));
      const uint32_t fq = static_cast<uint32_t>(cur_.num_front_quads());
      for (const Op& op : ops_) {
        // One of each pair of equal placements: a pillow from one dart of its quad, a join
        // or a blind chord from the lower dart of its edge.
        if (op.kind == OpKind::pillow && (op.dart & 3) != 0) continue;
        if ((op.kind == OpKind::glue || op.kind == OpKind::blind || op.kind == OpKind::wedge_glue) &&
            op.dart > cur_.twin(op.dart))
          continue;
        const OpEffect fx = cur_.check(op);
        if (fx.refusal != Refusal::ok) continue;
        const int after = int(fq) + fx.front_change;
        if (after - int(frozen_quads_) > int(lim.max_front)) continue;
        float hexes = 1;
        if (op.kind == OpKind::glue) hexes = 0;
        else if (op.kind == OpKind::wedge_glue || op.kind == OpKind::collapse) hexes = lim.wedge_cost;
        else if (op.kind == OpKind::layer) hexes = float(fq);
        if (after == int(frozen_quads_)) {
          bool stop = false;
          STC_TRY(closing(s, op, out, found, &stop, d));
          if (stop) return Status::ok;
          continue;
        }
        const float cost = nodes_[s].cost + hexes;
        const uint32_t id = static_cast<uint32_t>(nodes_.size());
        const float key = cost + lim.front_weight * float(after);
        if (!nodes_.push_back(SearchNode{s, op, cost, key}) || !heap_.push_back(id)) return oom(d);
        std::push_heap(heap_.begin(), heap_.end(), later);
      }
    }
    return Status::ok;
  }

  // Searches for operations emptying `root`; on success `out` holds them in order.
  Status run(const Front& root, const Limits& lim, Vec<Op>& out, bool* found, size_t* expanded,
             Diag& d) {
    *found = false;
    *expanded = 0;
    expanded_ = expanded;
    stop_at_ = ~uint64_t(0);
    best_rank = -1;
    nodes_.clear();
    heap_.clear();
    for (uint32_t& c : cache_state_) c = kNone;  // the states of the last run
    cache_next_ = 0;
    STC_TRY(root_.copy_from(root, d));
    frozen_ = lim.frozen;
    frozen_quads_ = 0;
    if (frozen_)
      for (uint32_t q = 0; q < frozen_->size() && q < root.num_quad_slots(); ++q)
        frozen_quads_ += (*frozen_)[q] && root.quad_alive(q);
    prefix_layer_ = lim.root_layer && !frozen_;
    if (prefix_layer_) {
      if (root_.check(Op{OpKind::layer, kNoDart}).refusal != Refusal::ok) return Status::ok;
      STC_TRY(root_.apply(Op{OpKind::layer, kNoDart}, nullptr, d));
    }
    root_.touched().clear();
    if (!table_.assign(size_t(1) << 16, 0)) return oom(d);
    used_ = 0;
    if (!nodes_.push_back(SearchNode{kNone, Op{}, 0, float(root.num_front_quads())}) ||
        !heap_.push_back(0))
      return oom(d);
    bool fresh = false;
    STC_TRY(visit(root_, &fresh, d));
    const auto later = [this](uint32_t a, uint32_t b) {
      const SearchNode &x = nodes_[a], &y = nodes_[b];
      return x.key != y.key ? x.key > y.key : a > b;
    };
    timed_out = false;
    if (lim.lazy) return run_lazy(lim, out, found, expanded, later, d);
    uint32_t s;
    while (take(lim, later, *expanded, &s)) {
      STC_TRY(replay(s, cur_, d));
      ++*expanded;
      STC_TRY(candidates(cur_, lim));
      for (const Op& op : ops_) {
        const OpEffect fx = cur_.check(op);
        if (fx.refusal != Refusal::ok) continue;
        if (cur_.num_front_quads() + fx.front_change - frozen_quads_ > lim.max_front) continue;
        STC_TRY(child_.copy_from(cur_, d));
        const size_t w0 = child_.wedges().size(), h0 = child_.stats().hexes;
        const Status as = child_.apply(op, nullptr, d);
        if (as == Status::out_of_memory) return as;
        if (as != Status::ok) {
          d.clear();
          continue;
        }
        child_.touched().clear();
        if (knobs().validate_search && child_.validate(d) != Status::ok) {
          fprintf(stderr, "search: %s at dart %u broke the front: %s\n", op_name(op.kind), op.dart,
                  d.message());
          for (uint32_t q = 0; q < cur_.num_quad_slots(); ++q)
            if (cur_.quad_alive(q))
              fprintf(stderr, "  q%u (%u %u %u %u)\n", q, cur_.quad(q).n[0].idx(), cur_.quad(q).n[1].idx(),
                      cur_.quad(q).n[2].idx(), cur_.quad(q).n[3].idx());
          cur_.debug_fold(op);
          return d.fail(Status::weave_failed, "search broke the front");
        }
        const float cost = nodes_[s].cost + float(child_.stats().hexes - h0) +
                           lim.wedge_cost * float(child_.wedges().size() - w0);
        if (child_.num_front_quads() == frozen_quads_) {
          bool stop = false;
          STC_TRY(closing(s, op, out, found, &stop, d));
          if (stop) return Status::ok;
          continue;
        }
        bool fresh_child = false;
        STC_TRY(visit(child_, &fresh_child, d));
        if (!fresh_child) continue;  // seen
        const uint32_t id = static_cast<uint32_t>(nodes_.size());
        const float key = cost + lim.front_weight * float(child_.num_front_quads());
        if (!nodes_.push_back(SearchNode{s, op, cost, key}) ||
            !heap_.push_back(id))
          return oom(d);
        std::push_heap(heap_.begin(), heap_.end(), later);
      }
    }
    return Status::ok;
  }

 private:
  static Status oom(Diag& d) { return d.fail(Status::out_of_memory, "out of memory in the weave search"); }

  // A closing: the path to state s, then op. Kept in `out` when it is the first or rates
  // better than the one kept; *stop when the search should end.
  Status closing(uint32_t s, Op op, Vec<Op>& out, bool* found, bool* stop, Diag& d) {
    STC_TRY(path_to(s) == Status::ok ? Status::ok : oom(d));
    cand_.clear();
    if (prefix_layer_ && !cand_.push_back(Op{OpKind::layer, kNoDart})) return oom(d);
    for (size_t k = path_.size(); k-- > 0;)
      if (!cand_.push_back(path_[k])) return oom(d);
    if (!cand_.push_back(op)) return oom(d);
    int rank = 0;
    *stop = true;
    if (judge.rate) STC_TRY(judge.rate(judge.user, cand_, &rank, stop));
    if (knobs().trace && judge.rate)
      fprintf(stderr, "closing after %zu states: rank %d\n", *expanded_, rank);
    if (!*found) {
      const uint64_t more = uint64_t(judge.more_factor) * *expanded_ + judge.more_states;
      if (*expanded_ + more < stop_at_) stop_at_ = *expanded_ + more;
    }
    // A closing whose STC breaks an invariant is no closing: the search goes on (cube_coarse
    // with its quads reordered kept one with a face on three hex sides, and the weave ended in
    // invalid_stc on a valid surface).
    if (rank >= kRankInvalid) {
      *stop = false;
      return Status::ok;
    }
    if (!*found || rank < best_rank) {
      if (!out.copy_from(cand_)) return oom(d);
      best_rank = rank;
      *found = true;
    }
    if (best_rank <= judge.accept_rank) *stop = true;
    return Status::ok;
  }

  // Open addressing set of state hashes (0 is the empty slot); false when present or full.
  // Adds the canonical hash of f to the states seen: *fresh is false when it was there.
  // out_of_memory when the hash's scratch or the table cannot grow: taking the state for seen
  // (or new) then would change the search's path, so the search fails instead.
  Status visit(const Front& f, bool* fresh, Diag& d) {
    uint64_t h = 0;
    if (f.canonical_hash(cs_, &h) != Status::ok) return oom(d);
    if (h == 0) h = 1;
    if (2 * (used_ + 1) > table_.size()) {
      Vec<uint64_t> bigger(alloc_);
      if (!bigger.assign(table_.size() * 2, 0)) return oom(d);
      for (uint64_t x : table_)
        if (x) (void)place(bigger, x);
      table_.swap(bigger);
    }
    *fresh = place(table_, h);
    used_ += *fresh;
    return Status::ok;
  }
  // Puts h in the open-addressing table t (at most half full): false when it was there.
  static bool place(Vec<uint64_t>& t, uint64_t h) {
    const size_t mask = t.size() - 1;
    for (size_t i = size_t(h) & mask;; i = (i + 1) & mask) {
      if (t[i] == h) return false;
      if (t[i] == 0) {
        t[i] = h;
        return true;
      }
    }
  }

  Status path_to(uint32_t s) {
    path_.clear();
    for (uint32_t x = s; nodes_[x].parent != kNone; x = nodes_[x].parent)
      if (!path_.push_back(nodes_[x].op)) return Status::out_of_memory;
    return Status::ok;
  }

  // Builds state s in f: from its nearest ancestor (itself included) among the cached fronts,
  // else from the root, applying the operations of the path below it; then caches s. A front
  // is a pure function of its path (copy_from copies every column, apply reads no history), so
  // the result is the same front as a replay from the root, bit for bit.
  Status replay(uint32_t s, Front& f, Diag& d) {
    path_.clear();
    int slot = -1;
    for (uint32_t x = s;; x = nodes_[x].parent) {
      for (int k = 0; k < kCacheSlots && slot < 0; ++k)
        if (cache_state_[k] == x) slot = k;
      if (slot >= 0 || nodes_[x].parent == kNone) break;
      if (!path_.push_back(nodes_[x].op)) return oom(d);
    }
    STC_TRY(f.copy_from(slot >= 0 ? cache_[slot] : root_, d));
    for (size_t k = path_.size(); k-- > 0;) STC_TRY(f.apply(path_[k], nullptr, d));
    f.touched().clear();
    if (slot >= 0 && path_.empty()) return Status::ok;  // cached already
    // Round robin: best-first takes the children of recent states next.
    const int k = cache_next_;
    cache_next_ = (cache_next_ + 1) % kCacheSlots;
    Diag dc;  // a copy that fails leaves the slot empty: the cache only saves work
    cache_state_[k] = cache_[k].copy_from(f, dc) == Status::ok ? s : kNone;
    return Status::ok;
  }

  Status candidates(const Front& f, const Limits& lim) {
    ops_.clear();
    static const OpKind kinds[] = {OpKind::glue,  OpKind::close5, OpKind::cap,   OpKind::ring,
                                   OpKind::cross, OpKind::strip,  OpKind::blind, OpKind::pillow};
    for (uint32_t q = 0; q < f.num_quad_slots(); ++q) {
      if (!f.quad_alive(q)) continue;
      if (frozen_ && q < frozen_->size() && (*frozen_)[q]) continue;
      for (uint32_t i = 0; i < 4; ++i) {
        const uint32_t dart = 4 * q + i;
        for (OpKind k : kinds) {
          if (k == OpKind::cross && f.node_dart(f.quad(q).n[i]) != dart) continue;
          if (!ops_.push_back(Op{k, dart})) return Status::out_of_memory;
        }
        // Wedges only as the paper forms them: a join that folds a whisker onto itself.
        if (lim.wedges && !ops_.push_back(Op{OpKind::wedge_glue, dart})) return Status::out_of_memory;
      }
    }
    if (!frozen_ && 2 * f.num_front_quads() <= lim.max_front &&
        !ops_.push_back(Op{OpKind::layer, kNoDart}))
      return Status::out_of_memory;
    return Status::ok;
  }

  Alloc& alloc_;
  Vec<SearchNode> nodes_;
  Vec<uint32_t> heap_;
  Vec<uint64_t> table_;
  size_t used_ = 0;
  Front root_, cur_, child_;
  // Fronts of the last states replayed (replay): a state's path (tens of operations on the
  // fill way's fronts, each planned again by apply) is mostly replayed from its parent's.
  static constexpr int kCacheSlots = 8;
  Front cache_[kCacheSlots];
  uint32_t cache_state_[kCacheSlots] = {kNone, kNone, kNone, kNone, kNone, kNone, kNone, kNone};
  int cache_next_ = 0;
  CanonScratch cs_;
  Vec<Op> ops_, path_, cand_;
  const size_t* expanded_ = nullptr;
  uint64_t stop_at_ = ~uint64_t(0);  // expanded states at which the search ends
  bool prefix_layer_ = false;        // paths start with a layer (Limits::root_layer)
  const Vec<uint8_t>* frozen_ = nullptr;  // Limits::frozen of the current run
  size_t frozen_quads_ = 0;               // live frozen quads (they stay on every state's front)
};

double elapsed(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class Weaver {
 public:
  Weaver(const Mesh& m, const WeaveOptions& o, Stc& out, WeaveReport& rep, Diag& d)
      : m_(m), opt_(o), out_(out), rep_(rep), d_(d), alloc_(out.alloc()), info_(alloc_),
        front_(alloc_), inside_test_(alloc_), queue_(alloc_), scratch_(alloc_),
        search_(alloc_), plan_(alloc_), est_(alloc_), trial_front_(alloc_),
        trial_raw_(alloc_), trial_(alloc_), trial_map_(alloc_), trial_qmap_(alloc_),
        rated_(alloc_), first_plan_(alloc_), comp_label_(alloc_), comp_queue_(alloc_),
        frozen_mask_(alloc_), face_keys_(alloc_), saved_front_(alloc_), saved_hexes_(alloc_), saved_flags_(alloc_),
        saved_blocks_(alloc_), saved_links_(alloc_), saved_quad_links_(alloc_) {}

  Status run();
  const FoldTrace& fold_trace() const { return fold_trace_; }
  Status makes_fold(Op op, bool* fold);

 private:
  Status weave_volume(uint32_t c);
  Status grow_volume(uint32_t c, const Tuning& tu, uint64_t step_end);
  Status keep_volume(uint32_t c, uint32_t first_new);
  Status step(Op op);
  Status refresh_touched();
  Status shortcut_failure() const;  // weave_failed naming a candidate ruled out wrongly
  Status progress(bool force);
  Status stuck_failure(uint32_t c);
  void trace_geometry(uint32_t c) const;
  // The front's nodes (each once; input nodes not counted) outside inside_test_'s surface.
  size_t front_corners_outside() const;
  double hex_signed_volume(uint32_t h) const;
  double hex_volume() const;
  Status search_close(bool wedges, bool* found, bool lazy = false);
  void trace_front() const;
  // Labels the live front quads by connected component (comp_label_, kNone for dead slots);
  // *comps is the number of components.
  Status label_components(uint32_t* comps);
  // The fill way's search of one component at a time; *progress when a closing of a component
  // or a smaller one was applied.
  Status search_components(bool* progress);
  Status search_again(FrontSearch::Limits lim, float wedge_cost, bool layered);
  // Closings whose wedges resolve (WeaveOptions::resolve).
  static Status rate_cb(void* user, const Vec<Op>& path, int* rank, bool* stop) {
    return static_cast<Weaver*>(user)->rate_closing(path, rank, stop);
  }
  Status rate_closing(const Vec<Op>& path, int* rank, bool* stop);
  static Status comp_rate_cb(void* user, const Vec<Op>& path, int* rank, bool* stop) {
    return static_cast<Weaver*>(user)->rate_component(path, rank, stop);
  }
  // Rank 0 when front_ after `path` has no face on three hex sides, else 3.
  Status rate_component(const Vec<Op>& path, int* rank, bool* stop);
  Status check_closing(const Vec<Op>& path, int* rank);
  // The worst rank of a closing that is kept without looking further: wedges that resolve (2),
  // or, when the surface must be preserved, wedges that resolve keeping it (1: rank 2 is then
  // a resolution the final pass refuses).
  int good_rank() const { return opt_.resolve && opt_.resolve->preserve_surface ? 1 : 2; }
  Diag invalid_d_;  // why the last closing rated kRankInvalid was invalid
  Status test_volume(const Vec<Op>* path, int* rank);
  Status extract_volume(const Front& f, const Stc& src);
  Status save_volume(uint32_t c, uint32_t h0);
  Status restore_volume(uint32_t c, uint32_t h0);
  Status drop_volume(uint32_t c, size_t h0);
  Status finish();
  // The stop at a time limit that has passed: the message says which, and the report keeps
  // the hexes made.
  Status time_limit() {
    const TimeLimit::Hit h = limit_.reached();
    char what[64];
    rep_.hexes = out_.hex_nodes.size();
    return d_.fail(Status::limit_exceeded, "%s reached after %zu hexes with %zu front quads left",
                   limit_.describe(h == TimeLimit::none ? TimeLimit::wall : h, what, sizeof what),
                   out_.hex_nodes.size(), front_.num_front_quads());
  }
  bool past_limit() const { return limit_.set() && limit_.reached() != TimeLimit::none; }
  TimeLimit limit_;  // WeaveOptions::max_seconds and max_cpu_seconds, from the start of run()

  const Mesh& m_;
  const WeaveOptions& opt_;
  Stc& out_;
  WeaveReport& rep_;
  Diag& d_;
  Alloc& alloc_;
  SurfaceInfo info_;
  Front front_;
  geom::InsideTest inside_test_;  // the volume's surface, for the fill way's geometry checks
  // STC_WEAVE_TRACE: per way, new nodes made and made outside the surface, per operation kind,
  // and the way's hexes when the first was.
  size_t trace_made_[kOpKinds] = {}, trace_out_[kOpKinds] = {}, trace_first_out_ = 0;
  BucketQueue queue_;
  // Nodes of the surface and of the volumes kept so far (the next volume's first new node):
  // front_ keeps their merges and positions from one volume to the next (Front::init).
  uint32_t kept_nodes_ = 0;
  Vec<NodeId> scratch_;
  FrontSearch search_;
  FoldTrace fold_trace_;  // STC_WEAVE_FOLDS only
  Front fold_front_;      // avoid_folds: front_ with the operation tried
  Stc fold_raw_;          // avoid_folds 2: out_'s hexes with it
  FoldTrace fold_base_, fold_after_;  // avoid_folds 2: folds before and after it
  uint64_t fold_base_steps_ = 0;      // steps_ + 1 when fold_base_ was counted
  Vec<Op> plan_;
  uint64_t steps_ = 0, max_steps_ = 0;
  double estimate_ = 1;    // estimated hexes of all volumes, for the progress fraction
  uint64_t next_progress_ = 0;
  EvalMode queue_mode_;  // ideal operations only; growth refused once the front grew too much
  ShortcutCheck shortcut_check_;  // WeaveOptions::check_shortcuts
  Vec<double> est_;      // estimated hexes of each volume
  // evaluate() depends only on front_ and queue_mode_: epoch_ changes with either, and a node
  // whose queued entry was evaluated in the current epoch (evald_) is not evaluated again when
  // popped (the same front and mode give the same candidate). refresh_touched starts an epoch
  // of its own, so that evald_ also says which nodes it has evaluated already.
  Vec<uint32_t> evald_;
  uint32_t epoch_ = 1;
  void new_epoch() {
    if (++epoch_ == 0) {  // wrapped: forget every stamp
      for (uint32_t& e : evald_) e = 0;
      epoch_ = 1;
    }
  }
  // Testing closings (WeaveOptions::resolve): the volume being woven, the closings it may still
  // test, and the rank of the closing the last search applied (-1: not rated).
  uint32_t cur_comp_ = 0;
  uint32_t trials_left_ = 0;
  uint32_t trial_hexes_left_ = 0;
  int closed_rank_ = -1;
  bool closed_by_start_ = false;  // the search from the surface closed the volume
  uint64_t state_cap_ = ~uint64_t(0);  // search states (rep_.search_states) the way may reach
  Front trial_front_;       // front_ with a closing replayed
  Stc trial_raw_;           // out_ with the closing's hexes
  Stc trial_;               // the closed volume alone, numbered as finish() numbers it
  Vec<uint32_t> trial_map_, trial_qmap_;
  Vec<uint64_t> rated_;     // (volume hash, rank) of the closings of this volume tested
  Vec<Op> first_plan_;      // search_close: the closing of the first search, while searching again
  Vec<uint32_t> comp_label_, comp_queue_;
  Vec<uint8_t> frozen_mask_;
  Vec<unsigned __int128> face_keys_;
  const Vec<uint8_t>* search_frozen_ = nullptr;  // search_close: quads no operation may touch
  bool fill_way_ = false;  // the way being grown is kFillWay (its searches' limits differ)
  // The best closing of the volume among the ways tried so far, while a later way may do better.
  Front saved_front_;
  Vec<Hex8> saved_hexes_;
  Vec<uint8_t> saved_flags_;
  Vec<BlockId> saved_blocks_;
  Vec<Link> saved_links_;
  Vec<HalfFaceId> saved_quad_links_;
};

Status Weaver::progress(bool force) {
  if (!opt_.progress) return Status::ok;
  if (!force && steps_ < next_progress_) return Status::ok;
  next_progress_ = steps_ + 8192;
  const size_t hexes = out_.hex_nodes.size();
  double frac = double(hexes) / estimate_;
  frac = frac > 0.99 ? 0.99 : frac;
  if (opt_.progress(opt_.progress_user, frac, hexes) != 0) {
    rep_.hexes = hexes;
    return d_.fail(Status::cancelled, "weave cancelled by the progress callback at %zu hexes",
                   hexes);
  }
  return Status::ok;
}

Status Weaver::shortcut_failure() const {
  const Op o = shortcut_check_.first;
  return d_.fail(Status::weave_failed,
                 "evaluate ruled out %s at front dart %u without its check, which it passes (%zu "
                 "of %zu ruled out pass)",
                 op_name(o.kind), o.dart, shortcut_check_.passed, shortcut_check_.checks);
}

Status Weaver::step(Op op) {
  if (shortcut_check_.passed) return shortcut_failure();
  if (++steps_ > max_steps_)
    return d_.fail(Status::weave_failed,
                   "weave stopped after %llu operations (the step bound) with %zu front quads "
                   "left and %zu hexes",
                   (unsigned long long)max_steps_, front_.num_front_quads(),
                   out_.hex_nodes.size());
  new_epoch();  // before apply: a failed operation may have changed the front
  STC_TRY(front_.apply(op, &out_, d_));
  if (knobs().folds) STC_TRY(fold_trace_step(fold_trace_, front_, out_, op.kind, d_));
  if (knobs().dups) {
    bool dup = false;
    if (front_.has_face_on_three_sides(face_keys_, &dup) && dup)
      fprintf(stderr, "face on three sides after %s at dart %u (step %llu, %zu hexes, front %zu)\n",
              op_name(op.kind), op.dart, (unsigned long long)steps_, out_.hex_nodes.size(),
              front_.num_front_quads());
  }
  if ((steps_ & 15) == 0 && past_limit()) return time_limit();
  if (opt_.max_hexes && out_.hex_nodes.size() > opt_.max_hexes) {
    rep_.hexes = out_.hex_nodes.size();
    return d_.fail(Status::limit_exceeded, "the weave needs more than max_hexes = %zu hexes",
                   opt_.max_hexes);
  }
  if (opt_.validate_each_step) {
    Status s = front_.validate(d_);
    if (s != Status::ok) {
      d_.prefix("after %s at front dart %u (step %llu): ", op_name(op.kind), op.dart,
                (unsigned long long)steps_);
      return s;
    }
  }
  return progress(false);
}

// avoid_folds: whether op makes a fold (weave.h says how each level tells), in *fold. An
// operation that fails there is no fold; running out of memory is out_of_memory (taking it for
// no fold would change the weave's choices under a memory limit).
Status Weaver::makes_fold(Op op, bool* fold_out) {
  *fold_out = false;
  Diag d;
  const auto oom = [this] { return d_.fail(Status::out_of_memory, "out of memory checking a fold"); };
  const auto failed = [&](Status st) { return st == Status::out_of_memory ? oom() : Status::ok; };
  Status st = fold_front_.copy_from(front_, d);
  if (st != Status::ok) return failed(st);
  bool fold = false;
  if (opt_.avoid_folds >= 2) {
    Stc& t = fold_raw_;
    if (fold_base_steps_ != steps_ + 1) {  // folds of the current state, once per step
      st = fold_trace_step(fold_base_, front_, out_, op.kind, d);
      if (st != Status::ok) return failed(st);
      fold_base_steps_ = steps_ + 1;
    }
    if (!t.hex_nodes.copy_from(out_.hex_nodes) || !t.hex_flags.copy_from(out_.hex_flags) ||
        !t.hex_block.copy_from(out_.hex_block) || !t.link.copy_from(out_.link) ||
        !t.quad_link.copy_from(out_.quad_link))
      return oom();
    st = fold_front_.apply(op, &t, d);
    if (st != Status::ok) return failed(st);
    fold_after_.last = 0;
    fold_after_.last_hexes = 0;
    fold_after_.log.clear();
    st = fold_trace_step(fold_after_, fold_front_, t, op.kind, d);
    if (st != Status::ok) return failed(st);
    fold = fold_after_.last > fold_base_.last;
  } else {
    st = fold_front_.apply(op, nullptr, d);
    if (st != Status::ok) return failed(st);
    for (NodeId v : fold_front_.touched()) {
      const NodeId r = fold_front_.find(v);
      if (fold_front_.valence(r) == 2 && !(r.idx() < front_.num_nodes() && front_.valence(r) == 2)) {
        fold = true;
        break;
      }
    }
  }
  fold_front_.touched().clear();
  if (fold) ++rep_.fold_refusals;
  *fold_out = fold;
  return Status::ok;
}

// Re-evaluates the nodes an operation touched and their front neighbours.
Status Weaver::refresh_touched() {
  Vec<NodeId>& t = front_.touched();
  if (!queue_.grow(front_.num_nodes()) || !evald_.resize(front_.num_nodes(), 0))
    return d_.fail(Status::out_of_memory, "out of memory");
  // An epoch of its own: no node is marked yet, so each is evaluated once here (a node popped
  // and evaluated since the front last changed is evaluated again at its next pop: the same
  // candidate, as before). Nodes are marked as they are listed, each once, in the order of
  // their first mention (the touched nodes, each followed by its front neighbours).
  new_epoch();
  scratch_.clear();
  const auto list = [&](NodeId v) {
    if (evald_[v.idx()] == epoch_) return true;
    evald_[v.idx()] = epoch_;
    return scratch_.push_back(v);
  };
  for (NodeId v : t) {
    const NodeId r = front_.find(v);
    if (!list(r)) return d_.fail(Status::out_of_memory, "out of memory");
    const uint32_t d0 = front_.node_dart(r);
    if (d0 == kNoDart) continue;
    uint32_t dd = d0;
    for (uint32_t n = 0; n < 64; ++n) {
      // The other end of dd's edge, from dd's own quad (the twin runs the reverse way,
      // Front::validate): not the twin's quad, a load more.
      if (!list(front_.dart_node((dd & ~3u) | ((dd + 1) & 3))))
        return d_.fail(Status::out_of_memory, "out of memory");
      dd = front_.rotate(dd);
      if (dd == d0) break;
    }
  }
  t.clear();
  for (NodeId v : scratch_) {
    Candidate c;
    evaluate(front_, v, queue_mode_, c);
    if (!queue_.set(v.idx(), c.op.kind == OpKind::none ? -1 : c.score, c.op))
      return d_.fail(Status::out_of_memory, "out of memory");
  }
  return shortcut_check_.passed ? shortcut_failure() : Status::ok;
}

// The signed volume of hex h at the front's node positions: the triple product of its mean edge
// along each local axis (corner pairs from the hex table).
double Weaver::hex_signed_volume(uint32_t h) const { return front_.hex_volume(h); }

// Sum of the signed volumes of the current front's hexes.
double Weaver::hex_volume() const {
  double vol = 0;
  for (uint32_t h = front_.first_hex(); h < out_.hex_nodes.size(); ++h) vol += hex_signed_volume(h);
  return vol;
}

// STC_WEAVE_TRACE: a small stuck front: its Euler characteristic (2 per sphere-like
// component), the valences of its nodes, and what refuses each kind of operation on it.
void Weaver::trace_front() const {
  const Front& f = front_;
  size_t nq = 0, darts = 0, nv = 0, bad_twin = 0;
  uint32_t val_hist[8] = {};
  for (uint32_t q = 0; q < f.num_quad_slots(); ++q) {
    if (!f.quad_alive(q)) continue;
    ++nq;
    for (uint32_t i = 0; i < 4; ++i) {
      const uint32_t d = 4 * q + i, t = f.twin(d);
      ++darts;
      if (t == kNoDart || f.twin(t) != d || f.dart_node(t) != f.dart_node((d & ~3u) | ((d + 1) & 3)))
        ++bad_twin;
      const NodeId v = f.quad(q).n[i];
      if (f.node_dart(v) == d) {
        ++nv;
        const uint32_t val = f.valence(v);
        val_hist[val < 7 ? val : 7]++;
      }
    }
  }
  const long euler = long(nv) - long(darts / 2) + long(nq);
  fprintf(stderr, "stuck front: %zu quads, %zu nodes, %zu edges, Euler %ld, %zu bad twins, components of quad %u: %u; valence 2..7+:",
          nq, nv, darts / 2, euler, bad_twin, f.any_live_quad(),
          f.component_size(f.any_live_quad(), 1u << 20));
  for (int k = 2; k < 8; ++k) fprintf(stderr, " %u", val_hist[k]);
  fprintf(stderr, "\n");
  static const OpKind kinds[] = {OpKind::glue,  OpKind::close5, OpKind::cap,   OpKind::ring,
                                 OpKind::cross, OpKind::strip,  OpKind::blind, OpKind::pillow,
                                 OpKind::wedge_glue};
  for (OpKind k : kinds) {
    uint32_t by[16] = {};
    for (uint32_t q = 0; q < f.num_quad_slots(); ++q) {
      if (!f.quad_alive(q)) continue;
      for (uint32_t i = 0; i < 4; ++i) by[int(f.check(Op{k, 4 * q + i}).refusal) & 15]++;
    }
    fprintf(stderr, "  %s:", op_name(k));
    for (int r = 0; r < 11; ++r)
      if (by[r]) fprintf(stderr, " %s %u", refusal_name(Refusal(r)), by[r]);
    fprintf(stderr, "\n");
  }
  fprintf(stderr, "  layer: %s\n", refusal_name(f.check(Op{OpKind::layer, kNoDart}).refusal));
}

// STC_WEAVE_TRACE: where the front is, from the positions it gives its nodes: the volume of the
// way's hexes (each from the mean edge vectors of its corners) against the enclosed volume,
// the hexes of no positive volume, and the front corners outside the surface's bounding box.
void Weaver::trace_geometry(uint32_t c) const {
  const SurfaceComponent& comp = info_.comps[c];
  double vol = 0;
  size_t flat = 0, outside = 0, corners = 0, outside_s = 0;
  for (uint32_t h = front_.first_hex(); h < out_.hex_nodes.size(); ++h) {
    const double v = hex_signed_volume(h);
    vol += v;
    flat += v <= 0;
  }
  for (uint32_t q = 0; q < front_.num_quad_slots(); ++q) {
    if (!front_.quad_alive(q)) continue;
    for (int i = 0; i < 4; ++i, ++corners) {
      const Vec3 a = front_.xyz(front_.quad(q).n[i]);
      outside += a.x < comp.lo.x || a.y < comp.lo.y || a.z < comp.lo.z || a.x > comp.hi.x ||
                 a.y > comp.hi.y || a.z > comp.hi.z;
      if (!inside_test_.empty() && front_.quad(q).n[i].idx() >= m_.xyz.size())
        outside_s += !inside_test_.inside(a);
    }
  }
  fprintf(stderr, "; hex volume %.3g of %.3g (%zu not positive), front corners outside the box %zu (surface %zu) of %zu; placed flat %u, relax moves %u\n",
          vol, comp.volume, flat, outside, outside_s, corners, front_.stats().flat_hexes, front_.stats().relaxed);
}

size_t Weaver::front_corners_outside() const {
  size_t n = 0;
  for (uint32_t q = 0; q < front_.num_quad_slots(); ++q) {
    if (!front_.quad_alive(q)) continue;
    for (int i = 0; i < 4; ++i) {
      const NodeId v = front_.quad(q).n[i];
      // Input nodes lie on the surface, where the test may go either way: not counted.
      if (front_.node_dart(v) == 4 * q + uint32_t(i) && v.idx() >= m_.xyz.size())
        n += !inside_test_.inside(front_.xyz(v));
    }
  }
  return n;
}

Status Weaver::stuck_failure(uint32_t c) {
  // Name the front: its size and a few whiskers with what they start from.
  char buf[600];
  size_t n = 0;
  int shown = 0;
  for (uint32_t q = 0; q < front_.num_quad_slots() && shown < 6; ++q) {
    if (!front_.quad_alive(q)) continue;
    const FrontQuad& fq = front_.quad(q);
    const int w = snprintf(buf + n, sizeof buf - n, "%s quad (%u %u %u %u) on %s %u", shown ? "," : "",
                           fq.n[0].idx() + 1, fq.n[1].idx() + 1, fq.n[2].idx() + 1,
                           fq.n[3].idx() + 1, fq.back.is_quad() ? "surface quad" : "hex",
                           fq.back.is_quad() ? fq.back.quad().idx() + 1
                                             : hex_of(fq.back.half_face()).idx() + 1);
    if (w < 0 || size_t(w) >= sizeof buf - n) break;
    n += size_t(w);
    ++shown;
  }
  return d_.fail(Status::weave_failed,
                 "volume %u: the front is stuck with %zu whiskers left after %zu hexes (no valid "
                 "operation):%s",
                 c + 1, front_.num_front_quads(), out_.hex_nodes.size(), buf);
}

Status Weaver::label_components(uint32_t* ncomps) {
  const auto oom = [this] { return d_.fail(Status::out_of_memory, "out of memory"); };
  const uint32_t n = static_cast<uint32_t>(front_.num_quad_slots());
  *ncomps = 0;
  if (!comp_label_.assign(n, kNone)) return oom();
  uint32_t comps = 0;
  for (uint32_t q0 = 0; q0 < n; ++q0) {
    if (!front_.quad_alive(q0) || comp_label_[q0] != kNone) continue;
    comp_queue_.clear();
    if (!comp_queue_.push_back(q0)) return oom();
    comp_label_[q0] = comps;
    for (size_t h = 0; h < comp_queue_.size(); ++h) {
      const FrontQuad& f = front_.quad(comp_queue_[h]);
      for (int i = 0; i < 4; ++i) {
        const uint32_t t = f.twin[i] >> 2;
        if (t < n && comp_label_[t] == kNone) {
          comp_label_[t] = comps;
          if (!comp_queue_.push_back(t)) return oom();
        }
      }
    }
    ++comps;
  }
  *ncomps = comps;
  return Status::ok;
}

Status Weaver::search_components(bool* progress) {
  *progress = false;
  uint32_t comps = 0;
  STC_TRY(label_components(&comps));
  if (comps < 2) return Status::ok;
  const uint32_t n = static_cast<uint32_t>(front_.num_quad_slots());
  for (uint32_t k = 0; k < comps && !*progress; ++k) {
    if (!frozen_mask_.assign(n, 0)) return d_.fail(Status::out_of_memory, "out of memory");
    uint32_t size = 0;
    for (uint32_t q = 0; q < n; ++q) {
      if (comp_label_[q] == kNone) continue;
      frozen_mask_[q] = comp_label_[q] != k;
      size += comp_label_[q] == k;
    }
    search_frozen_ = &frozen_mask_;
    bool found = false, partial = false;
    Status st = search_close(false, &found, true);
    if (found && search_.best_rank > 0) found = false;
    // With wedges whatever its size: on sphere_fine only the search with wedges shrank a
    // component of 180 quads (without them the fill way stopped there and failed).
    if (st == Status::ok && !found && opt_.allow_wedges) {
      st = search_close(true, &found, true);
      if (found && search_.best_rank > 0) found = false;
    }
    if (st == Status::ok && !found) st = search_.partial_path(plan_, &partial, d_);
    search_frozen_ = nullptr;
    STC_TRY(st);
    if (knobs().trace)
      fprintf(stderr, "component %u of %u (%u quads): %s\n", k + 1, comps, size,
              found ? "closed" : partial ? "smaller" : "stuck");
    if (!found && !partial) continue;
    for (const Op& o : plan_) STC_TRY(step(o));
    STC_TRY(refresh_touched());
    *progress = true;
  }
  return Status::ok;
}

Status Weaver::search_close(bool wedges, bool* found, bool lazy) {
  FrontSearch::Limits lim;
  // The wedge-free pass gets a tenth of the budget: it rarely closes an irregular front that
  // the greedy left, and the pass with wedges usually closes it within a few hundred states.
  lim.budget = wedges ? opt_.search_states : opt_.search_states / 10;
  if (rep_.search_states >= state_cap_)
    lim.budget = 0;
  else if (state_cap_ - rep_.search_states < lim.budget)
    lim.budget = uint32_t(state_cap_ - rep_.search_states);
  lim.max_front = static_cast<uint32_t>(front_.num_front_quads()) * 2 + 16;
  lim.wedges = wedges;
  lim.lazy = lazy;
  if (fill_way_) lim.wedge_cost = kFillWedgeCost;
  lim.frozen = search_frozen_;
  lim.partial_val2 = fill_way_;
  lim.prune_dead = fill_way_;
  size_t expanded = 0;
  lim.limit = &limit_;
  search_.judge = ClosingJudge{};
  if (search_frozen_) {
    // A component's closing leaves the others: rated only for the faces it makes (one on a
    // third hex side: wedge joins of a small component next to the rest of the mesh made them).
    search_.judge.rate = comp_rate_cb;
    search_.judge.user = this;
    search_.judge.accept_rank = 0;
    search_.judge.more_states = lim.budget / 10;
  } else if (opt_.resolve) {
    search_.judge.rate = rate_cb;
    search_.judge.user = this;
    search_.judge.accept_rank = 1;
    search_.judge.more_states = lim.budget / 10;
  } else {
    // Without trials the first valid closing is taken.
    search_.judge.rate = rate_cb;
    search_.judge.user = this;
    search_.judge.accept_rank = 0;
    search_.judge.more_states = lim.budget / 10;
  }
  const auto t_search = std::chrono::steady_clock::now();
  STC_TRY(search_.run(front_, lim, plan_, found, &expanded, d_));
  // A closing found before the deadline is kept (the first one is what the weave gives
  // without testing closings).
  if (search_.timed_out && !*found) return time_limit();
  rep_.searches++;
  rep_.search_states += expanded;
  if (opt_.resolve && wedges && !lazy && *found && search_.best_rank > good_rank() &&
      trials_left_ > 0 && !search_.timed_out) {
    // Wedges that do not resolve: the search again with wedges priced higher, which reaches
    // other closings (more hexes, fewer or other wedges) first; its closing is taken only when
    // its wedges resolve. Only for the search from the surface of a small volume (not lazy):
    // on the stuck fronts of large volumes a second search costs more than a weave.
    STC_TRY(search_again(lim, kRetryWedgeCost, false));
  }
  if (opt_.resolve && wedges && !lazy && *found && search_.best_rank > good_rank() &&
      !search_.timed_out) {
    // Still none that resolves: the search from a layer on the front (kLayerTrials), at the
    // usual wedge price, with room for the layer's front, ending at the first closing whose
    // wedges resolve.
    if (trials_left_ < kLayerTrials) trials_left_ = kLayerTrials;
    if (trial_hexes_left_ < kLayerTrialHexes) trial_hexes_left_ = kLayerTrialHexes;
    lim.max_front += static_cast<uint32_t>(front_.num_front_quads());
    search_.judge.accept_rank = good_rank();
    search_.judge.more_states = lim.budget / 2;
    STC_TRY(search_again(lim, FrontSearch::Limits{}.wedge_cost, true));
  }
  if (knobs().trace) {
    fprintf(stderr, "search (wedges %d, lazy %d) front %zu: %s after %zu states, %.2f s:", wedges,
            int(lim.lazy), front_.num_front_quads(), *found ? "found" : "not found", expanded,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t_search).count());
    if (*found)
      for (const Op& o : plan_) fprintf(stderr, " %s", op_name(o.kind));
    fprintf(stderr, " (rank %d)\n", search_.best_rank);
  }
  return Status::ok;
}

// One more search from the surface of a small volume whose closing (in plan_, rank 3) does not
// resolve: with wedges at `wedge_cost` (and from a layer on the front when `layered`). Its
// closing replaces plan_ only when its wedges resolve.
Status Weaver::search_again(FrontSearch::Limits lim, float wedge_cost, bool layered) {
  if (!first_plan_.copy_from(plan_)) return d_.fail(Status::out_of_memory, "out of memory");
  const int first_rank = search_.best_rank;
  lim.wedge_cost = wedge_cost;
  lim.root_layer = layered;
  bool again = false;
  size_t expanded = 0;
  STC_TRY(search_.run(front_, lim, plan_, &again, &expanded, d_));
  rep_.searches++;
  rep_.search_states += expanded;
  if (knobs().trace)
    fprintf(stderr, "search again (wedge cost %g%s): %s after %zu states (rank %d)\n",
            double(wedge_cost), layered ? ", from a layer" : "", again ? "found" : "not found",
            expanded, search_.best_rank);
  if (!again || search_.best_rank >= first_rank) {
    plan_.swap(first_plan_);
    search_.best_rank = first_rank;
  }
  if (search_.timed_out && !again) return time_limit();
  return Status::ok;
}

Status Weaver::rate_component(const Vec<Op>& path, int* rank, bool* stop) {
  *stop = false;
  *rank = 3;
  Diag d;
  if (trial_front_.copy_from(front_, d) != Status::ok)
    return d_.fail(Status::out_of_memory, "out of memory checking a closing");
  for (const Op& o : path) {
    const Status st = trial_front_.apply(o, nullptr, d);
    if (st == Status::out_of_memory) return d_.fail(st, "out of memory checking a closing");
    if (st != Status::ok) return Status::ok;
  }
  trial_front_.touched().clear();
  bool dup = true;
  if (!trial_front_.has_face_on_three_sides(face_keys_, &dup))
    return d_.fail(Status::out_of_memory, "out of memory checking a closing");
  if (!dup) *rank = 0;
  return Status::ok;
}

Status Weaver::rate_closing(const Vec<Op>& path, int* rank, bool* stop) {
  *stop = false;
  *rank = 0;
  bool wedges = !front_.wedges().empty();
  for (const Op& o : path)
    wedges = wedges || o.kind == OpKind::wedge_glue || o.kind == OpKind::collapse;
  // A closing without wedges is checked (strictly, as the weave's result is): the search from a
  // layer met wedge-free closings with a face digon on c3_F14_00017 in preserving mode, which
  // failed the whole weave with invalid_stc. Invalid, it rates kRankInvalid.
  if (!wedges) return check_closing(path, rank);
  // Without trials left (or without resolution) the closing is only checked: the first valid
  // one ends the search, as the best the search can still learn of is its validity.
  const bool tries = opt_.resolve && trials_left_ > 0;
  STC_TRY(test_volume(&path, rank));
  if (!opt_.resolve && *rank == 3) *rank = 0;  // valid; the ranks of trials do not apply
  // The fill way keeps its first closing: a trial of its hundreds of hexes and tens of wedges
  // costs seconds, and its search's later closings are the same volume but for a few hexes
  // (sphere_fine: two more trials of 947 hexes, 36 wedges, none resolving, the first kept).
  if (!tries || fill_way_) *stop = true;
  return Status::ok;
}

// Rank 0 when the wedge-free volume closed by front_ and out_ after `path` passes the strict
// check, else kRankInvalid. Only running out of memory is an error.
Status Weaver::check_closing(const Vec<Op>& path, int* rank) {
  *rank = kRankInvalid;
  Diag d;
  if (!trial_raw_.hex_nodes.copy_from(out_.hex_nodes) ||
      !trial_raw_.hex_flags.copy_from(out_.hex_flags) ||
      !trial_raw_.hex_block.copy_from(out_.hex_block) || !trial_raw_.link.copy_from(out_.link) ||
      !trial_raw_.quad_link.copy_from(out_.quad_link))
    return d_.fail(Status::out_of_memory, "out of memory checking a closing");
  if (trial_front_.copy_from(front_, d) != Status::ok)
    return d_.fail(Status::out_of_memory, "out of memory checking a closing");
  for (const Op& o : path) {
    const Status st = trial_front_.apply(o, &trial_raw_, d);
    if (st == Status::out_of_memory) return d_.fail(st, "out of memory checking a closing");
    if (st != Status::ok) return Status::ok;
  }
  trial_front_.touched().clear();
  if (trial_front_.num_front_quads() != 0 || !trial_front_.wedges().empty()) return Status::ok;
  STC_TRY(extract_volume(trial_front_, trial_raw_));
  Status st = build_wedge_dual(trial_, d);
  if (st == Status::ok) st = check_stc(trial_, kCheckStrict, d);
  if (st == Status::out_of_memory)
    return d_.fail(st, "out of memory checking a closing: %s", d.message());
  if (knobs().trace && st != Status::ok)
    fprintf(stderr, "closing of volume %u without wedges is invalid: %s\n", cur_comp_ + 1,
            d.message());
  if (st == Status::ok) {
    *rank = 0;
  } else {
    invalid_d_ = d;
    rep_.closings_invalid++;
  }
  return Status::ok;
}

// Rates the volume closed by front_ and out_ after `path` (null: front_ is closed already):
// 0 without wedges, 1 when resolve_wedges succeeds leaving the surface as it is, 2 when it
// succeeds changing it (with preserve_surface: when it fails only because the surface would
// change), 3 otherwise (also when no trial is left or without resolution), kRankInvalid when
// the path does not close the front or its STC breaks an invariant (invalid_d_ says which).
// A trial that fails is a rank; only running out of memory is an error.
Status Weaver::test_volume(const Vec<Op>* path, int* rank) {
  *rank = kRankInvalid;
  Diag d;
  const Front* closed = &front_;
  const Stc* src = &out_;
  if (path && !path->empty()) {
    if (!trial_raw_.hex_nodes.copy_from(out_.hex_nodes) ||
        !trial_raw_.hex_flags.copy_from(out_.hex_flags) ||
        !trial_raw_.hex_block.copy_from(out_.hex_block) || !trial_raw_.link.copy_from(out_.link) ||
        !trial_raw_.quad_link.copy_from(out_.quad_link))
      return d_.fail(Status::out_of_memory, "out of memory testing a closing");
    if (trial_front_.copy_from(front_, d) != Status::ok)
      return d_.fail(Status::out_of_memory, "out of memory testing a closing");
    for (const Op& o : *path) {
      const Status st = trial_front_.apply(o, &trial_raw_, d);
      if (st == Status::out_of_memory) return d_.fail(st, "out of memory testing a closing");
      if (st != Status::ok) {
        invalid_d_ = d;
        return Status::ok;
      }
    }
    trial_front_.touched().clear();
    closed = &trial_front_;
    src = &trial_raw_;
  }
  if (closed->num_front_quads() != 0) {
    invalid_d_.fail(Status::weave_failed, "the path leaves %zu front quads",
                    closed->num_front_quads());
    return Status::ok;
  }
  if (closed->wedges().empty()) {
    *rank = 0;
    return Status::ok;
  }
  STC_TRY(extract_volume(*closed, *src));
  // Closings from one state by equivalent last operations give the same volume: it is rated
  // once (the hash is of the hexes' sorted corners, independent of the hexes' order).
  uint64_t key = 0;
  for (HexId h : trial_.hex_nodes.ids()) {
    uint32_t c[8];
    for (int k = 0; k < 8; ++k) c[k] = trial_.hex_nodes[h].n[k].idx();
    std::sort(c, c + 8);
    uint64_t x = 0x9e3779b97f4a7c15ull;
    for (uint32_t v : c) x = (x ^ v) * 0x100000001b3ull;
    key += x ^ (x >> 29);
  }
  for (size_t k = 0; k < rated_.size(); k += 2)
    if (rated_[k] == key) {
      *rank = int(rated_[k + 1]);
      return Status::ok;
    }
  // Checked whatever the trial budget: a closing breaking an invariant is never kept.
  Status st = build_wedge_dual(trial_, d);
  if (st == Status::ok) st = check_wedge_state(trial_, d);
  if (st == Status::out_of_memory)
    return d_.fail(st, "out of memory testing a closing: %s", d.message());
  if (st != Status::ok) {
    if (knobs().trace)
      fprintf(stderr, "closing of volume %u with %zu wedges is invalid: %s\n", cur_comp_ + 1,
              closed->wedges().size(), d.message());
    invalid_d_ = d;
    rep_.closings_invalid++;
    if (!rated_.push_back(key) || !rated_.push_back(uint64_t(kRankInvalid)))
      return d_.fail(Status::out_of_memory, "out of memory testing a closing");
    return Status::ok;
  }
  *rank = 3;
  if (!opt_.resolve || trials_left_ == 0) return Status::ok;
  // Past the volume's budget of trial hexes no closing is tested any more.
  if (trial_.hex_nodes.size() > trial_hexes_left_) {
    trials_left_ = 0;
    return Status::ok;
  }
  trial_hexes_left_ -= static_cast<uint32_t>(trial_.hex_nodes.size());
  --trials_left_;
  rep_.closings_tested++;
  const auto t_trial = std::chrono::steady_clock::now();
  ResolutionReport rr(alloc_);
  const bool ro_preserve = opt_.resolve->preserve_surface;
  {
    ResolveOptions ro = *opt_.resolve;
    ro.wedge.on_step = nullptr;  // the host observes the real resolution, not the trials
    ro.wedge.user = nullptr;
    st = resolve_wedges(trial_, ro, rr, d);
  }
  if (st == Status::out_of_memory)
    return d_.fail(st, "out of memory testing a closing: %s", d.message());
  if (knobs().trace)
    fprintf(stderr, "closing of volume %u with %zu wedges (%.3f s): %s%s\n", cur_comp_ + 1,
            closed->wedges().size(), elapsed(t_trial),
            st == Status::ok ? "resolves" : "does not resolve: ",
            st == Status::ok ? (rr.changes.empty() ? " (surface kept)" : " (surface changed)")
                             : d.message());
  if (st == Status::ok) {
    rep_.closings_resolved++;
    *rank = rr.changes.empty() ? 1 : 2;
  } else if (ro_preserve && st == Status::unsupported && rr.quads_removed + rr.quads_added > 0) {
    // The surface must be preserved and the wedges resolve, but only changing it: better than
    // wedges that do not resolve at all (the final pass then fails naming the preserved
    // surface, and the restore may succeed on a neighbouring closing).
    *rank = 2;
  }
  if (!rated_.push_back(key) || !rated_.push_back(uint64_t(*rank)))
    return d_.fail(Status::out_of_memory, "out of memory testing a closing");
  return Status::ok;
}

// trial_ := the volume of front f (closed) with its hexes in src, as finish() would number it
// were it the only volume: the volume's surface nodes in input order, then interior nodes in
// order of first use; its surface quads in input order; its hexes from 0.
Status Weaver::extract_volume(const Front& f, const Stc& src) {
  const SurfaceComponent& comp = info_.comps[cur_comp_];
  const uint32_t ns = static_cast<uint32_t>(m_.xyz.size());
  const uint32_t nq = static_cast<uint32_t>(m_.quads.size());
  const uint32_t h0 = f.first_hex();
  const uint32_t nh = static_cast<uint32_t>(src.hex_nodes.size()) - h0;
  const auto oom = [this] {
    return d_.fail(Status::out_of_memory, "out of memory testing a closing");
  };
  if (!trial_map_.assign(f.num_nodes(), kNone) || !trial_qmap_.assign(nq, kNone)) return oom();
  for (uint32_t k = 0; k < comp.count; ++k) {
    const uint32_t q = info_.comp_quads[comp.first + k];
    trial_qmap_[q] = 0;
    for (int i = 0; i < 4; ++i) trial_map_[m_.quads[QuadId(q)].n[i].idx()] = 0;
  }
  Stc& t = trial_;
  t.node_xyz.clear();
  t.hex_nodes.clear();
  t.hex_flags.clear();
  t.hex_block.clear();
  t.link.clear();
  t.quad_nodes.clear();
  t.quad_link.clear();
  t.dual_valid = false;
  uint32_t next = 0;
  for (uint32_t v = 0; v < ns; ++v)
    if (trial_map_[v] == 0) {
      trial_map_[v] = next++;
      if (!t.node_xyz.push_back(m_.xyz[NodeId(v)])) return oom();
    }
  const auto root = [&](uint32_t x) {
    while (x >= ns && f.nodes()[NodeId(x)].parent != x) x = f.nodes()[NodeId(x)].parent;
    return x;
  };
  uint32_t nql = 0;
  for (uint32_t q = 0; q < nq; ++q) {
    if (trial_qmap_[q] == kNone) continue;
    trial_qmap_[q] = nql++;
    Quad4 lq = m_.quads[QuadId(q)];
    for (NodeId& n : lq.n) n = NodeId(trial_map_[n.idx()]);
    const HalfFaceId hf = src.quad_link[QuadId(q)];
    if (!t.quad_nodes.push_back(lq) ||
        !t.quad_link.push_back(hf.valid() ? HalfFaceId(hf.idx() - 6 * h0) : HalfFaceId()))
      return oom();
  }
  for (uint32_t h = h0; h < h0 + nh; ++h) {
    Hex8 hx = src.hex_nodes[HexId(h)];
    for (NodeId& n : hx.n) {
      const uint32_t r = root(n.idx());
      if (trial_map_[r] == kNone) {
        trial_map_[r] = next++;
        if (!t.node_xyz.push_back(f.positions()[NodeId(r)])) return oom();
      }
      n = NodeId(trial_map_[r]);
    }
    if (!t.hex_nodes.push_back(hx) || !t.hex_flags.push_back(src.hex_flags[HexId(h)]) ||
        !t.hex_block.push_back(src.hex_block[HexId(h)]))
      return oom();
    for (uint32_t k = 0; k < 6; ++k) {
      const Link l = src.link[HalfFaceId(6 * h + k)];
      Link m = l;
      if (l.is_quad()) m = Link::to(QuadId(trial_qmap_[l.quad().idx()]));
      else if (!l.is_open()) m = Link::to(HalfFaceId(l.half_face().idx() - 6 * h0));
      if (!t.link.push_back(m)) return oom();
    }
  }
  return Status::ok;
}

// Keeps the volume just closed (front_ and its hexes from h0 in out_) aside while another way
// is tried; restore_volume puts it back in place of that way's.
Status Weaver::save_volume(uint32_t c, uint32_t h0) {
  const SurfaceComponent& comp = info_.comps[c];
  const size_t nh = out_.hex_nodes.size() - h0;
  STC_TRY(saved_front_.copy_from(front_, d_));
  saved_hexes_.clear();
  saved_flags_.clear();
  saved_blocks_.clear();
  saved_links_.clear();
  saved_quad_links_.clear();
  if (!saved_hexes_.append(&out_.hex_nodes[HexId(h0)], nh) ||
      !saved_flags_.append(&out_.hex_flags[HexId(h0)], nh) ||
      !saved_blocks_.append(&out_.hex_block[HexId(h0)], nh) ||
      !saved_links_.append(&out_.link[HalfFaceId(6 * h0)], 6 * nh))
    return d_.fail(Status::out_of_memory, "out of memory");
  for (uint32_t k = 0; k < comp.count; ++k)
    if (!saved_quad_links_.push_back(out_.quad_link[QuadId(info_.comp_quads[comp.first + k])]))
      return d_.fail(Status::out_of_memory, "out of memory");
  return Status::ok;
}

Status Weaver::restore_volume(uint32_t c, uint32_t h0) {
  const SurfaceComponent& comp = info_.comps[c];
  STC_TRY(drop_volume(c, h0));
  STC_TRY(front_.copy_from(saved_front_, d_));
  new_epoch();
  const size_t nh = saved_hexes_.size();
  if (!out_.hex_nodes.resize(h0 + nh) || !out_.hex_flags.resize(h0 + nh) ||
      !out_.hex_block.resize(h0 + nh) || !out_.link.resize(6 * (h0 + nh)))
    return d_.fail(Status::out_of_memory, "out of memory");
  for (size_t k = 0; k < nh; ++k) {
    out_.hex_nodes[HexId(uint32_t(h0 + k))] = saved_hexes_[k];
    out_.hex_flags[HexId(uint32_t(h0 + k))] = saved_flags_[k];
    out_.hex_block[HexId(uint32_t(h0 + k))] = saved_blocks_[k];
  }
  for (size_t k = 0; k < 6 * nh; ++k) out_.link[HalfFaceId(uint32_t(6 * h0 + k))] = saved_links_[k];
  for (uint32_t k = 0; k < comp.count; ++k)
    out_.quad_link[QuadId(info_.comp_quads[comp.first + k])] = saved_quad_links_[k];
  return Status::ok;
}

// Drops the volume's hexes (the last ones, from h0) and its surface quads' links.
Status Weaver::drop_volume(uint32_t c, size_t h0) {
  const SurfaceComponent& comp = info_.comps[c];
  if (!out_.hex_nodes.resize(h0) || !out_.hex_flags.resize(h0) || !out_.hex_block.resize(h0) ||
      !out_.link.resize(h0 * 6))
    return d_.fail(Status::out_of_memory, "out of memory");
  for (uint32_t k = 0; k < comp.count; ++k)
    out_.quad_link[QuadId(info_.comp_quads[comp.first + k])] = HalfFaceId();
  return Status::ok;
}

Status Weaver::weave_volume(uint32_t c) {
  const uint32_t first_new = kept_nodes_;
  const uint32_t h0 = static_cast<uint32_t>(out_.hex_nodes.size());
  const uint64_t s0 = steps_;
  const SurfaceComponent& comp = info_.comps[c];
  cur_comp_ = c;
  trials_left_ = opt_.resolve ? opt_.resolve_trials : 0;
  trial_hexes_left_ = opt_.resolve_trial_hexes;
  rated_.clear();
  // Each way of weaving gets a bound on operations (a few per estimated hex and surface quad):
  // past it, or stuck, the volume's hexes are dropped and the next way starts from the surface.
  // The bound counts operations, not time: the result does not depend on the machine.
  const uint64_t bound = uint64_t(2.0 * (est_[c] + comp.count)) + 4096;
  // With closings tested, a way whose wedges do not resolve is kept aside while the next ways
  // are tried, and the best (the first among equals) is kept. Wedges that resolve changing the
  // surface end the ways: a way costs a whole weave of the volume, and the searches within a
  // way already look for a closing that keeps the surface.
  // A later way may spend as many search states as the way kept aside did.
  int kept = -1;
  int rank = 0;
  bool fill_tried = false;
  uint64_t kept_states = 0;
  state_cap_ = ~uint64_t(0);
  for (int t = 0;; ++t) {
    const bool last = t + 1 == kNumTunings;
    const uint64_t states0 = rep_.search_states;
    if (kept >= 0) state_cap_ = states0 + kept_states;
    Status st = grow_volume(c, kTunings[t], last && kept < 0 ? ~uint64_t(0) : steps_ + bound);
    if (st == Status::ok) {
      rank = 0;
      if (!front_.wedges().empty()) {
        rank = 3;
        if (closed_rank_ >= 0) {
          rank = closed_rank_;
        } else {
          STC_TRY(test_volume(nullptr, &rank));  // checked at least, tried when trials are left
        }
      }
      // A way whose closing breaks an invariant failed: it is never kept.
      if (rank >= kRankInvalid)
        st = d_.fail(Status::weave_failed, "volume %u: way %d closed it with an invalid STC: %s",
                     c + 1, t, invalid_d_.message());
    }
    if (st == Status::ok) {
      if (!opt_.resolve || rank <= good_rank()) break;  // better than a closing kept aside
      if (kept < 0 && comp.count > opt_.resolve_ways_max_quads) break;
      // Wedges that do not resolve. A volume the search from the surface closed is closed by
      // the same search in every way (the ways differ in the greedy's choices only): the later
      // ways would repeat it.
      if (kept < 0 && (last || closed_by_start_)) break;
      if (kept >= 0 && last) {
        if (rank >= kept) {
          STC_TRY(restore_volume(c, h0));  // the first among equals
          rank = kept;
        }
        break;
      }
      if (kept < 0 || rank < kept) {
        // In preserving mode a later way may do better than the one kept (rank 2, wedges that
        // resolve changing the surface, over 3): it is kept instead.
        STC_TRY(save_volume(c, h0));
        if (kept < 0) kept_states = rep_.search_states - states0;
        kept = rank;
      }
      if (knobs().trace)
        fprintf(stderr, "volume %u, way %d closed with rank %d: trying the next way\n", c + 1, t,
                rank);
    } else {
      if (st != Status::weave_failed && st != Status::limit_exceeded) return st;
      if (kept >= 0 && (last || st != Status::weave_failed)) {
        // Past the ways that closed: the best closing found stands.
        d_.clear();
        STC_TRY(restore_volume(c, h0));
        rank = kept;
        break;
      }
      if (kept < 0 && last && st == Status::weave_failed && !fill_tried) {
        if (knobs().trace)
          fprintf(stderr, "volume %u, way %d failed after %llu operations: %s\n", c + 1, t,
                  (unsigned long long)(steps_ - s0), d_.message());
        d_.clear();
        STC_TRY(drop_volume(c, h0));
        fill_tried = true;
        const Status sf = grow_volume(c, kFillWay, steps_ + bound);
        if (sf == Status::ok) {
          // Its closing is checked here, so that one the searches got wrong fails as the way
          // it is (weave_failed) rather than as an invalid result.
          STC_TRY(extract_volume(front_, out_));
          Diag dc;
          Status sc = build_wedge_dual(trial_, dc);  // build_dual when there is no wedge
          if (sc == Status::ok)
            sc = front_.wedges().empty() ? check_stc(trial_, kCheckStrict, dc) : check_wedge_state(trial_, dc);
          if (sc == Status::out_of_memory) return d_.fail(sc, "out of memory: %s", dc.message());
          if (sc != Status::ok)
            return d_.fail(Status::weave_failed, "volume %u: the closing of the fill way is invalid: %s",
                           c + 1, dc.message());
          rep_.fill_volumes++;
          if (knobs().trace)
            fprintf(stderr, "volume %u closed by the fill way: %zu hexes, %zu wedges, %llu operations\n",
                    c + 1, out_.hex_nodes.size() - h0, front_.wedges().size(),
                    (unsigned long long)(steps_ - s0));
          rank = 0;
          if (!front_.wedges().empty()) {
            rank = 3;
            if (closed_rank_ >= 0) rank = closed_rank_;
            else STC_TRY(test_volume(nullptr, &rank));
            if (rank >= kRankInvalid) rank = 3;  // checked above: not reached
          }
          break;
        }
        return sf;
      }
      if (kept < 0 && (last || st != Status::weave_failed)) return st;
      if (knobs().trace)
        fprintf(stderr, "volume %u, way %d failed after %llu operations: %s\n", c + 1, t,
                (unsigned long long)(steps_ - s0), d_.message());
      d_.clear();
    }
    STC_TRY(drop_volume(c, h0));
  }
  state_cap_ = ~uint64_t(0);
  rep_.closing_kinds[rank]++;
  return keep_volume(c, first_new);
}

Status Weaver::grow_volume(uint32_t c, const Tuning& tu, uint64_t step_end) {
  const SurfaceComponent& comp = info_.comps[c];
  const uint32_t first_new = kept_nodes_;
  closed_rank_ = -1;
  closed_by_start_ = false;
  front_.set_interior_slack(tu.slack);
  queue_mode_ = EvalMode{};
  queue_mode_.w_irr = tu.w_irr;
  if (opt_.check_shortcuts) queue_mode_.check = &shortcut_check_;
  STC_TRY(front_.init(m_, info_.adj.data(), info_.comp_quads.data() + comp.first, comp.count,
                      first_new, static_cast<uint32_t>(out_.hex_nodes.size()), BlockId(c), d_));
  if (!queue_.reset(front_.num_nodes())) return d_.fail(Status::out_of_memory, "out of memory");
  new_epoch();
  if (comp.count <= opt_.search_start_front && opt_.search_states) {
    // A small volume is closed by the search from the start: the greedy's choices on a tiny
    // irregular surface mostly make it harder.
    bool found = false;
    STC_TRY(search_close(false, &found));
    if (!found && opt_.allow_wedges) STC_TRY(search_close(true, &found));
    if (found)
      for (const Op& o : plan_) STC_TRY(step(o));
    if (found && opt_.resolve && front_.num_front_quads() == 0) {
      closed_rank_ = search_.best_rank;
      closed_by_start_ = true;
    }
    front_.touched().clear();
  }
  for (uint32_t k = 0; k < comp.count; ++k)
    for (int i = 0; i < 4; ++i)
      if (!front_.touched().push_back(m_.quads[QuadId(info_.comp_quads[comp.first + k])].n[i]))
        return d_.fail(Status::out_of_memory, "out of memory");
  STC_TRY(refresh_touched());
  int searches_left = 8;
  int layers_left = tu.layers;
  // A front that grows past this has met no closing: no more placements that grow it.
  const size_t growth_cap = (comp.count > 64 ? comp.count : 64) * 3 / 2;
  // A way that has made this many hexes has left the volume: its hexes hold the enclosed volume
  // already (bentrod_coarse: at about 250 of its estimated 281 hexes), and the front, about as
  // large as the surface, goes on outside it (half of its corners outside the surface's
  // bounding box 1000 operations later), where no closing was ever seen. Closed volumes stay
  // below the estimate plus the surface quads (cube_coarse 217 of 238, sphere_coarse 943 of
  // 1018); four times that, plus a margin for tiny volumes, ends the way.
  const size_t hex_cap = static_cast<size_t>(4.0 * (est_[c] + comp.count)) + 1024;
  const size_t hexes0 = out_.hex_nodes.size();
  bool fill_pending = tu.fill_search;
  bool filling = false;
  fill_way_ = tu.fill_search;
  uint32_t fill_searches = kFillSearches;
  const uint64_t way_steps0 = steps_;
  bool flat_seen = false;  // the fill way placed a hex flat at the front's positions
  // Only on a volume whose front may still be above kFillMaxFront at the fill (the only one whose
  // fill then runs no search): on bentrod_coarse (306 quads) the checks gave 18 wedges instead
  // of 12 at 2.3x the CPU.
  const bool measure_flat = tu.fill_search && comp.count > kFillMaxFront;
  // WeaveOptions::inside_checks: the same volume measured from the fill way's first placement,
  // outside placements priced too. The trace counts the front's corners outside the surface.
  const bool inside_checks = measure_flat && opt_.inside_checks;
  if (inside_checks || knobs().trace)
    STC_TRY(inside_test_.build(m_, info_.comp_quads.data() + comp.first, comp.count, d_));
  if (knobs().trace) {
    for (int k = 0; k < kOpKinds; ++k) trace_made_[k] = trace_out_[k] = 0;
    trace_first_out_ = 0;
  }
  if (inside_checks) {
    front_.set_inside(&inside_test_);
    front_.set_geometry_checks(true);
    new_epoch();
  }
  while (front_.num_front_quads() > 0) {
    if (steps_ > step_end)
      return d_.fail(Status::weave_failed,
                     "volume %u: no closing within %llu operations (%zu front quads left)", c + 1,
                     (unsigned long long)step_end, front_.num_front_quads());
    if (out_.hex_nodes.size() - hexes0 > hex_cap)
      return d_.fail(Status::weave_failed,
                     "volume %u: no closing within %zu hexes, four times the volume's estimate "
                     "(%.0f) and surface quads (%zu front quads left)",
                     c + 1, hex_cap, est_[c], front_.num_front_quads());
    const bool growth_ok = front_.num_front_quads() < growth_cap;
    if (growth_ok != queue_mode_.allow_growth) {
      queue_mode_.allow_growth = growth_ok;
      new_epoch();
    }
    uint32_t v;
    Op op;
    bool have = false;
    while (queue_.pop(&v, &op)) {
      // Entries are refreshed after every operation; a node queued before the last change of
      // the front or mode is evaluated again: its best operation is applied when it still has
      // the score it was queued with, and requeued with its new score otherwise (the state
      // does not change meanwhile, so this ends).
      if (v < evald_.size() && evald_[v] == epoch_) {
        // queued in this epoch: evaluating again gives the same operation
        bool fold = false;
        if (opt_.avoid_folds) STC_TRY(makes_fold(op, &fold));
        if (fold) continue;
        have = true;
        break;
      }
      Candidate cnd;
      evaluate(front_, NodeId(v), queue_mode_, cnd);
      if (v < evald_.size()) evald_[v] = epoch_;
      if (cnd.op.kind == OpKind::none) continue;
      if (cnd.op.kind == op.kind && cnd.op.dart == op.dart) {
        bool fold = false;
        if (opt_.avoid_folds) STC_TRY(makes_fold(op, &fold));
        if (fold) continue;
        have = true;
        break;
      }
      if (!queue_.set(v, cnd.score, cnd.op)) return d_.fail(Status::out_of_memory, "out of memory");
    }
    if (!have && knobs().stop_stuck) {
      fprintf(stderr, "stuck: %zu front quads, %zu hexes\n", front_.num_front_quads(), out_.hex_nodes.size());
      return stuck_failure(c);
    }
    // kFillWay: the search once the hexes hold most of the volume, whatever the front's size,
    // and from then on at every step while it shrinks the front (fill_searches bounds it).
    bool filled = false;
    if (fill_pending && (steps_ - way_steps0) % kFillEvery == 0 &&
        front_.num_front_quads() <= growth_cap && front_.num_front_quads() <= kFillMaxFront &&
        hex_volume() >= kFillFraction * comp.volume) {
      fill_pending = false;
      filling = true;
      rep_.fill_front = front_.num_front_quads();
      rep_.fill_step = steps_;
      rep_.fill_hexes = out_.hex_nodes.size() - hexes0;
      rep_.fill_outside = inside_checks ? front_corners_outside() : 0;
      if (knobs().trace)
        fprintf(stderr, "volume %u filled at %zu hexes, front %zu: search\n", c + 1,
                out_.hex_nodes.size() - hexes0, front_.num_front_quads());
    }
    if (filling && fill_searches > 0) {
      filled = true;
      --fill_searches;
    }
    if ((!have || filled) && (filled || front_.num_front_quads() <= opt_.search_max_front) &&
        opt_.search_states && (searches_left > 0 || filled)) {
      // A small stuck front: look ahead on copies, wedge-free first.
      if (!filled) --searches_left;
      bool found = false;
      STC_TRY(search_close(false, &found, true));
      bool partial = false;
      // A larger front that the search does not close is left at the smallest front it saw
      // (without wedges first); a small one gets the full search with wedges.
      const bool stepping = front_.num_front_quads() > kStepFront;
      if (!found && stepping) STC_TRY(search_.partial_path(plan_, &partial, d_));
      // The fill way's front in several components goes to the search of each alone: the
      // search of the whole with wedges (the product of their states) did not close one there
      // (sphere_fine: 4 of 4, 20000 states each).
      uint32_t comps = 1;
      if (!found && !partial && filled && front_.num_front_quads() <= opt_.search_max_front)
        STC_TRY(label_components(&comps));
      if (!found && !partial && opt_.allow_wedges && comps < 2 &&
          front_.num_front_quads() <= opt_.search_max_front) {
        STC_TRY(search_close(true, &found, true));
        if (!found && stepping) STC_TRY(search_.partial_path(plan_, &partial, d_));
      }
      if (!found && !partial && filled) {
        bool progress = false;
        STC_TRY(search_components(&progress));
        if (progress) continue;
      }
      if (found || partial) {
        // A closing, or the way to the smallest front the search saw: search again from there.
        if (partial && !filled) ++searches_left;
        if (knobs().trace && partial)
          fprintf(stderr, "partial: %zu ops from front %zu\n", plan_.size(), front_.num_front_quads());
        for (const Op& o : plan_) STC_TRY(step(o));
        if (found && opt_.resolve && front_.num_front_quads() == 0)
          closed_rank_ = search_.best_rank;
        STC_TRY(refresh_touched());
        continue;
      }
      if (filled) {
        filling = false;
        if (knobs().trace) trace_front();
        if (knobs().trace)
          fprintf(stderr, "fill search stuck at front %zu, %zu hexes\n", front_.num_front_quads(),
                  out_.hex_nodes.size() - hexes0);
      }
    }
    if (!have && layers_left > 0 && front_.num_front_quads() > opt_.search_max_front &&
        front_.check(Op{OpKind::layer, kNoDart}).refusal == Refusal::ok) {
      --layers_left;
      op = Op{OpKind::layer, kNoDart};
      have = true;
    }
    if (!have) {
      // No ideal operation anywhere: the best valid one over the whole front.
      Candidate best;
      for (uint32_t q = 0; q < front_.num_quad_slots(); ++q) {
        if (!front_.quad_alive(q)) continue;
        for (int i = 0; i < 4; ++i) {
          const NodeId u = front_.quad(q).n[i];
          if (front_.node_dart(u) != 4 * q + uint32_t(i)) continue;  // each node once
          EvalMode full;
          full.ideal_only = false;
          full.allow_growth = growth_ok;
          full.allow_wedges = opt_.allow_wedges;
          full.w_irr = queue_mode_.w_irr;
          Candidate cnd;
          evaluate(front_, u, full, cnd);
          if (cnd.score < best.score) best = cnd;
        }
      }
      if (best.op.kind == OpKind::none) return stuck_failure(c);
      op = best.op;
    }
    const uint32_t hex_before = front_.next_hex();
    const size_t nodes_before = front_.num_nodes();
    STC_TRY(step(op));
    if (knobs().trace && !inside_test_.empty()) {
      // Where the front leaves the volume: new nodes outside the surface, per operation kind.
      uint32_t out = 0;
      for (size_t v = nodes_before; v < front_.num_nodes(); ++v)
        out += !inside_test_.inside(front_.xyz(NodeId(uint32_t(v))));
      trace_made_[int(op.kind)] += front_.num_nodes() - nodes_before;
      trace_out_[int(op.kind)] += out;
      if (out && !trace_first_out_)
        trace_first_out_ = out_.hex_nodes.size() - hexes0;
    }
    // The fill way, once it placed a flat hex: placements are measured (flat ones are not
    // ideal), and the front's positions relaxed if asked (Front::relax: its moves are in
    // touched(), re-evaluated below).
    if (measure_flat && !flat_seen)
      for (uint32_t h = hex_before; h < front_.next_hex() && !flat_seen; ++h)
        flat_seen = front_.hex_volume(h) <= 0;
    if (flat_seen) {
      if (opt_.flat_checks && !front_.geometry_checks()) {
        front_.set_geometry_checks(true);
        new_epoch();
      }
      if (opt_.relax_every && steps_ % opt_.relax_every == 0)
        STC_TRY(front_.relax(opt_.relax_passes, d_));
    }
    if (knobs().trace && steps_ % 1000 == 0)
    {
      fprintf(stderr, "step %llu: front %zu hexes %zu last %s:", (unsigned long long)steps_, front_.num_front_quads(), out_.hex_nodes.size(), op_name(op.kind));
      for (int k = 1; k < kOpKinds; ++k)
        if (front_.stats().by_kind[k]) fprintf(stderr, " %s %u", op_name(OpKind(k)), front_.stats().by_kind[k]);
      trace_geometry(c);
      fprintf(stderr, "  new nodes outside (made) by kind, first at %zu hexes:", trace_first_out_);
      for (int k = 1; k < kOpKinds; ++k)
        if (trace_made_[k]) fprintf(stderr, " %s %zu (%zu)", op_name(OpKind(k)), trace_out_[k], trace_made_[k]);
      fprintf(stderr, "\n");
      if (fill_way_) {
        uint32_t nc = 0;
        STC_TRY(label_components(&nc));
        uint32_t sz[8] = {};
        for (uint32_t q = 0; q < front_.num_quad_slots(); ++q)
          if (comp_label_[q] != kNone && comp_label_[q] < 8) sz[comp_label_[q]]++;
        fprintf(stderr, "  components %u:", nc);
        for (uint32_t k = 0; k < nc && k < 8; ++k) fprintf(stderr, " %u", sz[k]);
        fprintf(stderr, "\n");
      }
    }
    STC_TRY(refresh_touched());
  }
  return Status::ok;
}

Status Weaver::keep_volume(uint32_t c, uint32_t first_new) {
  (void)c;
  (void)first_new;
  // This volume's node merges and positions stay in front_ (the next init keeps them).
  kept_nodes_ = static_cast<uint32_t>(front_.num_nodes());
  for (const WedgeRecord& w : front_.wedges())
    if (!rep_.wedge_records.push_back(w)) return d_.fail(Status::out_of_memory, "out of memory");
  const FrontStats& st = front_.stats();
  rep_.seams += st.seams;
  rep_.merges += st.merges;
  rep_.wedges += st.wedges;
  rep_.blind_created += st.blind_chords;
  for (int k = 0; k < kOpKinds; ++k) rep_.by_kind[k] += st.by_kind[k];
  return progress(true);
}

// Resolves merged node ids in the hexes, numbers the interior nodes used in order of first
// use, and builds the dual.
Status Weaver::finish() {
  // Only the nodes' merges and positions are still needed: the rest goes before the node
  // numbering, the nodes before the dual.
  front_.release_all_but_nodes();
  const uint32_t ns = static_cast<uint32_t>(m_.xyz.size());
  const size_t nn = kept_nodes_ > ns ? kept_nodes_ : ns;
  if (front_.num_nodes() < nn && nn > ns)
    return d_.fail(Status::weave_failed, "internal: %zu nodes woven, the front holds %zu", nn,
                   front_.num_nodes());
  Vec<uint32_t> id(alloc_);
  if (!id.assign(nn, kNone)) return d_.fail(Status::out_of_memory, "out of memory");
  for (uint32_t v = 0; v < ns; ++v) id[v] = v;
  uint32_t next = ns;
  const auto root = [&](uint32_t x) {
    return x < front_.num_nodes() ? front_.find(NodeId(x)).idx() : x;
  };
  for (HexId h : out_.hex_nodes.ids())
    for (int c = 0; c < 8; ++c) {
      const uint32_t r = root(out_.hex_nodes[h].n[c].idx());
      if (id[r] == kNone) id[r] = next++;
      out_.hex_nodes[h].n[c] = NodeId(id[r]);
    }
  if (!out_.node_xyz.resize(next)) return d_.fail(Status::out_of_memory, "out of memory");
  for (uint32_t v = ns; v < nn; ++v)
    if (front_.nodes()[NodeId(v)].parent == v && id[v] != kNone)
      out_.node_xyz[NodeId(id[v])] = front_.positions()[NodeId(v)];
  for (WedgeRecord& w : rep_.wedge_records) {
    w.blade_apex = NodeId(id[root(w.blade_apex.idx())]);
    for (NodeId& e : w.blade_ends) e = NodeId(id[root(e.idx())]);
  }
  id.reset();  // used up, as are the front's nodes: not kept through the dual's peak
  front_.release();
  // With wedges the dual is built and checked by the wedge module (their z faces are open).
  // A result breaking an invariant is the weave's failure, not the input's: weave_failed with
  // the invariant named (closings are checked as they are kept; the greedy's wedge-free closings
  // of large volumes are checked here only, as a second check would cost the dual's time again).
  Status st = Status::ok;
  if (rep_.wedge_records.empty()) {
    STC_TRY(build_dual(out_, d_));
    // Strict: the weave finishes edges with at least three hexes, so a wedge-free result has no
    // degree-2 2-cell and must have no face digon either.
    if (opt_.check_result) st = check_stc(out_, kCheckStrict, d_);
  } else {
    STC_TRY(build_wedge_dual(out_, d_));
    if (opt_.check_result) st = check_wedge_state(out_, d_);
  }
  if (st == Status::invalid_stc)
    return d_.fail(Status::weave_failed, "the woven STC is invalid: %s", Diag(d_).message());
  STC_TRY(st);
  const DualIndex& du = out_.dual;
  rep_.hexes = out_.hex_nodes.size();
  rep_.nodes = out_.node_xyz.size();
  rep_.chords = du.num_chords();
  rep_.sheets = du.num_sheets();
  rep_.blind_chords = du.num_blind_chords();
  rep_.open_chords = rep_.chords - rep_.blind_chords;
  return Status::ok;
}

Status Weaver::run() {
  limit_ = TimeLimit(opt_.max_seconds, opt_.max_cpu_seconds);
  STC_TRY(check_surface(m_, info_, d_));
  out_.clear();
  if (!out_.node_xyz.copy_from(m_.xyz) || !out_.quad_nodes.copy_from(m_.quads) ||
      !out_.quad_link.assign(m_.quads.size(), HalfFaceId()))
    return d_.fail(Status::out_of_memory, "out of memory starting the weave");
  kept_nodes_ = static_cast<uint32_t>(m_.xyz.size());
  // Estimated hexes: volume over the cube of the mean surface edge length.
  estimate_ = 0;
  double quads = 0;
  for (const SurfaceComponent& c : info_.comps) {
    double l = 0;
    for (uint32_t k = 0; k < c.count; ++k) {
      const Quad4& q = m_.quads[QuadId(info_.comp_quads[c.first + k])];
      for (int i = 0; i < 4; ++i) {
        const Vec3 a = m_.xyz[q.n[i]], b = m_.xyz[q.n[(i + 1) & 3]];
        l += std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
      }
    }
    l /= 4.0 * c.count;
    const double e = l > 0 ? c.volume / (l * l * l) : 0;
    estimate_ += e;
    if (!est_.push_back(e)) return d_.fail(Status::out_of_memory, "out of memory starting the weave");
    quads += c.count;
  }
  if (estimate_ < 1) estimate_ = 1;
  max_steps_ = opt_.max_steps ? opt_.max_steps
                              : uint64_t(64.0 * (estimate_ + quads)) + 100000u;
  for (uint32_t c = 0; c < info_.comps.size(); ++c) STC_TRY(weave_volume(c));
  rep_.volumes = info_.comps.size();
  rep_.steps = steps_;
  rep_.shortcut_checks = shortcut_check_.checks;
  return finish();
}

}  // namespace

Status weave(const Mesh& surface, const WeaveOptions& options, Stc& out, WeaveReport& report,
             Diag& d) {
  const auto t0 = std::chrono::steady_clock::now();
  report = WeaveReport(report.wedge_records.alloc());
  Weaver w(surface, options, out, report, d);
  const Status s = w.run();
  if (knobs().folds) {
    long by_kind[kOpKinds];
    fprintf(stderr, "folds %zu:", fold_trace_totals(w.fold_trace(), by_kind));
    for (int k = 0; k < kOpKinds; ++k)
      if (by_kind[k]) fprintf(stderr, " %s %ld", op_name(OpKind(k)), by_kind[k]);
    fprintf(stderr, "\n");
  }
  if (s != Status::ok) out.clear();
  report.seconds = elapsed(t0);
  return s;
}

}  // namespace stc
