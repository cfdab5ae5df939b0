// The weaving front in its primal reading: a closed quad mesh (initially the surface) whose
// quads are the whiskers, plus every mesh edge at its nodes, and the local rewrites that grow
// hexes into an Stc (cross, blind chord, strip, cap, ring, close, pillow), join whiskers
// (seam / merge) and form wedges.
#pragma once
#include "stc/core/ids.h"
#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/dual/stc.h"
#include "stc/mesh/mesh.h"

namespace stc {

using FrontQuadId = Id<struct FrontQuadTag>;
using FrontEdgeId = Id<struct FrontEdgeTag>;

constexpr uint32_t kNoDart = 0xffffffffu;
constexpr uint32_t kFanBound = 4096;  // no valence is this large; bounds every fan walk

// A whisker: a quad of the front. Corners run counterclockwise seen from the meshed side, so
// that the normal points away from the void (the surface's own orientation). Dart 4*q + i is
// the front edge from corner i to corner i+1; twin[i] is the dart across it.
struct FrontQuad {
  NodeId n[4];
  uint32_t twin[4];
  uint32_t edge[4];  // edge record of dart i (n[i], n[i+1]), kept by every rewrite: the hot
                     // checks read it instead of walking a node's edge list
  Link back;      // what the whisker starts from: a surface quad or the side of a hex
  uint8_t alive;
};

enum FrontNodeFlag : uint8_t {
  kNodeSurface = 1,  // an input surface node: never merged with another surface node
};

struct FrontNode {
  uint32_t dart;    // a dart starting at this node (kNoDart when the node is off the front)
  uint32_t edges;   // head of the node's list of mesh edges
  uint32_t parent;  // union-find of merged nodes (itself for a representative)
  uint32_t hexes;   // head of the node's list of hexes (kept while the node is on the front)
  uint8_t flags;
  uint32_t hexes_tail;  // last entry of that list (meaningful while `hexes` is not empty)
};

enum FrontEdgeFlag : uint8_t {
  kEdgeSurface = 1,  // an edge of the input surface
  kEdgeDead = 2,     // merged into another record
};

// Every mesh edge with a front node as an endpoint. `hexes` counts hex corners along it (a hex
// around it, twice for a wedge's blade); `target` is the number of hexes it should get:
// 4 inside, round(dihedral / 90 degrees) on the surface.
struct FrontEdge {
  NodeId n[2];
  uint32_t next[2];  // next record in the list of n[0] / n[1]
  uint16_t hexes;
  uint8_t target;
  uint8_t flags;
};

// The kinds of rewrite. Hex placements cover k front quads of a new hex with its faces and put
// its other 6 - k faces on the front.
enum class OpKind : uint8_t {
  none = 0,
  glue,      // join two whiskers sharing an edge into one interior face (seam or merge)
  cross,     // k=3 around a front vertex of valence 3: three chords crossed
  blind,     // k=2 on two quads sharing an edge: their chords crossed and a new blind chord
  strip,     // k=3 on three quads in a row (two opposite faces and one between)
  cap,       // k=4, the hex's faces minus two adjacent ones (two valence-3 vertices on an edge)
  ring,      // k=4 around a front loop of length 4 (cuts the void in two, or a handle)
  close5,    // k=5 on a quad whose four corners have valence 3
  pillow,    // k=1 on one quad: two new blind chords
  collapse,  // a wedge: a whisker glued to itself along two edges (opposite corners merged)
  wedge_glue,  // a join whose merge folds other whiskers onto themselves: those become wedges
               // first (the paper's joined sheetchords of a self-intersecting chord), then the
               // join is made
  layer,     // a hex on every front quad (the whole front pillowed: a new sheet parallel to it)
};
constexpr int kOpKinds = 12;
const char* op_name(OpKind k);

// An operation anchored at a dart (see Front::check for the meaning of the dart per kind).
struct Op {
  OpKind kind = OpKind::none;
  uint32_t dart = kNoDart;
};

// Why an operation is not valid (for diagnostics and the search).
enum class Refusal : uint8_t {
  ok = 0,
  shape,          // the front around the dart does not have the configuration
  repeated_node,  // the new hex would repeat a node
  low_degree,     // an edge would become interior with fewer than 3 hexes (a degree-2 2-cell
                  // or worse), or a surface edge with none
  double_cross,   // two faces of one existing hex would be covered (two chords crossing twice)
  edge_exists,    // a new edge would duplicate an existing one
  surface_merge,  // two surface nodes would be merged (the surface would change)
  merge_conflict, // a merge would make two edges or faces coincide that are not being joined
  surface_chord,  // two surface quads glued (a chord of no hex) or a surface quad collapsed
  face_exists,    // a new face would repeat an interior face (a face in three or more hexes)
  shared_hex,     // a merge would join two corners of one hex
};
const char* refusal_name(Refusal r);

// What an operation changes, for scoring: the edges it finishes and their final degree, and
// the hex counts it adds to edges that stay on the front.
struct OpEffect {
  Refusal refusal = Refusal::ok;
  uint8_t finished = 0;        // edges that leave the front
  int16_t degree_error = 0;    // sum over finished edges of |final degree - target|, except:
  uint8_t irregular = 0;       // finished interior edges of degree 3 or 5 (valid, irregular)
  int16_t overshoot = 0;       // sum over front edges of max(0, hexes after - target)
  int16_t front_change = 0;    // front quads after minus before
  uint8_t merges = 0;          // node pairs merged
  double geometry = 0;         // for glues: largest distance of merged nodes / edge length
  uint8_t flat = 0;            // with geometry checks on: the hex placed would have no positive
                               // volume at the front's positions (Front::set_geometry_checks)
};

// A recorded wedge (paper Section 4), for the resolution pass: the whisker z was glued to
// itself; hex is the last hex of its base chord.
struct WedgeRecord {
  HexId hex;
  uint8_t z_face;          // local face of the wedge face z (the dangling end of the base chord)
  uint8_t base_face;       // local face y = z ^ 1, between the last and second to last centroid
  uint8_t side_faces[4];   // a, b, c, d: the four faces perpendicular to the base chord
  NodeId blade_apex;       // the merged node (two opposite corners of z)
  NodeId blade_ends[2];    // the blade edges are (apex, ends[0]) and (apex, ends[1])
};

struct FrontStats {
  uint32_t hexes = 0, seams = 0, merges = 0, wedges = 0, blind_chords = 0;
  uint32_t by_kind[kOpKinds] = {};
  uint32_t steps = 0;
  // Hexes placed with no positive volume at their corners' positions when made, while the
  // geometry checks are on (set_geometry_checks).
  uint32_t flat_hexes = 0;
  uint32_t relaxed = 0;  // node moves made by relax()
};

// Scratch memory of Front::canonical_hash.
struct CanonScratch {
  explicit CanonScratch(Alloc& a = default_alloc())
      : qlabel(a), qrot(a), nlabel(a), order(a), seen_nodes(a), seen_hexes(a), starts(a) {}
  Vec<int32_t> qlabel;
  Vec<uint8_t> qrot;
  Vec<int32_t> nlabel;
  Vec<uint32_t> order, seen_nodes, seen_hexes, starts;
};

class Front {
 public:
  explicit Front(Alloc& a = default_alloc());
  Front(const Front&) = delete;
  Front& operator=(const Front&) = delete;
  [[nodiscard]] Status copy_from(const Front& o, Diag& d);
  // Frees every column (the front is empty until the next init): the weave calls it once the
  // last volume is kept, before the dual is built, so that its per-node and per-hex columns
  // do not add to the peak.
  void release();
  // Frees every column but the nodes' (merges and positions, which nodes() and positions()
  // still give): the weave numbers its result's nodes from them, then calls release().
  void release_all_but_nodes();

  // Starts the front of one volume: the given quads of m (outward oriented, closed, checked
  // by check_surface; adj from SurfaceInfo), whiskers on quads QuadId(q). Nodes are global ids:
  // input nodes keep their ids, new nodes get ids from first_new_node on. Nodes below
  // first_new_node made by this front before (an earlier volume's, the front not released
  // since) keep their merges and positions. Hexes get ids from
  // first_hex on, in block `block`.
  Status init(const Mesh& m, const uint32_t* adj, const uint32_t* quads, size_t nq,
              uint32_t first_new_node, uint32_t first_hex, BlockId block, Diag& d);

  // Validity and effect of an operation (pure).
  OpEffect check(Op op) const;
  // Whether an operation is valid and exact: no finished edge off its target degree, no edge
  // past its target, and (no_irregular) no irregular edge; then fx is check(op). Cheaper than
  // check() for hex placements that are not exact: their validity is not decided.
  bool check_exact(Op op, bool no_irregular, OpEffect& fx) const {
    if ((no_irregular && op.kind == OpKind::ring && !ring_sides_exact(op.dart)) ||
        !may_fit(op)) {  // the usual answer, without a call
      fx = OpEffect{};
      fx.refusal = Refusal::shape;
      return false;
    }
    return check_exact_planned(op, no_irregular, fx);
  }
  // Applies a valid operation. out may be null (a search on a copy); otherwise the new hex,
  // links and flags are written to it. Appends every node whose neighbourhood changed to
  // touched() and wedge records to wedges().
  Status apply(Op op, Stc* out, Diag& d);

  // ---- queries ----
  size_t num_front_quads() const { return live_quads_; }
  size_t num_quad_slots() const { return quads_.size(); }
  const FrontQuad& quad(uint32_t q) const { return quads_[FrontQuadId(q)]; }
  bool quad_alive(uint32_t q) const { return q < quads_.size() && quads_[FrontQuadId(q)].alive; }
  uint32_t twin(uint32_t dart) const { return quads_[FrontQuadId(dart >> 2)].twin[dart & 3]; }
  NodeId dart_node(uint32_t dart) const { return quads_[FrontQuadId(dart >> 2)].n[dart & 3]; }
  // Next dart out of the same node, rotating through the quad before it.
  uint32_t rotate(uint32_t dart) const { return twin((dart & ~3u) | ((dart + 3) & 3)); }
  // Inline with find and remaining: the weave's evaluation of candidates calls them per dart.
  uint32_t valence(NodeId v) const {
    const uint32_t d0 = nodes_[v].dart;
    if (d0 == kNoDart) return 0;
    uint32_t n = 0, dd = d0;
    do {
      ++n;
      dd = rotate(dd);
    } while (dd != d0 && n < kFanBound);
    return n;
  }
  uint32_t node_dart(NodeId v) const { return nodes_[v].dart; }
  bool on_front(NodeId v) const { return v.idx() < nodes_.size() && nodes_[v].dart != kNoDart; }
  bool is_surface_node(NodeId v) const { return nodes_[v].flags & kNodeSurface; }
  size_t num_nodes() const { return nodes_.size(); }
  NodeId find(NodeId v) const {  // representative after merges (no path compression)
    uint32_t x = v.idx();
    for (uint32_t guard = 0; nodes_[NodeId(x)].parent != x && guard < 1u << 30; ++guard)
      x = nodes_[NodeId(x)].parent;
    return NodeId(x);
  }
  const Vec3& xyz(NodeId v) const { return xyz_[v]; }
  // The edge record between u and v (invalid id when none).
  FrontEdgeId edge(NodeId u, NodeId v) const;
  const FrontEdge& edge_rec(FrontEdgeId e) const { return edges_[e]; }
  // hexes, target of the edge of dart (from the record).
  int remaining(uint32_t dart) const {
    const FrontEdgeId e = dart_edge(dart);
    if (!e.valid()) return 4;
    return int(edges_[e].target) - int(edges_[e].hexes);
  }
  // The edge record of a live dart (its quad's cached record; a lookup for a dead quad).
  FrontEdgeId dart_edge(uint32_t dart) const {
    const FrontQuad& f = quads_[FrontQuadId(dart >> 2)];
    return f.alive ? FrontEdgeId(f.edge[dart & 3]) : edge(f.n[dart & 3], f.n[(dart + 1) & 3]);
  }
  // The back of the whisker of a dart's quad.
  Link back(uint32_t dart) const { return quads_[FrontQuadId(dart >> 2)].back; }
  uint32_t first_hex() const { return first_hex_; }
  uint32_t next_hex() const { return next_hex_; }
  uint32_t first_new_node() const { return first_new_node_; }
  const FrontStats& stats() const { return stats_; }
  FrontStats& stats() { return stats_; }
  Vec<NodeId>& touched() { return touched_; }
  Vec<WedgeRecord>& wedges() { return wedges_; }
  const Vec<WedgeRecord>& wedges() const { return wedges_; }
  // Any live quad (for starting walks), kNoDart when the front is empty.
  uint32_t any_live_quad() const;
  // Quads per connected front component containing quad q (bounded by limit).
  uint32_t component_size(uint32_t q, uint32_t limit) const;
  // Writes the positions of new nodes and final node ids: node_map[v] = compacted id for
  // representatives used by hexes. Used by the weave at the end.
  const IdVec<NodeId, Vec3>& positions() const { return xyz_; }
  const IdVec<NodeId, FrontNode>& nodes() const { return nodes_; }

  // Signed volume of this front's hex h (first_hex() <= h < next_hex()) at the current positions
  // of its corners (merges resolved): the triple product of its mean edge vector along each
  // local axis, positive for a hex oriented as the hex table's.
  double hex_volume(uint32_t h) const;
  // The one way a node's position changes after it is made: v, an interior node (never an input
  // surface node: refused as an internal error), goes to p and is appended to touched(), with
  // the corners of its front quads (positions are inputs of the evaluation of operations: a
  // join's merge distances).
  Status move_node(NodeId v, const Vec3& p, Diag& d);
  // Relaxes the positions of the front's interior nodes (issue 4): `passes` Gauss-Seidel sweeps
  // over the live front nodes in quad order, each node moved half way to where the nodes behind
  // it put it (paving's front smoothing: from each node joined to it by a hex edge off the
  // front, one mean front edge length towards the mean of its front neighbours). A move that
  // would leave more of the node's hexes without positive volume than before is not made.
  // Input surface nodes never move. Deterministic; every move goes through move_node.
  Status relax(int passes, Diag& d);

  // Pillows the whole front (a sheet parallel to it): one hex on every front quad, whose inner
  // face becomes the new front quad; the layer's side faces are linked to each other. Every
  // front node gets an interior copy, so afterwards no front node is a surface node and every
  // front edge has two hexes. Refused (weave_failed) when a front node has valence 2.
  Status layer(Stc* out, Diag& d);

  // Least number of hexes an interior edge may be finished with (3: proper; 2: degree-2
  // 2-cells allowed, to be repaired afterwards by pillowing one of their two hexes).
  void set_min_interior_degree(int d) { min_interior_degree_ = d; }
  int min_interior_degree() const { return min_interior_degree_; }

  // Whether plan_hex measures the hex a placement would make at the front's positions
  // (OpEffect::flat; the weave turns it on, with the relaxation, once a flat hex was placed:
  // the positions then say something). Off after init.
  void set_geometry_checks(bool on) { geometry_checks_ = on; }
  bool geometry_checks() const { return geometry_checks_; }

  // Hexes an interior front edge may get past its target before a placement counts as an
  // overshoot (within the slack it counts as irregular: the edge will end with degree 5).
  void set_interior_slack(int s) { interior_slack_ = s; }


  // A hash of the front state that does not depend on the ids of interior nodes, front quads
  // or hexes (only on the front's combinatorics, its edges' hex counts and targets, the surface
  // nodes and quads it still holds, and which whiskers start from one hex): equal states reached
  // by different orders of operations hash alike. The minimum over canonical starting darts.
  uint64_t canonical_hash(CanonScratch& cs) const;
  void debug_fold(Op op) const;
  // Whether a face (node set, merges resolved) is on three or more sides of this front's hexes,
  // by sorting the sides' keys (O(h log h)): for checking a search's closings and for
  // STC_WEAVE_DUPS. scratch is resized; false (no answer) when it cannot be.
  bool has_face_on_three_sides(Vec<unsigned __int128>& scratch, bool* answer) const;

  // Structural self-check of the front (twins, corners, edge records, orientation): for tests
  // and STC_VALIDATE_EACH_STEP. Returns weave_failed naming the broken fact.
  Status validate(Diag& d) const;

 private:
  struct HexPlan {
    NodeId c[8];
    int32_t cover[6];   // front quad covering each local face, or -1
    bool fresh[8];      // corner is a new node
    Vec3 pos[8];
  };
  // A join of two whiskers and/or whiskers glued to themselves (wedges): the quads removed,
  // the dart pairs identified (rewired in order: the wedges' first, then the join's), and the
  // node merges this implies.
  struct FoldPlan {
    uint32_t glue_p, glue_q;       // the joined quads (kNoDart: no join)
    uint32_t fold_dart[2];         // dart at the merged corner of each whisker made a wedge
    int nfold;
    uint32_t pd[8], qd[8];         // identified darts
    bool glue_pair[8];             // pairs of the join (the others are a wedge's)
    int npairs;
    NodeId from[2], into[2];       // node merges (from merged into into)
    int nmerge;
  };
  // mode: kPlanCommit (the effect and the new corners' positions), kPlanCheck (the effect), or
  // 1 / 2 (check_exact: given up, refusal shape, once it cannot be exact; see effect_of_hex).
  static constexpr int kPlanCheck = 0, kPlanCommit = -1;
  OpEffect plan_hex(Op op, HexPlan& hp, int mode) const;
  bool check_exact_planned(Op op, bool no_irregular, OpEffect& fx) const;
  // False when plan_hex would refuse op for its shape at once: a dead dart, or the front
  // around the dart lacks the valence-3 fans (cross, cap) or the loop of four (ring) it needs.
  // A ring's quad A (the quad of d) shares its sides i+1 and i+3 with two other covered
  // quads (hex faces 2 with 1 and 0): those edges leave the front, and without irregular edges
  // effect_of_hex gives up on one not exactly one hex short of its target. Its cached records
  // are the ones effect_of_hex reads (face 2 is mapped after faces 0 and 1; face 3 shares no
  // edge with it). The side at the start of d was just read by the weave's fan walk: checked
  // first, before may_fit's chains of twins.
  bool ring_sides_exact(uint32_t d) const {
    if (d == kNoDart || !quad_alive(d >> 2)) return true;  // may_fit decides
    const FrontQuad& q = quads_[FrontQuadId(d >> 2)];
    const uint32_t sides[2] = {(d + 3) & 3, (d + 1) & 3};
    for (uint32_t s : sides) {
      const FrontEdgeId e(q.edge[s]);
      if (e.valid() && int(edges_[e].target) - int(edges_[e].hexes) != 1) return false;
    }
    return true;
  }
  bool may_fit(Op op) const {
    const uint32_t d = op.dart;
    if (d == kNoDart || !quad_alive(d >> 2)) return false;
    const auto at = [](uint32_t q, uint32_t i) { return 4 * q + (i & 3); };
    switch (op.kind) {
      case OpKind::cross: return rotate(rotate(rotate(d))) == d;
      case OpKind::cap: {
        const uint32_t t = twin(d), bj = at(t >> 2, (t & 3) + 1);
        return rotate(rotate(d)) == bj && rotate(bj) == d &&
               rotate(rotate(t)) == at(d >> 2, (d & 3) + 1);
      }
      case OpKind::ring: {
        // The loop A, T2, T3, T4 of plan_hex, closed in the middle: T3 is reached from A's side
        // i+1 through T2 and from its side i+3 through T4 (twins are an involution, so this is
        // plan_hex's test), two short chains of loads instead of one long one; T4 and A are
        // around the start of d, in cache from the fan walks.
        const uint32_t t2 = twin(at(d >> 2, (d & 3) + 1));
        const uint32_t u = twin(at(d >> 2, (d & 3) + 3));
        const uint32_t t3 = twin(at(t2 >> 2, (t2 & 3) + 2));
        return twin(at(u >> 2, (u & 3) + 2)) == at(t3 >> 2, (t3 & 3) + 2);
      }
      default: return true;
    }
  }
  OpEffect plan_fold(uint32_t glue_dart, const uint32_t* fold_darts, int nfold,
                     FoldPlan& fp) const;
  // The whiskers a join at `dart` would fold onto themselves (darts at the corner to merge);
  // 0 when the join has no such conflict.
  int folded_by_glue(uint32_t dart, uint32_t* wedge_darts, int cap) const;
  OpEffect plan_op_fold(Op op, FoldPlan& fp) const;
  bool is_wedge_hex(uint32_t h) const;
  bool effect_of_hex(OpKind kind, const HexPlan& hp, OpEffect& fx, int exact) const;
  template <int K>
  bool effect_of_shape(const HexPlan& hp, OpEffect& fx, int exact) const;
  // except[a]: the hex a merge may fold (a wedge being formed), or kNoDart.
  Refusal check_merges(const NodeId* from, const NodeId* into, int n, const uint32_t* pd,
                       const uint32_t* qd, int nd, const uint32_t* except = nullptr) const;
  Status commit_hex(const HexPlan& hp, OpKind kind, Stc* out, Diag& d);
  Status commit_fold(const FoldPlan& fp, Stc* out, Diag& d);
  Status merge_node(NodeId from, NodeId into, Diag& d);
  Status add_edge_hex(NodeId u, NodeId v, Diag& d);
  Status new_node(const Vec3& p, NodeId* out, Diag& d);
  Status new_quad(uint32_t* out, Diag& d);
  Status free_quad(uint32_t q, Diag& d);
  void unlink_edge(NodeId v, uint32_t e);
  bool node_has_corner(NodeId v, uint32_t dart) const;
  Status add_node_hex(NodeId v, uint32_t h, uint32_t corner, Diag& d);
  void release_node_hexes(NodeId v);
  // u and v are corners of one hex other than `except` (or of `except` more than once merged).
  bool share_hex(NodeId u, NodeId v, uint32_t except) const;
  bool interior_face_exists(const NodeId* c4) const;  // a hex side not on the front has these nodes
  // After merging from[a] into into[a], would two hex sides at a merged node have the same
  // nodes (other than the joined whiskers' sides `glued_a`, `glued_b`, half-face ids or kNoDart)?
  bool faces_coincide(const NodeId* from, const NodeId* into, int n, uint32_t glued_a,
                      uint32_t glued_b) const;
  void fix_node_dart(NodeId v);
  void set_dart_edges(uint32_t q);  // quad q's cached edge records, from the edge lists
  uint32_t dart_of(uint32_t q, NodeId v) const;  // dart of quad q starting at v, or kNoDart

  // Reserves room for n items unless the allocator has a byte limit (a hint: on failure the
  // array grows as it would have, and the failed reservation is not reported as the limit).
  template <class T>
  static bool reserve_hint(Vec<T>& v, size_t n) {
    return v.alloc().limit() == 0 && v.reserve(n);
  }

  Alloc* alloc_;
  uint32_t reserve_hexes_ = 0;  // hexes the current volume is expected to take (init)
  IdVec<FrontQuadId, FrontQuad> quads_;
  Vec<uint32_t> free_quads_;
  IdVec<NodeId, FrontNode> nodes_;
  IdVec<NodeId, Vec3> xyz_;
  IdVec<FrontEdgeId, FrontEdge> edges_;
  Vec<uint32_t> free_edges_;
  Vec<NodeId> touched_;
  Vec<NodeId> relax_nodes_;  // relax(): the front nodes of a sweep (scratch)
  Vec<WedgeRecord> wedges_;
  // Corners of the hexes made by this front, hex first_hex_ + i: the first ext_count_ are read
  // from *ext_hexes_, the hex_nodes of the Stc that apply() wrote them to (which holds them
  // anyway: a second copy cost 32 bytes per hex), the others from own_hexes_ (made by apply()
  // without an Stc: a search on a copy). A copy of the front reads the same Stc, which must
  // not change below ext_count_ while the copy is queried (the weave only appends to it, and
  // truncates it only for a way it drops, whose fronts it re-initialises or copies over).
  const IdVec<HexId, Hex8>* ext_hexes_ = nullptr;
  uint32_t ext_count_ = 0;
  Vec<Hex8> own_hexes_;
  const Hex8& corners(uint32_t hi) const {
    return hi < ext_count_ ? (*ext_hexes_)[HexId(first_hex_ + hi)] : own_hexes_[hi - ext_count_];
  }
  size_t hexes_made() const { return ext_count_ + own_hexes_.size(); }
  // Records the corners of hex next_hex_ - 1 (just made), written to out when not null.
  Status record_hex(const Hex8& hx, Stc* out, Diag& d);
  // Lists of the hexes at each front node (released when the node leaves the front), through
  // one entry per hex corner: entry 8 * (h - first_hex_) + c is corner c of hex h, and holds
  // the next entry of its node's list. Written in hex order, never recycled: a free list of
  // entries made each new hex wait for a cache miss per corner.
  Vec<uint32_t> hex_ref_next_;
  uint32_t ref_hex(uint32_t r) const { return first_hex_ + r / 8; }
  size_t live_quads_ = 0;
  uint32_t first_hex_ = 0, next_hex_ = 0, first_new_node_ = 0;
  BlockId block_;
  FrontStats stats_;
  int min_interior_degree_ = 3;
  int interior_slack_ = 0;
  bool geometry_checks_ = false;
};

}  // namespace stc
