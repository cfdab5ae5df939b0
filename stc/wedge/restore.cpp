// Restoring the input surface after a resolution that changed it (issue 5 item 4): pairs of
// changed surface sites joined by a wedge opened at one and driven or collapsed to the other.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "stc/wedge/wedge.h"

namespace stc {

namespace {

// STC_RESTORE_TRACE prints what each attempt found (stderr); it changes nothing.
bool trace() {
  static const bool t = getenv("STC_RESTORE_TRACE") != nullptr;
  return t;
}

struct Key {
  uint32_t n[4];
  bool operator<(const Key& o) const { return memcmp(n, o.n, sizeof n) < 0; }
  bool operator==(const Key& o) const { return memcmp(n, o.n, sizeof n) == 0; }
};

Key key_of(const Quad4& q) {
  Key k;
  for (int i = 0; i < 4; ++i) k.n[i] = q.n[i].idx();
  std::sort(k.n, k.n + 4);
  return k;
}

// The chooser open_edges calls: the candidate numbered in *user, when there is one.
int pick_index(void* user, const Stc&, const Wedge&, const DriveCandidates& c) {
  const uint32_t k = *static_cast<const uint32_t*>(user);
  return k < c.count ? int(k) : -1;
}

enum class Mode : uint8_t { any = 0, collapse = 1, drive = 2 };

class Restorer {
 public:
  Restorer(Stc& s, const IdVec<QuadId, Quad4>& in, uint32_t input_nodes,
           const IdVec<NodeId, Vec3>& xyz, const WedgeOptions& wo, const RestoreOptions& o,
           RestoreReport& r)
      : s_(s), in_(in), input_nodes_(input_nodes), xyz_(xyz), wo_(wo), o_(o), r_(r),
        keys_(s.alloc()), on_input_(s.alloc()), used_(s.alloc()), dist_(s.alloc()),
        queue_(s.alloc()), open_(s.alloc()), seen_(s.alloc()),
        path_seen_(s.alloc()) {}

  Status init(Diag& d) {
    if (!keys_.reserve(in_.size()) || !on_input_.assign(input_nodes_, uint8_t(0)))
      return d.fail(Status::out_of_memory, "out of memory restoring the surface");
    for (QuadId q : in_.ids()) {
      (void)keys_.push_back(key_of(in_[q]));
      for (int i = 0; i < 4; ++i)
        if (in_[q].n[i].idx() < input_nodes_) on_input_[in_[q].n[i].idx()] = 1;
    }
    std::sort(keys_.begin(), keys_.end());
    return Status::ok;
  }

  // Changed quads: input quads not on the boundary plus boundary quads not in the input.
  uint32_t changes() const {
    uint32_t added = 0, matched = 0;
    for (QuadId q : s_.quad_nodes.ids()) {
      if (is_input(s_.quad_nodes[q])) ++matched;
      else ++added;
    }
    return added + (uint32_t(keys_.size()) - matched);
  }

  // Best first over wedge-free states: the state with the fewest changed quads (the earliest
  // of equals) is expanded by every start and every wedge path from it; each distinct state a
  // path ends in is kept (up to kOpen, the worst dropped). *done: s has the input surface.
  Status attempt(uint32_t trials, bool* done, Diag& d) {
    *done = false;
    trials_left_ = trials;
    best_moves_ = 0;
    open_.clear();
    seen_.clear();
    for (uint32_t k = 0; k < kOpen; ++k) slot_used_[k] = false;
    best_ = changes();
    if (best_ == 0) {
      *done = true;
      return Status::ok;
    }
    STC_TRY(keep_state(best_, 0, d));
    while (!open_.empty() && trials_left_ > 0) {
      size_t pick = 0;
      for (size_t i = 1; i < open_.size(); ++i)
        if (open_[i].changes < open_[pick].changes ||
            (open_[i].changes == open_[pick].changes && open_[i].seq < open_[pick].seq))
          pick = i;
      const Open st = open_[pick];
      open_[pick] = open_.back();
      open_.pop_back();
      STC_TRY(slot(st.slot).restore(s_, d));
      slot_used_[st.slot] = false;
      moves_ = st.moves;
      if (trace() && st.changes <= 4) print_changes();
      starts_ok_ = leaves_ = dead_ends_ = deepest_ = 0;
      best_leaf_ = 0xffffffffu;
      const uint32_t t0 = trials_left_;
      bool ok = false;
      STC_TRY(try_starts(&ok, d));
      if (trace())
        fprintf(stderr, "  state of %u changed (%u moves): %u starts made, %u leaves (best %d "
                "changed), %u dead ends, deepest %u, %u trials, %zu open\n", st.changes,
                st.moves, starts_ok_, leaves_, best_leaf_ == 0xffffffffu ? -1 : int(best_leaf_),
                dead_ends_, deepest_, t0 - trials_left_, open_.size());
      if (ok) {
        *done = true;
        return Status::ok;
      }
    }
    return Status::ok;
  }
  // The fewest changed quads reached, and the moves that reached them.
  uint32_t best() const { return best_; }
  uint32_t moves() const { return best_moves_; }
  // The trace's listing of the changed quads of s (nodes 1-based; * after a node that is no
  // input surface node, ? after an input node no hex or quad uses).
  void print_changes() {
    Diag scratch;
    if (mark_used(scratch) != Status::ok) return;
    const auto pr = [&](const Quad4& q) {
      for (int i = 0; i < 4; ++i)
        fprintf(stderr, " %u%s", q.n[i].idx() + 1,
                !input_node(q.n[i]) ? "*" : used_[q.n[i].idx()] ? "" : "?");
      fprintf(stderr, ";");
    };
    fprintf(stderr, "    removed:");
    for (QuadId iq : in_.ids())
      if (!is_present(in_[iq])) pr(in_[iq]);
    fprintf(stderr, "\n    added:");
    for (QuadId q : s_.quad_nodes.ids())
      if (!is_input(s_.quad_nodes[q])) pr(s_.quad_nodes[q]);
    fprintf(stderr, "  (%u hexes)\n", count_live_hexes(s_));
  }
  ~Restorer() {
    for (uint32_t k = 0; k < built_; ++k) slot(k).~StcSnapshot();
  }

  // Input surface nodes back at their input coordinates.
  void place_input_nodes() {
    for (QuadId q : s_.quad_nodes.ids())
      for (int i = 0; i < 4; ++i) {
        const NodeId v = s_.quad_nodes[q].n[i];
        if (v.idx() < input_nodes_ && v.idx() < xyz_.size()) s_.node_xyz[v] = xyz_[v];
      }
  }

 private:
  bool is_input(const Quad4& q) const {
    const Key k = key_of(q);
    const Key* it = std::lower_bound(keys_.begin(), keys_.end(), k);
    return it != keys_.end() && *it == k;
  }
  bool input_node(NodeId v) const { return v.idx() < input_nodes_ && on_input_[v.idx()]; }

  Status mark_used(Diag& d) {
    if (!used_.assign(s_.node_xyz.size(), uint8_t(0)))
      return d.fail(Status::out_of_memory, "out of memory restoring the surface");
    for (HexId h : s_.hex_nodes.ids())
      if (s_.hex_flags[h] & kHexAlive)
        for (int i = 0; i < 8; ++i) used_[s_.hex_nodes[h].n[i].idx()] = 1;
    for (QuadId q : s_.quad_nodes.ids())
      for (int i = 0; i < 4; ++i) used_[s_.quad_nodes[q].n[i].idx()] = 1;
    return Status::ok;
  }

  void rename(NodeId from, NodeId to) {
    for (HexId h : s_.hex_nodes.ids())
      if (s_.hex_flags[h] & kHexAlive)
        for (int i = 0; i < 8; ++i)
          if (s_.hex_nodes[h].n[i] == from) s_.hex_nodes[h].n[i] = to;
    for (QuadId q : s_.quad_nodes.ids())
      for (int i = 0; i < 4; ++i)
        if (s_.quad_nodes[q].n[i] == from) s_.quad_nodes[q].n[i] = to;
    s_.node_xyz[to] = xyz_[to];
    used_[from.idx()] = 0;
    used_[to.idx()] = 1;
    ++r_.relabels;
  }

  // Exchanges the ids of two nodes (both input ids) in every live hex and quad.
  void swap_ids(NodeId a, NodeId b) {
    for (HexId h : s_.hex_nodes.ids())
      if (s_.hex_flags[h] & kHexAlive)
        for (int i = 0; i < 8; ++i) {
          NodeId& n = s_.hex_nodes[h].n[i];
          n = n == a ? b : n == b ? a : n;
        }
    for (QuadId q : s_.quad_nodes.ids())
      for (int i = 0; i < 4; ++i) {
        NodeId& n = s_.quad_nodes[q].n[i];
        n = n == a ? b : n == b ? a : n;
      }
    s_.node_xyz[a] = xyz_[a];
    s_.node_xyz[b] = xyz_[b];
  }

  // A boundary quad that is not an input quad, with one node y that is no input surface node
  // and three nodes of an input quad whose fourth node no hex or quad uses: y takes that id (the
  // node an earlier collapse merged away). A renaming only; the dual is rebuilt and checked.
  Status relabel(Diag& d, bool renamed = false) {
    STC_TRY(mark_used(d));
    bool any = renamed;
    for (bool changed = true; changed;) {
      changed = false;
      for (QuadId q : s_.quad_nodes.ids()) {
        const Quad4 qd = s_.quad_nodes[q];
        if (is_input(qd)) continue;
        int foreign = -1, count = 0;
        for (int i = 0; i < 4; ++i)
          if (!input_node(qd.n[i])) {
            foreign = i;
            ++count;
          }
        if (count != 1) continue;
        for (QuadId iq : in_.ids()) {
          const Quad4& t = in_[iq];
          int hit = 0, miss = -1;
          for (int i = 0; i < 4; ++i) {
            bool in = false;
            for (int j = 0; j < 4; ++j) in |= j != foreign && qd.n[j] == t.n[i];
            if (in) ++hit;
            else miss = i;
          }
          if (hit != 3 || miss < 0 || used_[t.n[miss].idx()]) continue;
          rename(qd.n[foreign], t.n[miss]);
          changed = any = true;
          break;
        }
      }
    }
    if (!any) return Status::ok;
    STC_TRY(build_wedge_dual(s_, d));
    if (wo_.validate) STC_TRY(check_wedge_state(s_, d));
    return Status::ok;
  }

  // Hex-edge distance of every node from the kept nodes of restorable collapse sites.
  Status target_distances(Diag& d) {
    STC_TRY(mark_used(d));
    const uint32_t nn = uint32_t(s_.node_xyz.size());
    if (!dist_.assign(nn, 0xffffffffu))
      return d.fail(Status::out_of_memory, "out of memory restoring the surface");
    queue_.clear();
    for (QuadId iq : in_.ids()) {
      const Quad4& t = in_[iq];
      if (is_present(t)) continue;
      for (int k = 0; k < 2; ++k) {
        const NodeId x = t.n[k], z = t.n[k + 2];
        if (used_[x.idx()] == used_[z.idx()]) continue;
        const NodeId v = used_[x.idx()] ? x : z;
        if (dist_[v.idx()] != 0) {
          dist_[v.idx()] = 0;
          if (!queue_.push_back(v.idx())) return d.fail(Status::out_of_memory, "out of memory");
        }
      }
    }
    // Breadth first over hex edges (the meshes searched are small: one scan of the hexes per
    // level).
    for (uint32_t level = 0; !queue_.empty(); ++level) {
      queue_.clear();
      for (HexId h : s_.hex_nodes.ids()) {
        if (!(s_.hex_flags[h] & kHexAlive)) continue;
        const Hex8& hx = s_.hex_nodes[h];
        for (int e = 0; e < hex::kEdges; ++e) {
          const uint32_t a = hx.n[hex::kEdgeCorners[e][0]].idx(), b = hx.n[hex::kEdgeCorners[e][1]].idx();
          if (dist_[a] == level && dist_[b] == 0xffffffffu) {
            dist_[b] = level + 1;
            if (!queue_.push_back(b)) return d.fail(Status::out_of_memory, "out of memory");
          }
          if (dist_[b] == level && dist_[a] == 0xffffffffu) {
            dist_[a] = level + 1;
            if (!queue_.push_back(a)) return d.fail(Status::out_of_memory, "out of memory");
          }
        }
      }
    }
    return Status::ok;
  }

  bool is_present(const Quad4& t) const {
    const Key k = key_of(t);
    for (QuadId q : s_.quad_nodes.ids())
      if (key_of(s_.quad_nodes[q]) == k) return true;
    return false;
  }

  // A move that makes a wedge at a changed site: open the collapse site p-v-q (v the kept node,
  // u the input id merged away) by interior face pair k, or collapse added quad `quad` along
  // diagonal k.
  struct Start {
    bool open = false;
    NodeId p, v, q, u;
    Quad4 quad;
    uint32_t k = 0;
  };

  // Every start from s as it is, in a fixed order: the collapse sites of removed input quads
  // (each of up to drives_per_step interior face pairs), then the added quads (each diagonal).
  Status list_starts(Vec<Start>& out, Diag& d) {
    out.clear();
    STC_TRY(mark_used(d));
    for (QuadId iq : in_.ids()) {
      const Quad4& t = in_[iq];
      if (is_present(t)) continue;
      for (int k = 0; k < 2; ++k) {
        const NodeId x = t.n[k], z = t.n[k + 2], p = t.n[k + 1], q = t.n[(k + 3) % 4];
        if (used_[x.idx()] == used_[z.idx()] || !used_[p.idx()] || !used_[q.idx()]) continue;
        for (uint32_t c = 0; c < o_.drives_per_step; ++c) {
          Start st;
          st.open = true;
          st.p = p;
          st.q = q;
          st.v = used_[x.idx()] ? x : z;
          st.u = used_[x.idx()] ? z : x;
          st.k = c;
          if (!out.push_back(st)) return d.fail(Status::out_of_memory, "out of memory");
        }
      }
    }
    for (QuadId q : s_.quad_nodes.ids())
      if (!is_input(s_.quad_nodes[q]))
        for (uint32_t k = 0; k < 2; ++k) {
          Start st;
          st.quad = s_.quad_nodes[q];
          st.k = k;
          if (!out.push_back(st)) return d.fail(Status::out_of_memory, "out of memory");
        }
    return Status::ok;
  }

  // Applies a start; *made: it was made (else nothing changed, or s is to be restored by the
  // caller when the relabelling failed, *made then true and the status an error).
  Status apply_start(const Start& st, bool* made, Diag& d) {
    *made = false;
    --trials_left_;
    ++r_.trials;
    WedgeStep step;
    Diag why;
    Status s1;
    if (st.open) {
      DrivePolicy p;
      uint32_t index = st.k;
      p.choose = &pick_index;
      p.user = &index;
      p.allow_doublets = true;
      s1 = open_edges(s_, st.p, st.v, st.q, p, wo_, step, why);
    } else {
      QuadId qid;
      const Key k = key_of(st.quad);
      for (QuadId q : s_.quad_nodes.ids())
        if (key_of(s_.quad_nodes[q]) == k) qid = q;
      if (!qid.valid()) return Status::ok;
      s1 = collapse_face(s_, s_.quad_link[qid], st.k, wo_, step, why);
    }
    if (s1 == Status::out_of_memory) return d.fail(s1, "%s", why.message());
    if (s1 == Status::invalid_stc) ++r_.invalid_steps_undone;  // refused by the validator, undone
    if (s1 != Status::ok) return Status::ok;
    *made = true;
    ++starts_ok_;
    if (st.open) {
      STC_TRY(mark_used(d));
      if (!used_[st.u.idx()]) {
        // The new node is u; which copy of v kept the quads of u's side depends on the
        // surface's orientation at the site: the ids of the two copies are swapped when that
        // gives fewer changed quads.
        rename(step.node_b, st.u);
        const uint32_t c1 = changes();
        swap_ids(st.v, st.u);
        if (changes() >= c1) swap_ids(st.v, st.u);
      }
    }
    return relabel(d, st.open);
  }

  // Every start from the state s is in, each followed by the wedge paths from it.
  Status try_starts(bool* ok, Diag& d) {
    *ok = false;
    StcSnapshot here(s_.alloc());
    STC_TRY(here.save(s_, d));
    Vec<Start> starts(s_.alloc());
    STC_TRY(list_starts(starts, d));
    for (const Start& st : starts) {
      if (trials_left_ == 0) break;
      bool made = false;
      Diag why;
      const Status s1 = apply_start(st, &made, why);
      if (s1 == Status::out_of_memory) return d.fail(s1, "%s", why.message());
      if (!made) continue;
      if (s1 == Status::invalid_stc) ++r_.invalid_steps_undone;  // its relabelling, undone below
      if (s1 == Status::ok) {
        // Iteratively deepened, so that the shortest path from a start is found first.
        cut_off_ = true;
        for (uint32_t limit = 1; limit <= o_.max_path && trials_left_ > 0 && !*ok && cut_off_;
             ++limit) {
          path_seen_.clear();
          cut_off_ = false;  // deepened again only when a path was cut at the bound
          STC_TRY(expand(0, limit, o_.second_start, st.open ? Mode::drive : Mode::any, ok, d));
        }
      }
      if (*ok) return Status::ok;
      STC_TRY(here.restore(s_, d));
    }
    return Status::ok;
  }

  // Whether this path state was expanded with at least `left` steps to go in this bound.
  bool path_seen(uint64_t h, uint32_t left) {
    for (size_t i = 0; i < path_seen_.size(); i += 2)
      if (path_seen_[i] == h) {
        if (path_seen_[i + 1] >= left) return true;
        path_seen_[i + 1] = left;
        return false;
      }
    if (path_seen_.push_back(h) && !path_seen_.push_back(left)) path_seen_.pop_back();
    return false;
  }

  // The wedge moves from s (a path from a start): every wedge collapsed one step, opened when
  // its blade is on the surface, driven by the candidates nearest a collapse site; two wedges
  // collapsed as a glued pair or knot; and, while one wedge is out and `second` is left, a
  // second start (two wedges may meet inside, resolving both). A state without wedges ends the
  // path: kept for the best-first search, or the answer when its boundary is the input's.
  Status expand(uint32_t depth, uint32_t limit, bool second, Mode mode, bool* ok, Diag& d) {
    if (count_wedge_hexes(s_) == 0) {
      if (depth > r_.longest_path) r_.longest_path = depth;
      Diag why;
      const Status st = relabel(why);
      if (st == Status::out_of_memory) return d.fail(st, "%s", why.message());
      if (st == Status::invalid_stc) ++r_.invalid_steps_undone;  // the caller undoes it
      if (st != Status::ok) return Status::ok;
      ++leaves_;
      const uint32_t c = changes();
      if (c < best_leaf_) best_leaf_ = c;
      if (c < best_) {
        best_ = c;
        best_moves_ = moves_ + 1;
      }
      if (c == 0) {
        *ok = true;
        best_moves_ = moves_ + 1;
        return Status::ok;
      }
      return keep_state(c, moves_ + 1, d);
    }
    if (depth > deepest_) deepest_ = depth;
    if (depth >= limit) cut_off_ = true;
    if (depth >= limit || trials_left_ == 0) return Status::ok;
    if (path_seen(state_hash(), limit - depth)) return Status::ok;
    Vec<Wedge> ws(s_.alloc());
    {
      Diag why;
      const Status st = find_wedges(s_, ws, why);
      if (st == Status::out_of_memory) return d.fail(st, "%s", why.message());
      if (st != Status::ok || ws.empty() || ws.size() > 2) return Status::ok;
    }
    StcSnapshot here(s_.alloc());
    STC_TRY(here.save(s_, d));
    bool any = false;
    const auto descend = [&](Status st, bool next_second, Mode next, Diag& why) -> Status {
      if (st == Status::out_of_memory) return d.fail(st, "%s", why.message());
      if (st == Status::invalid_stc) ++r_.invalid_steps_undone;
      if (st != Status::ok) return Status::ok;  // refused or undone: nothing changed
      any = true;
      STC_TRY(expand(depth + 1, limit, next_second, next, ok, d));
      if (*ok) return Status::ok;
      return here.restore(s_, d);
    };
    if (ws.size() == 2) {
      for (int m = 0; m < 2 && trials_left_ > 0 && !*ok; ++m) {
        --trials_left_;
        ++r_.trials;
        WedgeStep step;
        step.index = depth;
        Diag why;
        const Status st = m == 0 ? collapse_wedge_pair(s_, ws[0], ws[1], wo_, step, why)
                                 : collapse_wedge_knot(s_, ws.data(), 2, wo_, step, why);
        STC_TRY(descend(st, second, Mode::any, why));
      }
    }
    for (size_t i = 0; i < ws.size() && trials_left_ > 0 && !*ok; ++i) {
      const Wedge w = ws[i];
      DriveCandidates c;
      {
        Diag why;
        if (drive_candidates(s_, w, c, why) != Status::ok) c = DriveCandidates{};
      }
      int32_t order[kMaxDriveCandidates];
      uint32_t no = 0;
      if (c.count) {
        STC_TRY(target_distances(d));
        const int32_t named[3] = {c.straight, c.left, c.right};
        for (int32_t k : named)
          if (k >= 0 && (no == 0 || order[0] != k) && (no < 2 || order[1] != k)) order[no++] = k;
        for (uint32_t k = 0; k < c.count; ++k) {
          bool dup = false;
          for (uint32_t j = 0; j < no; ++j) dup |= order[j] == int32_t(k);
          if (!dup) order[no++] = int32_t(k);
        }
        // Stable: by distance of the new apex from a collapse site, doublets after the others.
        const auto score = [&](int32_t k) {
          return uint64_t(c.c[k].doublet) << 33 | uint64_t(dist_[c.c[k].new_apex.idx()]);
        };
        for (uint32_t a = 1; a < no; ++a)
          for (uint32_t b = a; b > 0 && score(order[b]) < score(order[b - 1]); --b)
            std::swap(order[b], order[b - 1]);
        if (no > o_.drives_per_step) no = o_.drives_per_step;
      }
      // One wedge: a drive after a collapse (or the reverse) only undoes it, so a path is
      // collapses only or drives (and the opening) only. Two wedges: anything.
      const Mode here_mode = ws.size() == 1 ? mode : Mode::any;
      for (int m = 0; m < 2 + int(no) && trials_left_ > 0 && !*ok; ++m) {
        if (m == 1 && !c.can_open) continue;
        if (m == 0 && here_mode == Mode::drive) continue;
        if (m > 0 && here_mode == Mode::collapse) continue;
        --trials_left_;
        ++r_.trials;
        WedgeStep step;
        step.index = depth;
        Diag why;
        const Status st = m == 0   ? collapse_wedge(s_, w, wo_, step, why)
                          : m == 1 ? open_face(s_, w, wo_, step, why)
                                   : drive_wedge(s_, w, c.c[order[m - 2]], wo_, step, why);
        STC_TRY(descend(st, second, ws.size() == 1 ? (m == 0 ? Mode::collapse : Mode::drive) : Mode::any, why));
      }
    }
    if (second && ws.size() == 1 && !*ok) {
      Vec<Start> starts(s_.alloc());
      STC_TRY(list_starts(starts, d));
      for (const Start& st : starts) {
        if (trials_left_ == 0 || *ok) break;
        bool made = false;
        Diag why;
        const Status s1 = apply_start(st, &made, why);
        if (s1 == Status::out_of_memory) return d.fail(s1, "%s", why.message());
        if (!made) continue;
        if (s1 == Status::ok) {
          any = true;
          STC_TRY(expand(depth + 1, limit, false, Mode::any, ok, d));
          if (*ok) return Status::ok;
        }
        STC_TRY(here.restore(s_, d));
      }
    }
    if (!any) ++dead_ends_;
    return Status::ok;
  }

  Stc& s_;
  const IdVec<QuadId, Quad4>& in_;
  const uint32_t input_nodes_;
  const IdVec<NodeId, Vec3>& xyz_;
  const WedgeOptions& wo_;
  const RestoreOptions& o_;
  RestoreReport& r_;
  Vec<Key> keys_;
  Vec<uint8_t> on_input_, used_;
  Vec<uint32_t> dist_, queue_;
  uint32_t trials_left_ = 0;
  bool cut_off_ = false;
  // The open states of the best-first search, their snapshots (built on first use), and the
  // hashes of every state kept so far.
  static constexpr uint32_t kOpen = 48;
  struct Open {
    uint32_t slot, changes, seq, moves;
  };
  Vec<Open> open_;
  Vec<uint64_t> seen_, path_seen_;
  alignas(StcSnapshot) unsigned char slots_[kOpen][sizeof(StcSnapshot)];
  bool slot_used_[kOpen] = {};
  uint32_t built_ = 0, seq_ = 0, moves_ = 0, best_ = 0, best_moves_ = 0;
  StcSnapshot& slot(uint32_t k) { return *reinterpret_cast<StcSnapshot*>(slots_[k]); }

  // Keeps the wedge-free state s is in (c changed quads, reached in `moves` start+path moves)
  // unless it was kept before; when every slot is taken it replaces the worst open state, if
  // that one is worse.
  Status keep_state(uint32_t c, uint32_t moves, Diag& d) {
    const uint64_t h = state_hash();
    for (uint64_t x : seen_)
      if (x == h) return Status::ok;
    if (!seen_.push_back(h)) return d.fail(Status::out_of_memory, "out of memory");
    uint32_t k = kOpen;
    for (uint32_t i = 0; i < kOpen && k == kOpen; ++i)
      if (!slot_used_[i]) k = i;
    if (k == kOpen) {
      size_t worst = 0;
      for (size_t i = 1; i < open_.size(); ++i)
        if (open_[i].changes > open_[worst].changes ||
            (open_[i].changes == open_[worst].changes && open_[i].seq > open_[worst].seq))
          worst = i;
      if (open_.empty() || open_[worst].changes <= c) return Status::ok;
      k = open_[worst].slot;
      open_[worst] = open_.back();
      open_.pop_back();
    }
    if (k >= built_) {
      new (slots_[k]) StcSnapshot(s_.alloc());
      built_ = k + 1;
    }
    STC_TRY(slot(k).save(s_, d));
    slot_used_[k] = true;
    if (!open_.push_back(Open{k, c, seq_++, moves}))
      return d.fail(Status::out_of_memory, "out of memory");
    return Status::ok;
  }

  // An order-free hash of the live hexes (sorted corners) and the surface quads.
  uint64_t state_hash() const {
    uint64_t key = 0;
    for (HexId h : s_.hex_nodes.ids()) {
      if (!(s_.hex_flags[h] & kHexAlive)) continue;
      uint32_t c[8];
      for (int k = 0; k < 8; ++k) c[k] = s_.hex_nodes[h].n[k].idx();
      std::sort(c, c + 8);
      uint64_t x = 0x9e3779b97f4a7c15ull;
      for (uint32_t v : c) x = (x ^ v) * 0x100000001b3ull;
      key += x ^ (x >> 29);
    }
    for (QuadId q : s_.quad_nodes.ids()) {
      const Key k = key_of(s_.quad_nodes[q]);
      uint64_t x = 0x51ed27a3c9f1b4e5ull;
      for (uint32_t v : k.n) x = (x ^ v) * 0x100000001b3ull;
      key += x ^ (x >> 31);
    }
    return key;
  }
  // For the trace: what the paths of one round of starts reached.
  uint32_t starts_ok_ = 0, leaves_ = 0, best_leaf_ = 0xffffffffu, dead_ends_ = 0, deepest_ = 0;
};

}  // namespace

Status restore_input_surface(Stc& s, const IdVec<QuadId, Quad4>& input_quads, uint32_t input_nodes,
                             const IdVec<NodeId, Vec3>& input_xyz, const WedgeOptions& wo,
                             const RestoreOptions& o, RestoreReport& r, Diag& d) {
  r = RestoreReport{};
  if (!s.dual_valid) STC_TRY(build_wedge_dual(s, d));
  if (count_wedge_hexes(s) != 0)
    return d.fail(Status::invalid_argument, "restore_input_surface: the STC still holds %u wedges",
                  count_wedge_hexes(s));
  // Nodes of surface valence two may appear on the way: the input has none, so none is left
  // when the boundary is the input again.
  WedgeOptions w2 = wo;
  w2.allow_surface_doublets = true;
  Restorer rs(s, input_quads, input_nodes, input_xyz, w2, o, r);
  STC_TRY(rs.init(d));
  r.changes_start = r.changes_left = rs.changes();
  if (r.changes_start == 0) return Status::ok;
  if (trace()) rs.print_changes();
  StcSnapshot original(s.alloc());
  STC_TRY(original.save(s, d));
  // The plain mesh first with half the trials, then (the rest) from a pillow of the volume.
  const uint32_t first = o.pillow_fallback ? o.max_trials / 2 : o.max_trials;
  bool done = false;
  Status st = rs.attempt(first, &done, d);
  if (trace())
    fprintf(stderr, "restore: %u changed quads; plain mesh: best %u left (%u moves), %u trials\n",
            r.changes_start, rs.best(), rs.moves(), r.trials);
  r.changes_left = rs.best();
  r.moves = rs.moves();
  if (st == Status::ok && !done && o.pillow_fallback) {
    STC_TRY(original.restore(s, d));
    Vec<HexId> all(s.alloc());
    for (HexId h : s.hex_nodes.ids())
      if ((s.hex_flags[h] & kHexAlive) && !all.push_back(h))
        return d.fail(Status::out_of_memory, "out of memory listing hexes");
    WedgeStep step;
    Diag why;
    const Status sp = pillow_hexes(s, all.data(), all.size(), wo, step, why);
    ++r.trials;
    if (sp == Status::out_of_memory) return d.fail(sp, "%s", why.message());
    if (sp == Status::invalid_stc) ++r.invalid_steps_undone;
    if (sp == Status::ok) {
      const uint32_t used = r.trials;
      st = rs.attempt(o.max_trials > used ? o.max_trials - used : 0, &done, d);
      if (trace())
        fprintf(stderr, "restore: pillowed volume: best %u left (%u moves), %u trials in all\n",
                rs.best(), rs.moves(), r.trials);
      if (done || rs.best() < r.changes_left) {
        r.changes_left = rs.best();
        r.moves = rs.moves();
        r.pillowed = true;
      }
    }
  }
  if (st != Status::ok) {
    Diag scratch;
    if (original.restore(s, scratch) != Status::ok)
      return d.fail(Status::out_of_memory, "%s", scratch.message());
    return st;
  }
  if (!done) {
    STC_TRY(original.restore(s, d));
    return d.fail(Status::unsupported,
                  "no surface-restoring path: at best %u of %u changed quads left (after %u "
                  "moves%s; %u trials)",
                  r.changes_left, r.changes_start, r.moves,
                  r.pillowed ? " under a pillow of the volume" : "", r.trials);
  }
  rs.place_input_nodes();
  STC_TRY(build_wedge_dual(s, d));
  if (wo.validate) {
    Status cs = check_wedge_state(s, d);
    if (cs != Status::ok) {
      if (cs == Status::invalid_stc) ++r.invalid_finishes;
      Diag scratch;
      (void)original.restore(s, scratch);
      return cs;
    }
  }
  r.changes_left = 0;
  return Status::ok;
}

}  // namespace stc
