// Wedges (paper Section 4) and the operations that form, move and resolve them (Section 5): the
// Wedge description, surgery primitives on the Stc's primal core, the collapse/drive pairs, the
// removal of degree-2 2-cells, and the whole coarsen/refine operations on a completed mesh.
#pragma once
#include <cstddef>
#include <cstdint>

#include "stc/core/clock.h"
#include "stc/core/ids.h"
#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/dual/stc.h"
#include "stc/geom/smooth.h"
#include "stc/mesh/mesh.h"
#include "stc/weave/front.h"

namespace stc {

// ---- The wedge --------------------------------------------------------------------------------
//
// Primal form (the one the weaver records, stc/weave/front.h WedgeRecord): a live hex flagged
// kHexWedge whose face z has the corners at positions z0 and z0+2 (in hex::kFaceCorners[z])
// equal: the apex. z is an open link: it is the dangling end of the base chord (the chord
// through z and y = z^1), which therefore ends inside the mesh. The edges apex-blade_end[0]
// (z corners z0, z0+1, z0+2) and apex-blade_end[1] (z0+2, z0+3, z0) are the blade edges; each
// appears twice in the hex and its 2-cell holds the wedge twice (paper: "z appears twice").
// The side faces, perpendicular to the base chord, are named as in the paper's Figure 8:
//   a holds z's edge (z0, z0+1), b (z0+1, z0+2), d (z0+2, z0+3), c (z0+3, z0);
// a and b share blade edge 1, c and d blade edge 2; the side chords run through a-d and c-b.
// Seen along the wedge's travel (from y toward z) and walking along the blade from blade_end[0]
// to blade_end[1], the z0 side (faces a and c, corner z0) is on the right, the z2 side (b, d) on
// the left: see DriveDirection.
struct Wedge {
  HexId hex;
  uint8_t z_face = 0;     // local face z (open, degenerate)
  uint8_t base_face = 0;  // local face y = z ^ 1: between this and the previous hex of the chord
  uint8_t z0 = 0;         // position of apex corner z0 in hex::kFaceCorners[z_face]
  uint8_t sides[4] = {};  // local faces a, b, c, d
  NodeId apex;
  NodeId blade_end[2];    // blade 1 = apex-blade_end[0], blade 2 = apex-blade_end[1]
};

// Describes the wedge of hex h with z face z_face (the hex must be live, z's corners z0 and
// z0+2 equal for z0 = 0 or 1, z's link open, and the hex's other corners distinct).
Status describe_wedge(const Stc& s, HexId h, uint32_t z_face, Wedge& w, Diag& d);
// The same from a weaver's record (its ids must be those of `s`).
Status wedge_from_record(const Stc& s, const WedgeRecord& r, Wedge& w, Diag& d);
// Every wedge of s (live hexes flagged kHexWedge), in hex order.
Status find_wedges(const Stc& s, Vec<Wedge>& out, Diag& d);
// Local corner indices of a wedge: zc[k] is the hex corner at z position z0+k; yc[k] is the
// corner of the base face under zc[k] (joined to it by an edge along the base chord).
void wedge_corners(const Wedge& w, uint8_t zc[4], uint8_t yc[4]);

// build_dual for an STC holding wedges: the dual build_dual derives, then, at every wedge, the
// two sheets through the base chord (those of the hex's two side axes) joined into one. The fold
// of z (glued to itself along its blade edges, the paper's joined base sheetchords) makes them
// one sheet, but the primal core cannot store a face linked to itself, so build_dual sees an
// open face and keeps them apart; with them apart a loop spliced by a face collapse (case 3)
// would bound two sheets. The base chord then lies on one sheet twice, as the paper says ("the
// wedge still exists on a self-intersecting sheet"). Without wedges it is build_dual.
Status build_wedge_dual(Stc& s, Diag& d);

// The validator for an STC holding wedges. check_stc's finished mode rejects the open z links
// of wedges, so this runs check_stc(kCheckPartial) and then checks that everything the partial
// mode lets pass is explained by a wedge: every open link is the z face of a wedge hex (whose
// only repeated corners are its apex), every surface quad is on a hex, every loop is closed,
// every chord with an open end ends at a wedge, every open 2-cell chain holds a blade edge, no
// mesh edge but a blade edge is on two 2-cells, and the vertex link of every node not on a
// wedge's z face is a sphere or a disk. Without wedges it is check_stc(s, 0, d). Needs
// s.dual_valid (from build_wedge_dual).
Status check_wedge_state(const Stc& s, Diag& d);

// ---- Surgery primitives on the primal core ------------------------------------------------------
// They edit the core only; callers rebuild the dual (build_wedge_dual) when done. Removed hexes keep
// their ids (kHexAlive cleared) until compact_stc().

// A copy of the primal core, to restore when an operation turns out invalid ("change nothing").
class StcSnapshot {
 public:
  explicit StcSnapshot(Alloc& a = default_alloc());
  [[nodiscard]] Status save(const Stc& s, Diag& d);
  // Copies the saved core back and rebuilds the dual.
  [[nodiscard]] Status restore(Stc& s, Diag& d) const;
  // True when the core of s equals the saved one (for tests of "nothing changed").
  bool same_as(const Stc& s) const;
  // The saved node positions and surface quads.
  const IdVec<NodeId, Vec3>& node_xyz() const { return xyz_; }
  const IdVec<QuadId, Quad4>& quad_nodes() const { return quads_; }

 private:
  IdVec<NodeId, Vec3> xyz_;
  IdVec<HexId, Hex8> hexes_;
  IdVec<HexId, uint8_t> flags_;
  IdVec<HexId, BlockId> blocks_;
  IdVec<HalfFaceId, Link> link_;
  IdVec<QuadId, Quad4> quads_;
  IdVec<QuadId, HalfFaceId> quad_link_;
};

// node_surface[v] = 1 for nodes on a surface quad.
Status surface_node_mask(const Stc& s, Vec<uint8_t>& mask, Diag& d);
// Replaces node `drop` by `keep` in every live hex and every quad (drop stays, unused).
void merge_nodes(Stc& s, NodeId keep, NodeId drop);
// Removes surface quad q: the last quad takes its id (its hex side is relinked).
void remove_quad(Stc& s, QuadId q);
Status append_quad(Stc& s, const Quad4& q, HalfFaceId side, QuadId* out, Diag& d);
Status append_hex(Stc& s, const Hex8& h, BlockId block, uint8_t flags, HexId* out, Diag& d);
Status append_node(Stc& s, const Vec3& p, NodeId* out, Diag& d);
// Clears kHexAlive and opens the hex's links (the other sides must be relinked first).
void kill_hex(Stc& s, HexId h);
// Links two half-faces, or a half-face and a quad (Link::to(q)), both ways.
void link_sides(Stc& s, HalfFaceId hf, Link other);

// Live hexes, and live hexes flagged kHexWedge.
uint32_t count_live_hexes(const Stc& s);
uint32_t count_wedge_hexes(const Stc& s);

// ---- Loops at the surface (Figure 14) -----------------------------------------------------------

// What collapsing a surface quad (merging its corners `diagonal` and `diagonal`+2, so that
// edges diagonal, diagonal+1 and diagonal+2, diagonal+3 are merged) does to its loops:
//   split  (case 1): one loop passing the quad twice breaks into two;
//   keep   (case 2): one loop stays one;
//   splice (case 3): two loops are spliced into one.
// Opening a face is the same figure read from right to left: the case of an opening is the case
// of collapsing the quad it makes.
enum class LoopCase : uint8_t { none = 0, split = 1, keep = 2, splice = 3 };
const char* loop_case_name(LoopCase c);

Status predict_loop_case(const Stc& s, QuadId q, uint32_t diagonal, LoopCase* out, Diag& d);

// ---- Steps, options and reports -----------------------------------------------------------------

enum class WedgeOp : uint8_t {
  collapse_surface_face = 0,   // a surface quad collapsed: the hex under it becomes a wedge
  collapse_interior_face = 1,  // an interior face collapsed: its two hexes become wedges
  collapse_wedge = 2,          // a wedge collapsed along its base chord: the previous hex is the
                               // new wedge, or (base face on the surface) the wedge is resolved
  open_edges = 3,              // two surface edges sharing a node opened into a quad: new wedge
  drive = 4,                   // a wedge driven one hex: the blade opened into a new hex
  open_face = 5,               // a wedge whose blade lies on the surface opened into a quad
  pillow = 6,                  // hexes pillowed (a degree-2 2-cell or face digon removed)
};
const char* wedge_op_name(WedgeOp op);
// What the loops did in a step of kind op: collapses as loop_case_name, openings (open_edges,
// open_face) the same case read backwards ("case 1 read backwards: two loops spliced into one").
const char* loop_change_name(LoopCase c, WedgeOp op);

enum class DriveDirection : uint8_t {
  straight = 0,  // the candidate in the middle of both blade 2-cells (the chord goes on straight)
  left = 1,      // the candidate nearest the wedge's z2 side (faces b, d): the chord turns left
                 // seen along the travel, walking from blade end 1 to blade end 2 (for a refine
                 // from the outside looking in, walking n1 -> n2 -> n3)
  right = 2,     // the candidate nearest the z0 side (faces a, c)
  open = 3,      // (reported only) the blade lay on the surface and was opened into a quad
};
const char* drive_direction_name(DriveDirection d);

// One operation, as reported after it (the dual is rebuilt; counts are of the state after).
struct WedgeStep {
  WedgeOp op = WedgeOp::collapse_wedge;
  uint32_t index = 0;            // step number within the calling operation, from 0
  HexId hex;                     // removed (collapse_wedge), inserted (open_edges, drive),
                                 // collapsed or opened (the others), pillowed
  NodeId node_a, node_b;         // merged (kept, removed) or split (kept, new) nodes
  QuadId quad;                   // quad removed or added at the surface (id at the time)
  LoopCase loop_case = LoopCase::none;  // surface events: the Figure 14 case
  DriveDirection direction = DriveDirection::straight;  // drives: the candidate used
  bool resolved = false;         // the wedge left the mesh (no wedge follows)
  bool through = false;          // collapse_wedge went on through the wedge across its base (the
                                 // base lay on its side): next is this wedge's, second that one's
  uint32_t through_wedges = 0;   // with through: the wedges gone through or met (1: that one)
  Wedge next;                    // the wedge after the step, when !resolved (and not pillow)
  Wedge second;                  // collapse_interior_face: the other wedge; collapse_wedge: the
                                 // wedge it met (both resolved)
  // The state after the step.
  uint32_t hexes = 0, quads = 0, sheets = 0, loops = 0, self_sheets = 0, wedges = 0;
  uint32_t degree2 = 0;          // degree-2 2-cells (count_degree2().two_cells)
};

// Starts the record of an operation's step: every field reset but the caller's step number.
inline void begin_step(WedgeStep& step, WedgeOp op) {
  const uint32_t index = step.index;
  step = WedgeStep{};
  step.index = index;
  step.op = op;
}

typedef void (*WedgeStepFn)(void* user, const Stc& s, const WedgeStep& step);

struct WedgeOptions {
  // Validate (check_wedge_state) after every operation; an operation that breaks an invariant
  // is undone (the core restored) and fails with invalid_stc naming the invariant.
  bool validate = true;
  // Called after every operation (dual built), e.g. for a test's own checks.
  WedgeStepFn on_step = nullptr;
  void* user = nullptr;
  // Bound on the steps of a repeated operation (0: the number of hexes plus 16).
  uint32_t max_steps = 0;
  // Let a surface collapse leave a node of surface valence two (a corner of the collapsed quad
  // off the merged diagonal had three quads: the paper's "triangle-like" quads of Figure 16).
  // Off: such a collapse is refused.
  bool allow_surface_doublets = false;
  // collapse_wedge_knot: let a knot whose bases lie on its own sides collapse (the faces at the
  // ends of their paths fold), and fold the faces of other hexes that its merges join
  // diagonally. Off: such a knot is refused (unsupported), as before.
  bool fold_knot_faces = true;
  // collapse_wedge: when the previous hex on the base chord is a wedge whose side face this base
  // face is, go on through it in the same step (it is folded a second time and goes too; its
  // wedge moves one hex sideways, the collapsing one on along its chord). Off: unsupported.
  // Measured (plantri survey, default mode): 73 of 74 meshes the same; c3_F14_00009 keeps a
  // closing that now resolves (82 hexes, was 99; 10 quads changed, was 14; min SJ 0.030, was
  // 0.056; no inverted hex either way). sphere_coarse: the face across 941 lies on the wedge
  // 942; with chains (through_max) the step goes through 941, 942 and 943 and is refused where
  // its last merge would fold a face of another hex.
  bool collapse_through_wedges = true;
  // The most wedges one such step goes through (a face it would open lies on a side of another
  // wedge: through that one too, its z moving sideways) or meets (the face is that wedge's base,
  // its apex over the merged diagonal: it goes); 1 (or 0): only the wedge across the base; at
  // most 8. Measured with 8 (plantri and gmsh survey, default mode): 77 of 80 the same, and no
  // more meshes; c3_F14_00032 34 -> 17 hexes (min SJ 0.074 -> 0.045), c3_F14_00031 20 -> 26
  // (0.265 -> 0.213), c3_F14_00036 1 -> 2 inverted (min SJ -0.001 -> -0.718); sphere_coarse
  // goes one step further (through 941, 942, 943; refused where the last merge folds a face of
  // hex 933). So chains are off by default.
  uint32_t through_max = 1;
  // Such a step may also fold faces of other hexes whose diagonal its merges join (those hexes,
  // and the ones across, become wedges, as fold_knot_faces does for knots), as long as it
  // leaves no more wedges than it removes. Off: such a merge is refused.
  bool through_fold_faces = false;
};

// The end of every operation (shared by the wedge files): rebuilds the dual, validates (when
// o.validate), fills the counts of `step` and calls o.on_step. On failure restores `before` and
// returns the failure, prefixed with the operation's name.
Status finish_wedge_step(Stc& s, const StcSnapshot& before, const WedgeOptions& o,
                         WedgeStep& step, Diag& d);

// ---- Collapsing (collapse.cpp) ------------------------------------------------------------------

// Collapses the face on hex side `side` by merging its corners at positions `diagonal` and
// `diagonal`+2 of hex::kFaceCorners (diagonal 0 or 1; the node at `diagonal` is kept). A surface
// face: its quad is removed and the hex becomes a wedge (step.next), with step.loop_case the
// Figure 14 case. An interior face: both hexes become wedges (step.next, step.second), whose base
// chords are the two halves of the face's chord. Refused (invalid_argument, nothing changed) when
// a hex is already a wedge, when another hex or quad holds both nodes, when an interior face
// would merge two surface nodes (the surface would be pinched), or when a surface collapse would
// leave a node of surface valence two (unless o.allow_surface_doublets).
Status collapse_face(Stc& s, HalfFaceId side, uint32_t diagonal, const WedgeOptions& o,
                     WedgeStep& step, Diag& d);

// Collapses wedge w one step along its base chord (Figure 11): merges the base face's diagonal
// under the apex, removes the wedge hex, glues side a to b and c to d (side chords A+B, C+D), and
// the previous hex on the base chord becomes the new wedge (step.next). When the base face is a
// surface quad the wedge is resolved (step.resolved) and step.loop_case tells what the loops did.
// When the previous hex is itself a wedge facing this one (a blind chord collapsed from one of
// its faces: the two wedges come round to each other) and its apex lies over the diagonal this
// step merges, it is folded at both ends and goes too (its side faces glued the same way): both
// wedges are resolved (step.resolved, step.second the other one), the paper's rare case of a
// wedge driven into the blade of another. When the two folds cross (the other wedge's apex lies
// over the other diagonal of the shared base face, "two wedges meeting out of line"), both
// diagonals are merged (node_a/node_b name the one under this apex; of the other, a surface
// node, else the node under blade_end[0], is kept) and both wedges go the same way: the shared
// face shrinks to one edge, no surface quad is removed, and face digons may be left around
// that edge (resolve_wedges pillows them). Refused (nothing changed) when two surface quads
// would be glued, a hex would be glued to itself, another hex would lose a node, either
// merged diagonal joins two surface nodes, or the two merged nodes are both joined by mesh
// edges to a third node off the glued faces (the two edges, each with its own ring of faces,
// would become one mesh edge on two 2-cells); unsupported when the two wedges are also glued
// across a side face, or when the previous hex is a wedge whose base chord is another (this base
// face is its side face) and going on through it (WedgeOptions::collapse_through_wedges) is off
// or not handled: a face it would open lies on a wedge's z face, on a wedge beyond
// through_max, on a wedge's base out of line, or inside the collapse otherwise. Going through
// a chain of wedges (a face opened on a side of the next one), step.through_wedges says how many.
Status collapse_wedge(Stc& s, const Wedge& w, const WedgeOptions& o, WedgeStep& step, Diag& d);

// Collapses two wedges glued to each other across a side pair (the two faces sharing a blade
// edge of w1 lie on two faces of w2 sharing one of its blade edges: collapsing either alone
// would glue the other to itself) at once: both hexes go, the shared faces with them; each
// wedge's other side pair is glued as collapse_wedge glues it and its base diagonal merged. A
// base face on the surface loses its quad; an interior one makes the previous hex a wedge
// (step.next, then step.second). step.resolved when both bases were surface quads. Refused
// (invalid_argument, nothing changed) as collapse_wedge refuses; unsupported when the wedges are
// glued across a third face or a base chord goes on into a wedge.
Status collapse_wedge_pair(Stc& s, const Wedge& w1, const Wedge& w2, const WedgeOptions& o,
                           WedgeStep& step, Diag& d);

// Collapses a knot of 2 to 8 wedges glued to each other at once: every hex goes; the side faces,
// paired in each wedge (a-b, c-d) and linked across, form paths between faces outside the knot,
// whose two ends are glued (what collapsing the wedges one by one would glue), and closed paths
// go; every base diagonal is merged; a base on the surface loses its quad, one on a hex outside
// opens the next wedge (step.next, step.second: the first two), two bases facing each other go.
// With o.fold_knot_faces, a base may lie on a side of the knot: the path through that side ends
// at the base, which collapses, so the outside face at the path's other end folds and its hex is
// a new wedge; and a face of another hex whose two diagonal nodes the merges join folds too
// (that hex and the one across become wedges, or its surface quad goes), unless that leaves
// more wedges than the knot had (invalid_argument). Validated like every step (refused or
// undone: nothing changed); unsupported when a side lies on a z face, a base on a side (without
// fold_knot_faces, or off the paths), a hex would get two wedge faces, or a base chord goes on
// into a wedge outside the knot.
Status collapse_wedge_knot(Stc& s, const Wedge* ws, size_t n, const WedgeOptions& o,
                           WedgeStep& step, Diag& d);

// A resolution (collapse or drive repeated until the surface): totals.
struct ResolveReport {
  uint32_t steps = 0;
  int32_t hexes_delta = 0;
  LoopCase last_case = LoopCase::none;  // the case when the surface was reached
  uint32_t degree2_max = 0, degree2_final = 0;
  Wedge last;        // the wedge being moved when it stopped (stuck or failed)
  bool resolved = false;
};

// Collapses w until it reaches the surface (the hex count drops by the length of the rest of its
// base chord). A failing step leaves the STC as it was before that step and returns its status.
Status collapse_to_surface(Stc& s, const Wedge& w, const WedgeOptions& o, ResolveReport& r,
                           Diag& d);

// ---- Driving (drive.cpp) ------------------------------------------------------------------------

// A way to drive a wedge (Figure 13): faces f1 (holding blade edge 1) and f2 (blade edge 2)
// that share the edge apex-new_apex; they are broken and a hex is put between their halves.
struct DriveCandidate {
  HalfFaceId f1, f2;       // one side of each face (the side met first from the z0 side)
  NodeId new_apex;         // the other node of the shared edge: the next wedge's apex
  NodeId new_end[2];       // the next wedge's blade ends (the fourth nodes of f1 and f2)
  uint16_t pos1 = 0, len1 = 0, pos2 = 0, len2 = 0;  // 1-based positions among the interior
                                                    // faces around each blade edge, from the
                                                    // z0 side, and their numbers
  double side = 0.5;       // (pos1/(len1+1) + pos2/(len2+1)) / 2: above 0.5 toward z2 (left)
  DriveDirection direction = DriveDirection::straight;
  // The new hex would share two faces with one hex (a half of each cut face on the same side
  // belongs to one hex): a degree-2 2-cell forms. Happens where the blade wraps a hex corner.
  bool doublet = false;
};

constexpr uint32_t kMaxDriveCandidates = 32;

struct DriveCandidates {
  bool can_open = false;   // the blade lies on the surface: open_face resolves the wedge
  // Opening would leave a surface node with two quads (the new quad and one old quad sharing
  // two edges, the paper's "triangle-like" quads of Figure 16): the blade wraps a surface quad's
  // corner.
  bool open_doublet = false;
  uint32_t count = 0;
  DriveCandidate c[kMaxDriveCandidates];
  // Indices into c, -1 when there is none. They are chosen among the candidates without a
  // doublet when there are any.
  int32_t straight = -1, left = -1, right = -1;
};

// Enumerates the ways to drive w. No candidate and !can_open is Figure 13 (right): stuck.
Status drive_candidates(const Stc& s, const Wedge& w, DriveCandidates& out, Diag& d);

// Chooses the candidate of each drive: the host's callback if given (its index, or -1 to stop,
// reported as stuck); else the first candidate that breaks a target face (faces given by their
// nodes, in any order); else the drive's entry of `sequence` (drives numbered from 0 after the
// opening; beyond its end: `direction`). A direction with no candidate is stuck (no fallback, so
// the host gets what it asked for). open_edges uses only the callback (with a wedge whose hex is
// invalid and whose apex and blade ends are n2, n1, n3) and the targets; otherwise it takes the
// central pair, usually the only one.
typedef int (*DriveChooser)(void* user, const Stc& s, const Wedge& w, const DriveCandidates& c);
struct DrivePolicy {
  DriveDirection direction = DriveDirection::straight;
  const DriveDirection* sequence = nullptr;
  size_t sequence_len = 0;
  DriveChooser choose = nullptr;
  void* user = nullptr;
  const Quad4* targets = nullptr;
  size_t num_targets = 0;
  // Take candidates that form a degree-2 2-cell (DriveCandidate::doublet) and openings that
  // leave a node of surface valence two (DriveCandidates::open_doublet, and open_edges on two
  // sides of one quad). Off: such a wedge is stuck unless a clean way exists (the host's
  // callback may still pick a doublet).
  bool allow_doublets = false;
};
// The index the policy picks for step `step`, or -1.
int32_t choose_drive(const Stc& s, const Wedge& w, const DriveCandidates& c,
                     const DrivePolicy& p, uint32_t step);

// Opens the surface edges n2-n1 and n2-n3 (sharing node n2; each in two surface quads) into a
// new surface quad: n2 is split in two along two interior faces holding the edges and sharing an
// interior edge n2-m (chosen by the policy among the candidates, step 0), and the hex inserted
// between the halves is a wedge with apex m (step.next). The reverse of the last collapse_wedge
// step. wedge_stuck when no pair of faces fits; invalid_argument when n1, n2, n3 lie on one
// surface quad (it and the new quad would share two edges), unless p.allow_doublets.
Status open_edges(Stc& s, NodeId n1, NodeId n2, NodeId n3, const DrivePolicy& p,
                  const WedgeOptions& o, WedgeStep& step, Diag& d);

// Drives w one hex (the reverse of collapse_wedge): with candidate c (from drive_candidates),
// the apex is split along c.f1 and c.f2 and a hex is inserted; it is the new wedge (step.next).
Status drive_wedge(Stc& s, const Wedge& w, const DriveCandidate& c, const WedgeOptions& o,
                   WedgeStep& step, Diag& d);

// Opens the z face of a wedge whose apex is pinched on the surface (candidates.can_open) into a
// surface quad: the reverse of collapse_face on a surface quad. The wedge is resolved.
Status open_face(Stc& s, const Wedge& w, const WedgeOptions& o, WedgeStep& step, Diag& d);

// Drives w, step by step, choosing by the policy. When the blade reaches the surface it is opened
// (open_face), unless that would leave a valence-2 surface node and a doublet-free way to drive
// on exists: then the wedge is driven on along the surface. Choosing by the
// policy (its drives numbered from 0 in this call; WedgeStep.index from first_step). Stuck (Figure 13): wedge_stuck naming the wedge, apex
// and blade; r.last is where it stopped. In both failure cases the steps already taken stay:
// refine() undoes them.
Status drive_to_surface(Stc& s, const Wedge& w, const DrivePolicy& p, uint32_t first_step,
                        const WedgeOptions& o, ResolveReport& r, Diag& d);

// ---- Degree-2 2-cells (degree2.cpp) -------------------------------------------------------------

struct Degree2Count {
  uint32_t two_cells = 0;  // interior 2-cells (cycles) with two hex edges: two hexes sharing two
                           // faces around an interior mesh edge
  uint32_t hex_pairs = 0;  // distinct hex pairs sharing two or more faces (hexcheck.py's figure)
  // Filled only with_digons: pairs of distinct faces sharing the two edges at one of their
  // corners (a digon in that node's link: hexcheck.py, building links from node pairs, rejects
  // the node). They come with degree-2 2-cells (the third faces of the two hexes at each end of
  // the shared edge) and stay when only the pair is pillowed. A sort of all face corners.
  uint32_t face_digons = 0;
  uint32_t surface_digons = 0;  // of those, both faces on the surface (two surface quads)
};
// Needs s.dual_valid. Linear time without digons.
Status count_degree2(const Stc& s, Degree2Count& out, Diag& d, bool with_digons = false);

// Pillows the set of hexes (Mitchell & Tautges): every node on the set's boundary gets an inner
// copy (half way toward the set's hexes' centres) used by the set, and one new hex joins each
// boundary face of the set to its copy: a new closed sheet around the set. Every edge of the
// boundary gains one hex around it; the surface is unchanged. A wedge in the set stays a wedge
// (its open z face is no boundary face) on the inner copies; the set's boundary must be a closed
// surface (each edge in two boundary faces), and the result is validated as every step is.
Status pillow_hexes(Stc& s, const HexId* set, size_t n, const WedgeOptions& o, WedgeStep& step,
                    Diag& d);
Status pillow_hex(Stc& s, HexId h, const WedgeOptions& o, WedgeStep& step, Diag& d);

// Removes every degree-2 2-cell (degree2.cpp says why this way): for two hexes sharing two faces
// around edge e, three hexes of the chord column of one of them along the axis of e (the hex and
// its neighbours across its faces perpendicular to e) are pillowed, which gives e three hexes and
// leaves no two faces sharing two edges. One segment per pair, the dual rebuilt after each.
// *found gets the count at the start, *pillows the segments pillowed. Then every face digon left
// (count_degree2) with an interior face is removed by pillowing the two hexes across that face.
// unsupported when neither hex of a pair has such a segment (a surface face across, a wedge or
// the other hex in it), or a digon is of two surface quads (only a surface change removes it).
Status remove_degree2(Stc& s, const WedgeOptions& o, uint32_t* found, uint32_t* pillows,
                      Diag& d);

// ---- Resolution after weaving (resolve.cpp) -----------------------------------------------------
//
// The weave leaves each wedge as a hex with a degenerate open z face (its base sheetchords are
// "joined" only in that the z face is folded onto itself; the primal core stores no self-link, so
// there is nothing to un-join: Figure 11 upper left is the state the weave hands over). Each wedge
// is then moved to the surface by driving (opening the blade edges, Figure 12) or collapsing
// (along the base chord, Figure 11), one hex per step, validated after every step.

enum class ResolveStrategy : uint8_t {
  drive_then_collapse = 0,  // drive; when stuck (Figure 13), undo the drive and collapse
  collapse_only = 1,
  drive_only = 2,           // fails (wedge_stuck, naming the wedge) when a drive is stuck
};
const char* resolve_strategy_name(ResolveStrategy s);

struct ResolveOptions {
  ResolveStrategy strategy = ResolveStrategy::drive_then_collapse;
  DrivePolicy policy;        // how drives choose among candidates (default: straight)
  WedgeOptions wedge;        // validate after every step (default on)
  bool remove_degree2 = true;
  // When no drive without a degree-2 2-cell gets through, try again accepting them (they are
  // removed after all wedges are resolved).
  bool retry_with_doublets = true;
  // The input surface must stay as it is: when resolving the wedges changes it (a wedge that
  // reaches the surface collapses or opens a surface quad), the STC is restored and the call
  // fails with `unsupported`, naming the wedges. Wedges that meet each other inside (the
  // collapse of one running into the blade of the other) resolve without a surface change; a
  // resolution that changed it is handed to restore_input_surface (below) first.
  bool preserve_surface = false;
  // When the boundary changed: its input nodes go back to their input coordinates exactly and
  // its new nodes onto the input surface (geom::place_on_input_surface), before compaction.
  bool place_surface_nodes = true;
  // When resolving the wedges one at a time fails (a knot: wedges glued to each other), the
  // knot search (resolve.cpp) from the start: single steps of any wedge (collapse, open, drive
  // by any of up to four candidates), a glued pair or knot collapsed at once, and at most two
  // pillows on a path (the hex a collapse would glue to itself, or the whole volume under its
  // surface, also tried when degree-2 2-cells are left at the end), depth first with the bound
  // on steps deepened from 1 to
  // search_depth (0: four a wedge plus four), each step validated as o.wedge says and undone
  // when the path fails; a path ends when no wedge is left and the rest of the resolution
  // (degree-2 removal, the strict check, preserve_surface) succeeds. search_trials bounds the
  // steps tried (0: no search); it counts work, not time. Each step costs about the hex count
  // (validation), so on larger meshes the bound is search_work / hexes when that is smaller (at
  // least 16).
  uint32_t search_trials = 2000;
  uint32_t search_depth = 0;
  uint32_t search_work = 200000;
  // The knot search's knot collapses fold faces (WedgeOptions::fold_knot_faces; o.wedge's own
  // setting is not used by the search). Off by default: on the 74 plantri surfaces (`stc weave`
  // tests closings with the search) it made no more meshes valid and changed 2 of the 72
  // (c3_F14_00003: 3 hexes -> 44, 7 inverted; inverted hexes 157 -> 163 in all); with three
  // more moves tried as well (the connected parts of a knot, a pillow of a hex on two wedge
  // faces, a whole resolve_one of a wedge) 13 changed (157 -> 264). With all four, the knots
  // of cube_coarse and sphere_coarse found no path in 20,000 trials.
  bool knot_folds = false;
  // When the one-at-a-time pass and the knot search leave wedges: the last resort,
  // reweave_cavity (stc/wedge/cavity.h, default CavityOptions): the hexes around the wedges are
  // replaced by a wedge-free weave of the cavity they fill (the input surface is kept).
  bool reweave_cavity = false;
  // Its CavityOptions::total: a host's time limits as absolute deadlines (unset: none), so the
  // cavity gets what is left of them when the resolution before it is done.
  TimeLimit cavity_limit;
};

// A surface quad of the input that the resolution removed or changed, or one it added.
struct SurfaceChange {
  Quad4 quad;
  bool added = false;   // false: an input quad collapsed away (or altered); true: new
};

// The counters of a ResolutionReport that the resolution steps change. They are a base of the
// report so that the knot search saves them before a step and puts them back when the step is
// undone (so the report tells only the path taken) with one assignment each.
struct ResolutionCounts {
  uint32_t collapsed = 0;        // wedges resolved by collapsing to the surface
  uint32_t driven = 0;           // wedges resolved by driving to the surface
  uint32_t met = 0;              // wedges resolved by meeting another wedge
  uint32_t drives_undone = 0;    // stuck drives undone before collapsing
  uint32_t steps = 0;            // collapse and drive steps (pillows not included)
  uint32_t cases[4] = {};        // surface events by LoopCase (index 1..3)
  uint32_t degree2_max = 0;      // the most degree-2 2-cells seen after a step
  uint32_t quads_collapsed = 0;  // surface quads collapsed by a wedge reaching the surface
  uint32_t quads_opened = 0;     // surface quads opened by a driven wedge's blade
  uint32_t pillows_before = 0;   // pillows on the knot search's path (a hex, or the whole
                                 // volume under its surface), not those of remove_degree2
  int32_t hexes_delta = 0;
};

struct ResolutionReport : ResolutionCounts {
  explicit ResolutionReport(Alloc& a = default_alloc()) : changes(a), left(a) {}
  uint32_t wedges = 0;           // wedges present at the start
  uint32_t degree2_found = 0, degree2_removed = 0, pillows = 0;
  // The boundary against the input quads (as node sets): input quads no longer on it
  // (collapsed, or with a node merged into another) and boundary quads that are not input quads.
  uint32_t quads_removed = 0, quads_added = 0;
  // Nodes of the changed boundary put back on the input surface (place_surface_nodes): input
  // nodes the operations had moved, restored exactly; other boundary nodes, projected.
  uint32_t surface_nodes_restored = 0, surface_nodes_placed = 0;
  // Steps the validator refused (a primitive's invalid_stc: the step undone, the next choice
  // tried), over the whole call, the knot search's undone paths and restore_input_surface's
  // steps (preserve_surface) included; and resolutions whose end state (no wedge left) the
  // final strict check refused, or whose restored surface restore_input_surface's final check
  // refused (undone likewise). Neither is an error of the call: when no valid way is found it
  // fails wedge_stuck, never invalid_stc.
  uint32_t invalid_steps_undone = 0;
  uint32_t invalid_finishes = 0;
  bool searched = false;         // one at a time failed and the knot search ran
  uint32_t search_trials = 0;    // steps the knot search tried
  // reweave_cavity resolved the wedges: the cavity's hexes removed and the new ones (else 0).
  uint32_t cavity_removed = 0, cavity_added = 0;
  Vec<SurfaceChange> changes;    // every quad removed or added, in a deterministic order
  Wedge failed;                  // the wedge being resolved when it failed (hex invalid: none)
  // What the one-at-a-time pass had done when it ended (on failure its steps are undone, and the
  // counts above are the knot search's when it ran): the figures a caller reports as done so far.
  ResolutionCounts pass;
  // On failure, the wedges the message names: those left when the pass stopped, in hex order,
  // the first the one whose failure it reports (ids of that state, as the message gives them);
  // when a preserved surface refused a resolution, the wedges of s. Empty on success.
  Vec<Wedge> left;
};

// Resolves every wedge of s (find_wedges, in hex order, one at a time), then removes degree-2
// 2-cells and interior face digons, compacts s (ids renumbered) and checks it strictly. When
// that fails, the knot search (o.search_trials) starts again from s as it was. On failure s is
// as it was, and the message is that of the one-at-a-time pass. A step the validator refuses is
// undone and the next choice tried (r.invalid_steps_undone); a valid input never gets
// invalid_stc: a resolution that finds no valid way fails wedge_stuck (or unsupported).
Status resolve_wedges(Stc& s, const ResolveOptions& o, ResolutionReport& r, Diag& d);

// ---- Coarsening and refining a completed mesh (refine_coarsen.cpp) ------------------------------

struct EditOptions {
  WedgeOptions wedge;
  // Collapse: which diagonal of the face (0, 1), or -1 to try 0 then 1.
  int32_t diagonal = -1;
  // Refine: how the wedge is driven.
  DrivePolicy policy;
  bool remove_degree2 = true;
  // Node placement: moved and new surface nodes are projected onto the surface as it was before
  // the operation (feature nodes, where surface normals differ by more than feature_angle
  // degrees, keep their place); then the boundary nodes of the affected region are relaxed
  // along that surface (kept only where no hex gets worse than the region's worst), and the
  // interior nodes within `rings` hex rings of the changed nodes are smoothed by smooth_mesh.
  bool place_nodes = true;
  uint32_t rings = 2;
  uint32_t boundary_relax_iterations = 10;
  double feature_angle = 30.0;
  geom::SmoothOptions smooth;
  // Drop removed hexes and unused nodes at the end (ids change; the report's ids are from
  // before compaction).
  bool compact = true;
};

struct EditReport {
  uint32_t hexes_before = 0, hexes_after = 0;
  uint32_t quads_before = 0, quads_after = 0;
  uint32_t sheets_before = 0, sheets_after = 0, sheets_max = 0, sheets_min = 0;
  uint32_t loops_before = 0, loops_after = 0;
  uint32_t steps = 0;               // operations, including pillows
  uint32_t wedges_formed = 0;
  LoopCase first_case = LoopCase::none;  // at the first surface event (face collapsed/opened)
  LoopCase last_case = LoopCase::none;   // when the wedge reached the surface again
  uint32_t degree2_max = 0;         // the most degree-2 2-cells seen after a step
  uint32_t degree2_found = 0, degree2_removed = 0, pillows = 0;  // pillows: segments pillowed
  uint32_t diagonal = 0;            // coarsen: the diagonal used
  double min_sj_before = 0, min_sj_after = 0, min_sj_region = 0;
  uint32_t inverted_after = 0;
  double max_surface_distance = 0;  // of the boundary nodes from the old surface
  uint32_t region_nodes = 0;        // nodes smoothed
  // Refine when stuck: where the wedge stopped (ids of the state when it stopped, before the
  // undo) and how many drive steps were taken.
  HexId stuck_hex;
  NodeId stuck_apex;
  uint32_t stuck_step = 0;
};

// Coarsen (issue 7 item 1): collapses the face on `side` (a surface face: one wedge; an interior
// face: two, collapsed one after the other) and the wedges until the surface, removing the whole
// chord through the face; removes degree-2 2-cells; places the nodes. On failure (both diagonals
// refused, or the result not a valid mesh) the STC is unchanged.
Status coarsen(Stc& s, HalfFaceId side, const EditOptions& o, EditReport& r, Diag& d);

// Refine (item 2): opens surface edges n2-n1, n2-n3 into a face and drives the wedge by
// o.policy until it reaches the surface; removes degree-2 2-cells; places the nodes. Stuck:
// wedge_stuck, r.stuck_* say where, and the STC is unchanged.
Status refine(Stc& s, NodeId n1, NodeId n2, NodeId n3, const EditOptions& o, EditReport& r,
              Diag& d);

// The half-face of Exodus element `elem` (1-based) side `side` (1..6), checked against s.
Status face_from_exodus(const Stc& s, uint32_t elem, uint32_t side, HalfFaceId* out, Diag& d);

// Drops removed hexes and the nodes no hex or quad uses (ids renumbered in order), rebuilds
// the dual.
Status compact_stc(Stc& s, Diag& d);

// The live hexes of s as a Mesh (nodes used by them, renumbered in order; hexes grouped by
// block, with the block infos of `blocks_from` when given, else one block 1). Quads are not
// copied (they are the mesh's boundary).
Status stc_to_mesh(const Stc& s, const Mesh* blocks_from, Mesh& out, Diag& d);

// ---- Restoring the input surface (restore.cpp) --------------------------------------------------
//
// After a resolution that changed the boundary (ResolutionReport::changes), pairs of surface
// changes are undone by moves whose wedge runs from one changed site to another: an input quad
// a,b,c,d collapsed into node v (a and c merged) comes back by open_edges(b, v, d) (the new node
// takes the unused id of c), an added quad goes by collapse_face; the wedge that starts there is
// driven (or, from a collapse, collapsed) by a bounded depth-first search until it reaches the
// surface where the change it makes undoes another site; the search is best first over the
// wedge-free states these moves reach. When the plain mesh has no such path, the search runs
// again from a pillow of the whole volume under its surface.
// Measured (plantri survey, `stc weave --preserve-surface`): 9 of 74 surfaces are bounded by
// their input quads, one of them (c3_F14_00010, 71 hexes) by this restore; on the meshes of
// 2-5 hexes every wedge reaches the surface in one step, and the moves trade one changed pair
// for another (best 4-8 changed quads left). 4000 trials instead of 1000, paths of 12 steps
// with 8 drives a step, or a second start on a path (two wedges meeting) restored none more
// of 5-8 sampled surfaces.

struct RestoreOptions {
  uint32_t max_trials = 1000;    // steps tried in all, over every attempt (each validated)
  uint32_t max_path = 8;         // steps of one wedge after the step that made it
  uint32_t drives_per_step = 4;  // drive candidates tried at each step, nearest target first
  // The search is best first over the wedge-free states the moves reach (fewest changed quads
  // first); each start-and-path move is tried from each state expanded.
  bool pillow_fallback = true;   // search again from a pillow of the whole volume
  // While one wedge is out, another start may be made on its path (two wedges then meet, or
  // collapse as a pair or knot).
  bool second_start = false;
};

struct RestoreReport {
  uint32_t changes_start = 0;    // changed quads (removed + added) at the start
  uint32_t changes_left = 0;     // the fewest reached (0 on success)
  uint32_t moves = 0;            // moves (a start and its wedge path) on the way to that state
  uint32_t trials = 0;           // steps tried
  uint32_t longest_path = 0;     // most steps of a restoring wedge path
  uint32_t relabels = 0;         // new nodes given the unused id of an input node
  bool pillowed = false;         // the kept attempt started from a pillow of the volume
  // Steps (starts, wedge moves, relabellings, the pillow of the volume) the validator refused,
  // each undone and the next choice tried; and restored states the final check refused (then
  // the call fails with s as it was). resolve_wedges adds both to its own figures.
  uint32_t invalid_steps_undone = 0;
  uint32_t invalid_finishes = 0;
};

// Restores the input surface of a wedge-free STC s whose boundary differs from `input_quads`
// (node ids below input_nodes are the input's; input_xyz their coordinates). On success the
// boundary quads equal the input quads as node sets, the input surface nodes are at their input
// coordinates, no wedge is left (degree-2 2-cells may be: the caller removes them). On failure
// (unsupported, naming what is left) s is as it was. Bounded by o.max_trials.
Status restore_input_surface(Stc& s, const IdVec<QuadId, Quad4>& input_quads, uint32_t input_nodes,
                             const IdVec<NodeId, Vec3>& input_xyz, const WedgeOptions& wo,
                             const RestoreOptions& o, RestoreReport& r, Diag& d);

}  // namespace stc
