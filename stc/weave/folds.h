// Folds of a hex mesh or a woven STC: pairs of distinct quad faces that share two edges meeting
// at a node (three nodes a-v-b in both), which a good hex mesh never has; counted to see where
// the weave makes the knots its wedges end in.
#pragma once
#include <cstddef>
#include <cstdint>

#include "stc/core/status.h"
#include "stc/core/vec.h"
#include "stc/dual/stc.h"
#include "stc/mesh/mesh.h"
#include "stc/weave/front.h"

namespace stc {

// One fold: faces are numbered by first appearance as (hex, local face) in hex order; v is the
// node where the two shared edges (a, v), (v, b) meet.
struct Fold {
  uint32_t hex_a, face_a;  // a hex side carrying the first face
  uint32_t hex_b, face_b;  // a hex side carrying the second
  NodeId a, v, b;
};

struct FoldCount {
  size_t faces = 0;            // distinct faces (sets of four nodes)
  size_t degenerate_faces = 0; // faces repeating a node (a wedge's collapsed side), not counted
  size_t folds = 0;            // pairs of distinct faces sharing two edges at a node
  size_t same_hex = 0;         // of those, both faces sides of one hex (a degenerate hex)
  size_t boundary_both = 0;    // both faces in one hex only (boundary or front faces)
  size_t boundary_one = 0;     // exactly one of them in one hex only
  size_t apex_nodes = 0;       // distinct nodes v of the folds
  size_t apex_surface = 0;     // of those, nodes below `surface_nodes` (input surface nodes)
  size_t duplicate_hexes = 0;  // pairs of hexes with the same eight nodes
  size_t max_node_hexes = 0;   // most hexes at one node
};

// Counts the folds of hexes[0..nh) whose corners are mapped through map (map[n] is the node n
// stands for; null: identity; nodes < num_nodes). list, when not null, gets every fold not of
// one hex (at most list_cap). Deterministic. Only running out of memory fails.
Status count_folds(const Hex8* hexes, size_t nh, const NodeId* map, size_t num_nodes,
                   size_t surface_nodes, FoldCount& out, Vec<Fold>* list, size_t list_cap,
                   Alloc& a, Diag& d);

// count_folds over the live hexes of s (nodes as they are).
Status count_stc_folds(const Stc& s, size_t surface_nodes, FoldCount& out, Vec<Fold>* list,
                       size_t list_cap, Diag& d);

// Where a weave makes its folds (developer knob STC_WEAVE_FOLDS, weave.cpp's Weaver::step):
// after each operation the folds of the woven hexes (not of one hex; nodes through the front's
// merges) are counted again and the change is put on the operation's kind. An operation of a
// way or closing that is later undone (the hexes drop below its count) is taken off again, so
// the totals are those of the kept weave, up to operations that add no hex just before an undo.
// A full recount per step: for surfaces of a few thousand hexes at most.
struct FoldTrace {
  explicit FoldTrace(Alloc& a = default_alloc()) : log(a), map(a), list(a) {}
  struct Entry {
    uint32_t hexes_after;
    uint8_t kind;
    int32_t delta;
  };
  Vec<Entry> log;
  Vec<NodeId> map;
  Vec<Fold> list;
  size_t last = 0;  // folds counted after the last step
  size_t last_hexes = 0;
};
Status fold_trace_step(FoldTrace& t, const Front& f, const Stc& out, OpKind kind, Diag& d);
// Folds per operation kind of the kept steps (by_kind[kOpKinds]), and the total.
size_t fold_trace_totals(const FoldTrace& t, long* by_kind);

}  // namespace stc
