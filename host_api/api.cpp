// The only extern "C" translation unit: argument checks, the context, and the mapping of the
// C ABI onto the C++ core. Every function clears the context message, does its work on fresh
// objects, and swaps them in only on success, so a failing call leaves the context as it was.
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <pthread.h>

#include <algorithm>
#include <new>
#include <time.h>

#include "io_exodus/exodus_io.h"
#include "stc/geom/mesh_check.h"
#include "stc/geom/pillow.h"
#include "stc/geom/quality.h"
#include "stc/geom/smooth.h"
#include "stc/core/clock.h"
#include "stc/core/status.h"
#include "stc/dual/sheet_diagram.h"
#include "stc/dual/stc.h"
#include "stc/io/surface_io.h"
#include "stc/mesh/mesh.h"
#include "stc/weave/weave.h"
#include "stc/wedge/wedge.h"
#include "stc/stc.h"

using stc::Status;

#define STC_SAME(c, s) static_assert((int)(c) == (int)Status::s, #c " must equal Status::" #s)
STC_SAME(STC_OK, ok);
STC_SAME(STC_ERROR_INVALID_ARGUMENT, invalid_argument);
STC_SAME(STC_ERROR_OUT_OF_MEMORY, out_of_memory);
STC_SAME(STC_ERROR_FILE_NOT_FOUND, file_not_found);
STC_SAME(STC_ERROR_IO, io_error);
STC_SAME(STC_ERROR_NOT_EXODUS, not_exodus);
STC_SAME(STC_ERROR_TRUNCATED_FILE, truncated_file);
STC_SAME(STC_ERROR_WRONG_ELEMENT_TYPE, wrong_element_type);
STC_SAME(STC_ERROR_INDEX_OUT_OF_RANGE, index_out_of_range);
STC_SAME(STC_ERROR_NONFINITE_COORDINATE, nonfinite_coordinate);
STC_SAME(STC_ERROR_EMPTY_MESH, empty_mesh);
STC_SAME(STC_ERROR_NOT_A_QUAD, not_a_quad);
STC_SAME(STC_ERROR_REPEATED_NODE, repeated_node);
STC_SAME(STC_ERROR_PARSE, parse_error);
STC_SAME(STC_ERROR_NON_MANIFOLD_FACE, non_manifold_face);
STC_SAME(STC_ERROR_NON_MANIFOLD_VERTEX, non_manifold_vertex);
STC_SAME(STC_ERROR_NON_MANIFOLD_EDGE, non_manifold_edge);
STC_SAME(STC_ERROR_INCONSISTENT_ORIENTATION, inconsistent_orientation);
STC_SAME(STC_ERROR_OPEN_SURFACE, open_surface);
STC_SAME(STC_ERROR_DUPLICATE_ELEMENT, duplicate_element);
STC_SAME(STC_ERROR_ODD_QUAD_COUNT, odd_quad_count);
STC_SAME(STC_ERROR_UNSUPPORTED, unsupported);
STC_SAME(STC_ERROR_WEAVE_FAILED, weave_failed);
STC_SAME(STC_ERROR_INVALID_STC, invalid_stc);
STC_SAME(STC_ERROR_NO_MESH, no_mesh);
STC_SAME(STC_ERROR_FILE_EXISTS, file_exists);
STC_SAME(STC_ERROR_CANCELLED, cancelled);
STC_SAME(STC_ERROR_LIMIT_EXCEEDED, limit_exceeded);
STC_SAME(STC_ERROR_BUFFER_TOO_SMALL, buffer_too_small);
STC_SAME(STC_ERROR_NOT_FOUND, not_found);
STC_SAME(STC_ERROR_DEGENERATE_ELEMENT, degenerate_element);
STC_SAME(STC_ERROR_WEDGE_STUCK, wedge_stuck);
#undef STC_SAME

struct stc_context {
  explicit stc_context(const stc::HostAllocator& h) : host(h), alloc(h) {}
  stc::HostAllocator host;  // the context object itself lives in memory from host.alloc
  stc::Alloc alloc;
  stc::Diag diag;
  stc_status last = STC_OK;
  stc::Mesh* mesh = nullptr;  // current mesh, or null
  stc::Stc* dual = nullptr;   // STC of the current hex mesh, or null
  // The input surface of the current mesh when stc_weave changed its boundary (wedges resolved
  // at the surface), for stc_smooth to slide the new boundary nodes on; null otherwise.
  stc::Mesh* input_surface = nullptr;
  // The pillow trial's smoothing of the mesh stc_weave made (see SmoothMemo), or null.
  struct SmoothMemo* smooth_memo = nullptr;
  char check_message[512] = {};  // stc_mesh_check.message of the last check
};

// A smoothing stc_weave's pillow trial already did with stc_smooth's defaults: the input (its
// node positions and hexes) and the result. stc_smooth with default options on a mesh whose
// positions and hexes equal `before` bit for bit takes `after` instead of smoothing again
// (smooth_mesh is deterministic and reads nothing else but the input surface, which stc_weave
// keeps with the mesh), so the result is the same and the work is done once.
struct SmoothMemo {
  explicit SmoothMemo(stc::Alloc& a) : before(a), after(a) {}
  stc::Mesh before;
  stc::IdVec<stc::NodeId, stc::Vec3> after;
  stc::geom::SmoothOptions options;  // slide_surface unset: the input surface of the mesh
  stc::geom::SmoothReport report;
};

namespace {

// Objects owned by the context are placed in memory from its allocator, so that everything
// the context holds is accounted and freed with it.
template <class T>
T* make(stc::Alloc& a) {
  void* p = a.allocate(sizeof(T));
  return p ? new (p) T(a) : nullptr;
}
template <class T>
void destroy(stc::Alloc& a, T* p) {
  if (!p) return;
  p->~T();
  a.release(p, sizeof(T));
}

// Starts a call: clears the message so that stc_errmsg reports only this call.
void begin(stc_context* ctx) {
  ctx->diag.clear();
  ctx->alloc.clear_limit_hit();
}

// Ends a call: records the status; a failed allocation caused by the host's memory limit is
// reported as a limit, not as the machine running out of memory.
stc_status finish(stc_context* ctx, Status s) {
  if (s == Status::out_of_memory && ctx->alloc.limit_hit())
    s = ctx->diag.fail(Status::limit_exceeded, "memory limit reached (%zu bytes live): %s",
                       ctx->alloc.live_bytes(), ctx->diag.message());
  if (s == Status::ok) ctx->diag.clear();
  ctx->last = static_cast<stc_status>(s);
  return ctx->last;
}

stc_status fail(stc_context* ctx, Status s, const char* msg) {
  ctx->diag.fail(s, "%s", msg);
  return finish(ctx, s);
}

// Replaces the context's mesh (and STC) by new ones, freeing the old.
void adopt(stc_context* ctx, stc::Mesh* m, stc::Stc* s) {
  destroy(ctx->alloc, ctx->dual);
  destroy(ctx->alloc, ctx->mesh);
  destroy(ctx->alloc, ctx->input_surface);
  destroy(ctx->alloc, ctx->smooth_memo);
  ctx->input_surface = nullptr;
  ctx->smooth_memo = nullptr;
  ctx->mesh = m;
  ctx->dual = s;
}

// True when m's positions and hexes are memo's input exactly.
bool memo_matches(const SmoothMemo* memo, const stc::Mesh& m) {
  if (!memo) return false;
  const auto& a = memo->before.xyz.raw();
  const auto& b = m.xyz.raw();
  const auto& ha = memo->before.hexes.raw();
  const auto& hb = m.hexes.raw();
  return a.size() == b.size() && ha.size() == hb.size() &&
         (a.size() == 0 || memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0) &&
         (ha.size() == 0 || memcmp(ha.data(), hb.data(), ha.size() * sizeof ha[0]) == 0);
}

// Builds the STC of a freshly read or loaded mesh (if it has hexes) and adopts both.
Status adopt_built(stc_context* ctx, stc::Mesh* m) {
  stc::Stc* s = nullptr;
  if (!m->hexes.empty()) {
    s = make<stc::Stc>(ctx->alloc);
    if (!s) {
      destroy(ctx->alloc, m);
      return ctx->diag.fail(Status::out_of_memory, "out of memory creating the STC");
    }
    const Status st = stc::build_stc_from_hexes(*m, *s, ctx->diag);
    if (st != Status::ok) {
      destroy(ctx->alloc, s);
      destroy(ctx->alloc, m);
      return st;
    }
  }
  adopt(ctx, m, s);
  return Status::ok;
}

template <int K>
Status copy_elements(size_t num_nodes, size_t n, const uint32_t* conn, stc::NodeId (*dst)[K],
                     const char* what, stc::Diag& d) {
  for (size_t e = 0; e < n; ++e)
    for (int i = 0; i < K; ++i) {
      const uint32_t v = conn[e * K + i];
      if (v >= num_nodes)
        return d.fail(Status::index_out_of_range, "%s %zu: node %d is %u, outside 0..%zu",
                      what, e + 1, i + 1, v, num_nodes ? num_nodes - 1 : 0);
      dst[e][i] = stc::NodeId(v);
    }
  return Status::ok;
}

Status load_arrays(stc_context* ctx, size_t num_nodes, const double* xyz, size_t num_hexes,
                   const uint32_t* hex_nodes, size_t num_quads, const uint32_t* quad_nodes) {
  stc::Diag& d = ctx->diag;
  if (num_nodes > 0xfffffff0u || num_hexes > 0x20000000u || num_quads > 0x7ffffff0u)
    return d.fail(Status::limit_exceeded, "mesh too large for 32-bit ids (%zu nodes, %zu hexes, %zu quads)",
                  num_nodes, num_hexes, num_quads);
  stc::Mesh* m = make<stc::Mesh>(ctx->alloc);
  if (!m) return d.fail(Status::out_of_memory, "out of memory creating a mesh");
  Status st = Status::ok;
  if (!m->xyz.resize(num_nodes) || !m->hexes.resize(num_hexes) || !m->quads.resize(num_quads)) {
    st = d.fail(Status::out_of_memory, "out of memory copying %zu nodes", num_nodes);
  }
  if (st == Status::ok) {
    for (size_t i = 0; i < num_nodes; ++i)
      m->xyz[stc::NodeId((uint32_t)i)] = stc::Vec3{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
    st = copy_elements<8>(num_nodes, num_hexes, hex_nodes,
                          reinterpret_cast<stc::NodeId(*)[8]>(m->hexes.data()), "hex", d);
  }
  if (st == Status::ok)
    st = copy_elements<4>(num_nodes, num_quads, quad_nodes,
                          reinterpret_cast<stc::NodeId(*)[4]>(m->quads.data()), "quad", d);
  if (st == Status::ok) {
    stc::BlockInfo b{};
    b.exodus_id = 1;
    b.kind = num_hexes ? stc::ElemKind::hex8 : stc::ElemKind::quad4;
    b.first = 0;
    b.count = (uint32_t)(num_hexes ? num_hexes : num_quads);
    snprintf(b.name, sizeof b.name, "%s", num_hexes ? "hexes" : "surface");
    snprintf(b.source_type, sizeof b.source_type, "%s", num_hexes ? "HEX8" : "SHELL4");
    if (!m->blocks.push_back(b)) st = d.fail(Status::out_of_memory, "out of memory");
  }
  if (st == Status::ok) st = stc::check_mesh_input(*m, d);
  if (st != Status::ok) {
    destroy(ctx->alloc, m);
    return st;
  }
  return adopt_built(ctx, m);
}

bool ends_with(const char* s, const char* suffix) {
  const size_t n = strlen(s), k = strlen(suffix);
  if (k > n) return false;
  for (size_t i = 0; i < k; ++i) {
    char c = s[n - k + i];
    if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
    if (c != suffix[i]) return false;
  }
  return true;
}

stc_file_format sniff_format(const char* path) {
  if (ends_with(path, ".obj")) return STC_FORMAT_OBJ;
  if (ends_with(path, ".off")) return STC_FORMAT_OFF;
  if (ends_with(path, ".exo") || ends_with(path, ".e") || ends_with(path, ".g") ||
      ends_with(path, ".ex2") || ends_with(path, ".nc"))
    return STC_FORMAT_EXODUS;
  // By content: netCDF classic ("CDF"), netCDF-4 (HDF5 signature), OFF header; else OBJ.
  FILE* f = fopen(path, "rb");
  if (!f) return STC_FORMAT_EXODUS;  // the reader reports the missing file precisely
  unsigned char head[8] = {0};
  const size_t n = fread(head, 1, sizeof head, f);
  fclose(f);
  if (n >= 3 && head[0] == 'C' && head[1] == 'D' && head[2] == 'F') return STC_FORMAT_EXODUS;
  if (n >= 4 && head[0] == 0x89 && head[1] == 'H' && head[2] == 'D' && head[3] == 'F')
    return STC_FORMAT_EXODUS;
  if (n >= 3 && head[0] == 'O' && head[1] == 'F' && head[2] == 'F') return STC_FORMAT_OFF;
  return STC_FORMAT_OBJ;
}

// The Exodus II library keeps process-wide state (ex_opts, its file table) and netCDF/HDF5 are
// built without thread safety on Debian, so Exodus I/O from different contexts is serialised.
pthread_mutex_t g_exodus_mutex = PTHREAD_MUTEX_INITIALIZER;
struct ExodusLock {
  ExodusLock() { pthread_mutex_lock(&g_exodus_mutex); }
  ~ExodusLock() { pthread_mutex_unlock(&g_exodus_mutex); }
};

// Reads a file of any supported format into m (which the caller owns).
Status read_any(const char* path, stc_file_format format, stc::Mesh& m, stc::Diag& d) {
  if (format == STC_FORMAT_AUTO) format = sniff_format(path);
  switch (format) {
    case STC_FORMAT_EXODUS: {
      ExodusLock lock;
      return stc::exo::read_exodus(path, m, d);
    }
    case STC_FORMAT_OBJ: return stc::read_obj(path, m, d);
    case STC_FORMAT_OFF: return stc::read_off(path, m, d);
    default: return d.fail(Status::invalid_argument, "unknown file format %d", (int)format);
  }
}

bool has_mesh(stc_context* ctx) { return ctx->mesh != nullptr; }

stc_status need_dual(stc_context* ctx) {
  if (!ctx->dual)
    return fail(ctx, Status::no_mesh, "no hex mesh loaded: the STC exists only for hex meshes");
  return STC_OK;
}

// Shared tail of every (buffer, capacity, *count) query.
template <class T, class F>
stc_status fill_buffer(stc_context* ctx, T* out, size_t capacity, size_t* count, size_t n,
                       F&& item) {
  if (!count) return fail(ctx, Status::invalid_argument, "count must not be NULL");
  *count = n;
  if (capacity < n || (!out && n)) {
    ctx->diag.fail(Status::buffer_too_small, "buffer holds %zu items, %zu needed", capacity, n);
    return finish(ctx, Status::buffer_too_small);
  }
  for (size_t i = 0; i < n; ++i) item(out, i);
  return finish(ctx, Status::ok);
}

// Boundary of the current hex mesh for the writer: one side set per connected component of
// boundary quads (components joined through shared nodes), and the boundary node set.
struct Boundary {
  explicit Boundary(stc::Alloc& a) : sides(a), set_start(a), nodes(a) {}
  stc::Vec<stc::exo::SideRef> sides;  // grouped by component
  stc::Vec<size_t> set_start;         // component c: sides[set_start[c] .. set_start[c+1])
  stc::Vec<uint32_t> nodes;
};

uint32_t uf_find(stc::Vec<uint32_t>& p, uint32_t x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

Status collect_boundary(const stc::Stc& s, size_t num_nodes, Boundary& b, stc::Diag& d) {
  stc::Alloc& a = s.alloc();
  const size_t nq = s.quad_nodes.size();
  stc::Vec<uint32_t> parent(a), comp_of_quad(a), comp_id(a), comp_count(a);
  stc::Vec<uint8_t> seen(a);
  if (!parent.resize(num_nodes) || !seen.resize(num_nodes, 0) || !comp_of_quad.resize(nq) ||
      !comp_id.resize(num_nodes, 0xffffffffu))
    return d.fail(Status::out_of_memory, "out of memory collecting the boundary");
  for (size_t i = 0; i < num_nodes; ++i) parent[i] = (uint32_t)i;
  for (stc::QuadId q : s.quad_nodes.ids()) {
    const stc::Quad4& qu = s.quad_nodes[q];
    for (int i = 1; i < 4; ++i) {
      const uint32_t r0 = uf_find(parent, qu.n[0].idx()), r1 = uf_find(parent, qu.n[i].idx());
      if (r0 != r1) parent[r1 < r0 ? r0 : r1] = r1 < r0 ? r1 : r0;
    }
  }
  // Components numbered in order of first quad, for deterministic side set ids.
  uint32_t ncomp = 0;
  for (stc::QuadId q : s.quad_nodes.ids()) {
    const uint32_t r = uf_find(parent, s.quad_nodes[q].n[0].idx());
    if (comp_id[r] == 0xffffffffu) {
      comp_id[r] = ncomp++;
      if (!comp_count.push_back(0)) return d.fail(Status::out_of_memory, "out of memory");
    }
    comp_of_quad[q.idx()] = comp_id[r];
    comp_count[comp_id[r]]++;
  }
  if (!b.set_start.resize(ncomp + 1) || !b.sides.resize(nq))
    return d.fail(Status::out_of_memory, "out of memory collecting the boundary");
  size_t acc = 0;
  for (uint32_t c = 0; c < ncomp; ++c) {
    b.set_start[c] = acc;
    acc += comp_count[c];
  }
  b.set_start[ncomp] = acc;
  stc::Vec<size_t> fill(a);
  if (!fill.copy_from(b.set_start)) return d.fail(Status::out_of_memory, "out of memory");
  for (stc::QuadId q : s.quad_nodes.ids()) {
    const stc::HalfFaceId hf = s.quad_link[q];
    stc::exo::SideRef r;
    r.elem = stc::hex_of(hf).idx();
    r.side = stc::hex::kFaceToExodusSide[stc::local_face(hf)];
    b.sides[fill[comp_of_quad[q.idx()]]++] = r;
    for (int i = 0; i < 4; ++i) seen[s.quad_nodes[q].n[i].idx()] = 1;
  }
  for (size_t i = 0; i < num_nodes; ++i)
    if (seen[i] && !b.nodes.push_back((uint32_t)i))
      return d.fail(Status::out_of_memory, "out of memory collecting boundary nodes");
  return Status::ok;
}

// Size of stc_write_options up to and including title, the struct's first version.
constexpr size_t kWriteOptionsV1 = offsetof(stc_write_options, quality_variables);
static_assert(kWriteOptionsV1 == sizeof(size_t) + 4 * sizeof(int) + sizeof(const char*),
              "the fields of the first stc_write_options must keep their layout");

Status write_current(stc_context* ctx, const char* path, const stc_write_options& o) {
  stc::Diag& d = ctx->diag;
  stc::Alloc& a = ctx->alloc;
  const stc::Mesh& m = *ctx->mesh;
  stc::exo::WriteRequest w;
  w.mesh = &m;
  w.netcdf4 = o.netcdf4 != 0;
  w.overwrite = o.overwrite != 0;
  w.qa_timestamp = o.qa_timestamp != 0;
  w.title = o.title ? o.title : "stc hex mesh";

  Boundary b(a);
  stc::Vec<const stc::exo::SideRef*> set_ptrs(a);
  stc::Vec<size_t> set_sizes(a);
  if (ctx->dual) {
    STC_TRY(collect_boundary(*ctx->dual, m.xyz.size(), b, d));
    const size_t ncomp = b.set_start.size() - 1;
    if (!set_ptrs.resize(ncomp) || !set_sizes.resize(ncomp))
      return d.fail(Status::out_of_memory, "out of memory");
    for (size_t c = 0; c < ncomp; ++c) {
      set_ptrs[c] = b.sides.data() + b.set_start[c];
      set_sizes[c] = b.set_start[c + 1] - b.set_start[c];
    }
    w.side_sets = set_ptrs.data();
    w.side_set_sizes = set_sizes.data();
    w.num_side_sets = ncomp;
    w.boundary_nodes = b.nodes.data();
    w.num_boundary_nodes = b.nodes.size();
  }

  // Element variables: the dual ids (1-based) so a viewer colours sheets and chords, then the
  // scaled Jacobian of each hex (stc/geom/quality.h, the figure stc check reports).
  static const char* const kVarNames[6] = {"sheet_1", "sheet_2", "sheet_3",
                                           "chord_1", "chord_2", "chord_3"};
  const size_t nh = m.hexes.size();
  stc::Vec<double> values(a);
  stc::Vec<double> sj(a);
  stc::exo::ElemVar vars[7];
  size_t nv = 0;
  if (o.dual_variables && ctx->dual) {
    const stc::DualIndex& du = ctx->dual->dual;
    if (!values.resize(6 * nh)) return d.fail(Status::out_of_memory, "out of memory");
    for (size_t h = 0; h < nh; ++h)
      for (int k = 0; k < 3; ++k) {
        values[k * nh + h] = (double)du.hex_sheet[3 * h + k].idx() + 1;
        values[(3 + k) * nh + h] = (double)du.hex_chord[3 * h + k].idx() + 1;
      }
    for (int k = 0; k < 6; ++k) {
      vars[nv].name = kVarNames[k];
      vars[nv].values = values.data() + k * nh;
      ++nv;
    }
  }
  if (o.quality_variables && nh) {
    STC_TRY(stc::geom::hex_scaled_jacobians(m, sj, d));
    vars[nv].name = "scaled_jacobian";
    vars[nv].values = sj.data();
    ++nv;
  }
  if (nv) {
    w.elem_vars = vars;
    w.num_elem_vars = nv;
  }

  // Info records: what the file holds, in words an analyst can read in ncdump.
  const size_t sheets = ctx->dual ? ctx->dual->dual.sheet_euler.size() : 0;
  const size_t chords = ctx->dual ? ctx->dual->dual.chord_flags.size() : 0;
  const stc_weave_report* wr = o.summary_info ? o.weave_report : nullptr;
  if (wr && wr->struct_size < offsetof(stc_weave_report, wedges_collapsed))
    return d.fail(Status::invalid_argument,
                  "%s: not written: stc_write_options.weave_report has struct_size %zu, less "
                  "than any stc_weave_report",
                  path, wr->struct_size);
  if (wr && (wr->hexes != nh || wr->sheets != sheets || wr->chords != chords))
    return d.fail(Status::invalid_argument,
                  "%s: not written: stc_write_options.weave_report describes %zu hexes, %zu "
                  "sheets and %zu chords but the current mesh has %zu hexes, %zu sheets and %zu "
                  "chords: it is not the report of the weave that made this mesh",
                  path, wr->hexes, wr->sheets, wr->chords, nh, sheets, chords);
  // The resolution fields were added to stc_weave_report later: a report from a caller built
  // before them does not hold them, and the lines then say "unknown".
  const bool wr_resolution =
      wr && wr->struct_size >= offsetof(stc_weave_report, surface_changed) + sizeof(int);
  char lines[10][81];
  const char* info[10];
  size_t ni = 0;
  snprintf(lines[ni++], 81, "written by stc %s", STC_VERSION_STRING);
  snprintf(lines[ni++], 81, "hexes %zu, nodes %zu, quads %zu", m.hexes.size(), m.xyz.size(),
           ctx->dual ? ctx->dual->quad_nodes.size() : m.quads.size());
  if (ctx->dual) {
    const stc::DualIndex& du = ctx->dual->dual;
    snprintf(lines[ni++], 81, "sheets %zu, chords %zu, loops %zu", du.sheet_euler.size(),
             du.chord_flags.size(), du.loop_sheet.size());
  }
  if (o.summary_info) {
    // One fact per line, "stc: <what> <value>", so that a reader can parse them.
    snprintf(lines[ni++], 81, "stc: hexes %zu", nh);
    snprintf(lines[ni++], 81, "stc: sheets %zu", sheets);
    snprintf(lines[ni++], 81, "stc: chords %zu", chords);
    // The history, as the report of the weave that made the mesh tells it.
    if (wr)
      snprintf(lines[ni++], 81, "stc: wedges formed %zu", wr->wedges_formed);
    else
      snprintf(lines[ni++], 81, "stc: wedges formed unknown");
    if (wr_resolution) {
      snprintf(lines[ni++], 81, "stc: wedges resolved %zu",
               wr->wedges_collapsed + wr->wedges_driven + wr->wedges_met);
      snprintf(lines[ni++], 81, "stc: degree-2 2-cells removed %zu", wr->degree2_removed);
      snprintf(lines[ni++], 81, "stc: surface changed %s", wr->surface_changed ? "yes" : "no");
    } else {
      snprintf(lines[ni++], 81, "stc: wedges resolved unknown");
      snprintf(lines[ni++], 81, "stc: degree-2 2-cells removed unknown");
      snprintf(lines[ni++], 81, "stc: surface changed unknown");
    }
  }
  for (size_t i = 0; i < ni; ++i) info[i] = lines[i];
  w.info = info;
  w.num_info = ni;
  ExodusLock lock;
  return stc::exo::write_exodus(path, w, d);
}

// The hex mesh of an STC (alive hexes, in order; one block per volume) as a primal Mesh.
Status mesh_from_stc(const stc::Stc& s, stc::Mesh& m, stc::Diag& d) {
  m.clear();
  size_t alive = 0;
  for (stc::HexId h : s.hex_nodes.ids())
    if (s.hex_flags[h] & stc::kHexAlive) ++alive;
  if (!m.xyz.copy_from(s.node_xyz) || !m.hexes.reserve(alive))
    return d.fail(Status::out_of_memory, "out of memory converting the STC to a mesh");
  uint32_t block_of_run = 0xffffffffu;
  for (stc::HexId h : s.hex_nodes.ids()) {
    if (!(s.hex_flags[h] & stc::kHexAlive)) continue;
    const uint32_t b = s.hex_block.size() ? s.hex_block[h].idx() : 0;
    if (b != block_of_run || m.blocks.empty()) {
      stc::BlockInfo bi{};
      bi.exodus_id = (int64_t)b + 1;
      bi.kind = stc::ElemKind::hex8;
      bi.first = (uint32_t)m.hexes.size();
      snprintf(bi.name, sizeof bi.name, "volume_%u", b + 1);
      snprintf(bi.source_type, sizeof bi.source_type, "HEX8");
      if (!m.blocks.push_back(bi)) return d.fail(Status::out_of_memory, "out of memory");
      block_of_run = b;
    }
    if (!m.hexes.push_back(s.hex_nodes[h])) return d.fail(Status::out_of_memory, "out of memory");
    m.blocks.back().count++;
  }
  return Status::ok;
}

// Forwards weave progress to the host and enforces the time limits (the weaver checks them
// between operations too; this catches them at the progress calls).
struct ProgressBridge {
  stc_progress_fn host = nullptr;
  void* user = nullptr;
  stc::TimeLimit limit;  // max_seconds and max_cpu_seconds from the start of stc_weave
  stc::TimeLimit::Hit timed_out = stc::TimeLimit::none;  // the limit that stopped the weave
  size_t hexes = 0;      // the hexes of the last progress call
};
int progress_bridge(void* u, double fraction, size_t hexes) {
  ProgressBridge* b = static_cast<ProgressBridge*>(u);
  b->hexes = hexes;
  if (b->limit.set()) {
    b->timed_out = b->limit.reached();
    if (b->timed_out != stc::TimeLimit::none) return 1;
  }
  return b->host ? b->host(b->user, fraction, hexes) : 0;
}

}  // namespace

extern "C" {

const char* stc_version(void) { return STC_VERSION_STRING; }
int stc_version_number(void) { return STC_VERSION_NUMBER; }
const char* stc_status_name(stc_status status) {
  return stc::status_name(static_cast<Status>(status));
}

stc_status stc_context_create(const stc_context_options* options, stc_context** out) {
  if (!out) return STC_ERROR_INVALID_ARGUMENT;
  *out = nullptr;
  stc::HostAllocator host;
  size_t limit = 0;
  if (options) {
    if (options->struct_size < sizeof(stc_context_options)) return STC_ERROR_INVALID_ARGUMENT;
    if (options->allocator) {
      const stc_allocator* al = options->allocator;
      const bool any = al->alloc || al->realloc || al->free;
      if (any && (!al->alloc || !al->free)) return STC_ERROR_INVALID_ARGUMENT;
      host.user = al->user;
      host.alloc = al->alloc;
      host.realloc = al->realloc;
      host.free = al->free;
    }
    limit = options->memory_limit_bytes;
  }
  void* p = host.alloc ? host.alloc(host.user, sizeof(stc_context)) : malloc(sizeof(stc_context));
  if (!p) return STC_ERROR_OUT_OF_MEMORY;
  stc_context* ctx = new (p) stc_context(host);
  ctx->alloc.set_limit(limit);
  *out = ctx;
  return STC_OK;
}

void stc_context_destroy(stc_context* ctx) {
  if (!ctx) return;
  adopt(ctx, nullptr, nullptr);
  const stc::HostAllocator host = ctx->host;
  ctx->~stc_context();
  if (host.free) host.free(host.user, ctx);
  else free(ctx);
}

const char* stc_errmsg(const stc_context* ctx) {
  return ctx ? ctx->diag.message() : "no context (NULL)";
}
stc_status stc_last_status(const stc_context* ctx) {
  return ctx ? ctx->last : STC_ERROR_INVALID_ARGUMENT;
}

stc_status stc_load_hex_mesh(stc_context* ctx, size_t num_nodes, const double* xyz,
                             size_t num_hexes, const uint32_t* hex_nodes) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if ((!xyz && num_nodes) || (!hex_nodes && num_hexes))
    return fail(ctx, Status::invalid_argument, "xyz and hex_nodes must not be NULL");
  if (num_hexes == 0) return fail(ctx, Status::empty_mesh, "the hex mesh has no hexes");
  return finish(ctx, load_arrays(ctx, num_nodes, xyz, num_hexes, hex_nodes, 0, nullptr));
}

stc_status stc_load_surface(stc_context* ctx, size_t num_nodes, const double* xyz,
                            size_t num_quads, const uint32_t* quad_nodes) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if ((!xyz && num_nodes) || (!quad_nodes && num_quads))
    return fail(ctx, Status::invalid_argument, "xyz and quad_nodes must not be NULL");
  if (num_quads == 0) return fail(ctx, Status::empty_mesh, "the surface has no quads");
  return finish(ctx, load_arrays(ctx, num_nodes, xyz, 0, nullptr, num_quads, quad_nodes));
}

stc_status stc_read_mesh(stc_context* ctx, const char* path, stc_file_format format) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!path) return fail(ctx, Status::invalid_argument, "path must not be NULL");
  stc::Mesh* m = make<stc::Mesh>(ctx->alloc);
  if (!m) return fail(ctx, Status::out_of_memory, "out of memory creating a mesh");
  Status st = read_any(path, format, *m, ctx->diag);
  if (st != Status::ok) {
    destroy(ctx->alloc, m);
    return finish(ctx, st);
  }
  st = adopt_built(ctx, m);
  if (st != Status::ok && strncmp(ctx->diag.message(), path, strlen(path)) != 0)
    ctx->diag.prefix("%s: ", path);
  return finish(ctx, st);
}

stc_status stc_get_mesh_info(stc_context* ctx, stc_mesh_info* info) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!info || info->struct_size < sizeof(stc_mesh_info))
    return fail(ctx, Status::invalid_argument, "info must be non-NULL with struct_size set");
  if (!has_mesh(ctx)) return fail(ctx, Status::no_mesh, "no mesh loaded");
  const stc::Mesh& m = *ctx->mesh;
  info->nodes = m.xyz.size();
  info->hexes = m.hexes.size();
  info->quads = m.quads.size();
  info->blocks = m.blocks.size();
  stc::Vec3 lo, hi;
  stc::bounding_box(m, &lo, &hi);
  info->bbox_min[0] = lo.x; info->bbox_min[1] = lo.y; info->bbox_min[2] = lo.z;
  info->bbox_max[0] = hi.x; info->bbox_max[1] = hi.y; info->bbox_max[2] = hi.z;
  return finish(ctx, Status::ok);
}

stc_status stc_get_nodes(stc_context* ctx, double* xyz, size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!has_mesh(ctx)) return fail(ctx, Status::no_mesh, "no mesh loaded");
  const stc::Mesh& m = *ctx->mesh;
  return fill_buffer(ctx, xyz, capacity, count, m.xyz.size(), [&](double* o, size_t i) {
    const stc::Vec3& p = m.xyz[stc::NodeId((uint32_t)i)];
    o[3 * i] = p.x;
    o[3 * i + 1] = p.y;
    o[3 * i + 2] = p.z;
  });
}

stc_status stc_get_hexes(stc_context* ctx, uint32_t* hex_nodes, size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!has_mesh(ctx)) return fail(ctx, Status::no_mesh, "no mesh loaded");
  const stc::Mesh& m = *ctx->mesh;
  return fill_buffer(ctx, hex_nodes, capacity, count, m.hexes.size(), [&](uint32_t* o, size_t i) {
    for (int k = 0; k < 8; ++k) o[8 * i + k] = m.hexes[stc::HexId((uint32_t)i)].n[k].idx();
  });
}

stc_status stc_get_quads(stc_context* ctx, uint32_t* quad_nodes, size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!has_mesh(ctx)) return fail(ctx, Status::no_mesh, "no mesh loaded");
  const stc::Mesh& m = *ctx->mesh;
  return fill_buffer(ctx, quad_nodes, capacity, count, m.quads.size(), [&](uint32_t* o, size_t i) {
    for (int k = 0; k < 4; ++k) o[4 * i + k] = m.quads[stc::QuadId((uint32_t)i)].n[k].idx();
  });
}

stc_status stc_write_exodus(stc_context* ctx, const char* path, const stc_write_options* options) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!path) return fail(ctx, Status::invalid_argument, "path must not be NULL");
  stc_write_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  if (options) {
    // The first version of the struct ended at title; fields added after it are taken only
    // when the caller's struct_size covers them (zero otherwise).
    if (options->struct_size < kWriteOptionsV1) {
      ctx->diag.fail(Status::invalid_argument,
                     "stc_write_options.struct_size is too small (%zu; at least %zu)",
                     options->struct_size, kWriteOptionsV1);
      return finish(ctx, Status::invalid_argument);
    }
    memcpy(&o, options, options->struct_size < sizeof o ? options->struct_size : sizeof o);
    o.struct_size = sizeof o;
  }
  if (!has_mesh(ctx)) return fail(ctx, Status::no_mesh, "no mesh loaded: nothing to write");
  return finish(ctx, write_current(ctx, path, o));
}

stc_status stc_check_mesh_file(stc_context* ctx, const char* mesh_path, const char* surface_path,
                               stc_mesh_check* out) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!mesh_path || !out || out->struct_size < sizeof(stc_mesh_check))
    return fail(ctx, Status::invalid_argument,
                "mesh_path and out must be non-NULL, out->struct_size set");
  stc::Mesh mesh(ctx->alloc), surface(ctx->alloc);
  Status st = read_any(mesh_path, STC_FORMAT_AUTO, mesh, ctx->diag);
  if (st == Status::ok && surface_path) st = read_any(surface_path, STC_FORMAT_AUTO, surface, ctx->diag);
  stc::geom::MeshCheckReport r;
  if (st == Status::ok)
    st = stc::geom::check_hex_mesh(mesh, surface_path ? &surface : nullptr, r, ctx->diag);
  if (st != Status::ok) return finish(ctx, st);
  snprintf(ctx->check_message, sizeof ctx->check_message, "%s", r.message);
  const size_t size = out->struct_size;
  memset(out, 0, sizeof *out);
  out->struct_size = size;
  out->valid = r.valid ? 1 : 0;
  out->message = ctx->check_message;
  out->first_failure = stc::geom::mesh_check_failure_name(r.first_failure);
  out->hexes = r.hexes;
  out->nodes = r.nodes;
  out->boundary_quads = r.boundary_quads;
  out->degenerate_hexes = r.degenerate_hexes;
  out->faces_in_3plus_hexes = r.faces_in_3plus_hexes;
  out->hex_pairs_sharing_2plus_faces = r.hex_pairs_sharing_2plus_faces;
  out->bad_edges = r.bad_edges;
  out->bad_boundary_edges = r.bad_boundary_edges;
  out->bad_vertex_links = r.bad_vertex_links;
  out->euler = r.euler;
  out->boundary_euler = r.boundary_euler;
  out->has_surface = r.has_surface ? 1 : 0;
  out->input_quads = r.input_quads;
  out->input_quads_missing = r.input_quads_missing;
  out->extra_boundary_quads = r.extra_boundary_quads;
  out->min_scaled_jacobian = r.quality.min;
  out->max_scaled_jacobian = r.quality.max;
  out->mean_scaled_jacobian = r.quality.mean;
  out->worst_hex = r.quality.worst_hex;
  out->inverted_hexes = r.quality.inverted;
  out->hexes_below_0_2 = r.quality.below_0_2;
  for (int k = 0; k < 10; ++k) out->histogram[k] = r.quality.histogram[k];
  return finish(ctx, Status::ok);
}

// Boundary nodes (fixed == 1) whose coordinates are no input node's slide (fixed = 2): the
// new nodes of a boundary that wedge resolution changed, which resolution placed on the input
// surface; input nodes are at their input coordinates exactly.
static Status mark_sliding(const stc::Mesh& m, const stc::Mesh& input, stc::Vec<uint8_t>& fixed,
                           stc::Diag& d) {
  stc::Vec<stc::Vec3> pts(m.xyz.raw().alloc());
  if (!pts.reserve(input.xyz.size()))
    return d.fail(Status::out_of_memory, "out of memory for %zu input positions", input.xyz.size());
  const auto less = [](const stc::Vec3& a, const stc::Vec3& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
  };
  for (stc::NodeId v : input.xyz.ids()) (void)pts.push_back(input.xyz[v]);
  std::sort(pts.begin(), pts.end(), less);
  for (stc::NodeId v : m.xyz.ids())
    if (fixed[v.idx()] == 1 && !std::binary_search(pts.begin(), pts.end(), m.xyz[v], less))
      fixed[v.idx()] = 2;
  return Status::ok;
}

// Smooths m (a copy of the current mesh, or of a mesh about to become current) as stc_smooth
// does: boundary nodes fixed, or, when input (the input surface of a changed boundary) is given,
// the boundary nodes that are not input nodes sliding on it.
static Status smooth_on_surface(stc::Mesh& m, const stc::Mesh* input, stc::geom::SmoothOptions so,
                                stc::geom::SmoothReport& r, stc::Alloc& a, stc::Diag& d) {
  stc::Vec<uint8_t> fixed(a);
  stc::geom::SurfaceProjector input_surface(a);
  Status st = stc::geom::boundary_node_mask(m, fixed, d);
  if (st == Status::ok && input) {
    st = mark_sliding(m, *input, fixed, d);
    if (st == Status::ok) st = input_surface.build(input->xyz, input->quads, d);
    so.slide_surface = &input_surface;
  }
  if (st == Status::ok) st = stc::geom::smooth_mesh(m, fixed, so, r, d);
  return st;
}

stc_status stc_smooth(stc_context* ctx, const stc_smooth_options* options, stc_smooth_report* report) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  stc::geom::SmoothOptions so;
  so.laplacian_iterations = 20;
  if (options) {
    // Callers built before the time limits end at max_seconds: they get none. Any other size
    // short of the whole struct is no struct this header ever had.
    const size_t size = options->struct_size;
    const size_t before_limits = offsetof(stc_smooth_options, max_seconds);
    if (size != before_limits && size < sizeof(stc_smooth_options))
      return finish(ctx, ctx->diag.fail(Status::invalid_argument,
                                        "stc_smooth_options.struct_size %zu is neither %zu (before "
                                        "the time limits) nor at least %zu",
                                        size, before_limits, sizeof(stc_smooth_options)));
    so.laplacian_iterations = options->laplacian_iterations;
    so.max_iterations = options->max_iterations;
    if (options->tolerance > 0) so.tolerance = options->tolerance;
    if (size >= sizeof(stc_smooth_options)) {
      so.max_seconds = options->max_seconds;
      so.max_cpu_seconds = options->max_cpu_seconds;
    }
    if (!(so.max_seconds >= 0) || !(so.max_cpu_seconds >= 0))
      return finish(ctx, ctx->diag.fail(Status::invalid_argument,
                                        "stc_smooth_options: max_seconds %g and max_cpu_seconds "
                                        "%g must be >= 0",
                                        so.max_seconds, so.max_cpu_seconds));
  }
  if (report && report->struct_size < offsetof(stc_smooth_report, untangle_iterations))
    return fail(ctx, Status::invalid_argument, "stc_smooth_report.struct_size is too small");
  if (!has_mesh(ctx) || ctx->mesh->hexes.empty())
    return fail(ctx, Status::no_mesh, "no hex mesh loaded: nothing to smooth");
  // Smooth a copy, so that a failure leaves the mesh as it was.
  stc::Mesh* m = make<stc::Mesh>(ctx->alloc);
  if (!m) return fail(ctx, Status::out_of_memory, "out of memory");
  stc::geom::SmoothReport r;
  Status st = m->copy_from(*ctx->mesh, ctx->diag);
  const SmoothMemo* memo = ctx->smooth_memo;
  if (st == Status::ok && memo && memo->options.laplacian_iterations == so.laplacian_iterations &&
      memo->options.max_iterations == so.max_iterations && memo->options.tolerance == so.tolerance &&
      memo_matches(memo, *m)) {
    const double t0 = stc::wall_seconds();
    if (!m->xyz.copy_from(memo->after)) st = ctx->diag.fail(Status::out_of_memory, "out of memory");
    r = memo->report;
    r.seconds = stc::wall_seconds() - t0;  // the work done in this call
  } else if (st == Status::ok) {
    st = smooth_on_surface(*m, ctx->input_surface, so, r, ctx->alloc, ctx->diag);
  }
  if (st != Status::ok) {
    destroy(ctx->alloc, m);
    return finish(ctx, st);
  }
  // The STC keeps its topology; only the 3-cell positions change.
  if (ctx->dual && ctx->dual->node_xyz.size() == m->xyz.size()) {
    for (stc::NodeId n : m->xyz.ids()) ctx->dual->node_xyz[n] = m->xyz[n];
  }
  destroy(ctx->alloc, ctx->mesh);
  destroy(ctx->alloc, ctx->smooth_memo);  // of the mesh before
  ctx->smooth_memo = nullptr;
  ctx->mesh = m;
  if (report) {
    const size_t size = report->struct_size;
    memset(report, 0, size < sizeof *report ? size : sizeof *report);
    report->struct_size = size;
    report->min_scaled_jacobian_before = r.min_sj_before;
    report->min_scaled_jacobian_after = r.min_sj_after;
    report->inverted_before = r.inverted_before;
    report->inverted_after = r.inverted_after;
    report->free_nodes = r.free_nodes;
    report->laplacian_iterations = r.laplacian_iterations;
    report->iterations = r.iterations;
    report->converged = r.converged ? 1 : 0;
    report->seconds = r.seconds;
    if (size >= offsetof(stc_smooth_report, kept) + sizeof report->kept) {
      report->untangle_iterations = r.untangle_iterations;
      report->kept = r.kept;
    }
    if (size >= offsetof(stc_smooth_report, slide_nodes) + sizeof report->slide_nodes)
      report->slide_nodes = r.slide_nodes;
    if (size >= offsetof(stc_smooth_report, maxmin_moves) + sizeof report->maxmin_moves) {
      report->maxmin_sweeps = r.maxmin_sweeps;
      report->maxmin_moves = r.maxmin_moves;
    }
  }
  return finish(ctx, Status::ok);
}

// ---- STC queries ----------------------------------------------------------------------------

stc_status stc_get_dual_counts(stc_context* ctx, stc_dual_counts* c) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!c || c->struct_size < sizeof(stc_dual_counts))
    return fail(ctx, Status::invalid_argument, "counts must be non-NULL with struct_size set");
  if (need_dual(ctx) != STC_OK) return ctx->last;
  const stc::Stc& s = *ctx->dual;
  const stc::DualIndex& du = s.dual;
  c->centroids = s.num_hexes();
  c->stc_edges = du.num_faces;
  c->two_cells = du.edge_a.size();
  c->three_cells = s.node_xyz.size();
  c->chords = du.chord_flags.size();
  c->open_chords = c->blind_chords = c->self_intersecting_chords = 0;
  for (stc::ChordId ch : du.chord_flags.ids()) {
    const uint8_t f = du.chord_flags[ch];
    if (f & stc::kChordBlind) c->blind_chords++;
    else c->open_chords++;
    if (f & stc::kChordSelfIntersecting) c->self_intersecting_chords++;
  }
  c->sheets = du.sheet_euler.size();
  c->self_intersecting_sheets = 0;
  for (stc::SheetId sh : du.sheet_self_intersecting.ids())
    if (du.sheet_self_intersecting[sh]) c->self_intersecting_sheets++;
  c->loops = du.loop_sheet.size();
  c->boundary_quads = s.quad_nodes.size();
  return finish(ctx, Status::ok);
}

stc_status stc_check(stc_context* ctx) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (need_dual(ctx) != STC_OK) return ctx->last;
  return finish(ctx, stc::check_stc(*ctx->dual, ctx->diag));
}

static bool bad_chord(stc_context* ctx, uint32_t chord) {
  if (chord < ctx->dual->dual.chord_flags.size()) return false;
  ctx->diag.fail(Status::not_found, "chord %u does not exist (%zu chords)", chord,
                 ctx->dual->dual.chord_flags.size());
  finish(ctx, Status::not_found);
  return true;
}

stc_status stc_get_chord_info(stc_context* ctx, uint32_t chord, stc_chord_info* info) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!info || info->struct_size < sizeof(stc_chord_info))
    return fail(ctx, Status::invalid_argument, "info must be non-NULL with struct_size set");
  if (need_dual(ctx) != STC_OK || bad_chord(ctx, chord)) return ctx->last;
  const stc::DualIndex& du = ctx->dual->dual;
  const stc::ChordId ch(chord);
  info->length = du.chord_steps.row_size(ch);
  info->blind = (du.chord_flags[ch] & stc::kChordBlind) ? 1 : 0;
  info->self_intersecting = (du.chord_flags[ch] & stc::kChordSelfIntersecting) ? 1 : 0;
  info->sheets[0] = du.chord_sheet_a[ch].idx();
  info->sheets[1] = du.chord_sheet_b[ch].idx();
  return finish(ctx, Status::ok);
}

stc_status stc_get_chord_hexes(stc_context* ctx, uint32_t chord, uint32_t* hexes,
                               size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (need_dual(ctx) != STC_OK || bad_chord(ctx, chord)) return ctx->last;
  const stc::DualIndex& du = ctx->dual->dual;
  const stc::ChordId ch(chord);
  const stc::ChordStep* steps = du.chord_steps.row(ch);
  return fill_buffer(ctx, hexes, capacity, count, du.chord_steps.row_size(ch),
                     [&](uint32_t* o, size_t i) { o[i] = steps[i].hex.idx(); });
}

stc_status stc_get_chord_faces(stc_context* ctx, uint32_t chord, uint32_t* faces,
                               size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (need_dual(ctx) != STC_OK || bad_chord(ctx, chord)) return ctx->last;
  const stc::DualIndex& du = ctx->dual->dual;
  const stc::ChordId ch(chord);
  const stc::ChordStep* steps = du.chord_steps.row(ch);
  const size_t n = du.chord_steps.row_size(ch);
  const bool blind = du.chord_flags[ch] & stc::kChordBlind;
  // Face i is the one entering step i; an open chord also crosses the exit face of its last hex.
  const size_t nf = blind ? n : n + 1;
  if (!count) return fail(ctx, Status::invalid_argument, "count must not be NULL");
  return fill_buffer(ctx, faces, capacity, count, nf * 2, [&](uint32_t* o, size_t k) {
    const size_t i = k / 2;
    uint32_t hex, face;
    if (i < n) {
      hex = steps[i].hex.idx();
      face = steps[i].enter_face;
    } else {
      hex = steps[n - 1].hex.idx();
      face = (uint32_t)(steps[n - 1].enter_face ^ 1);
    }
    o[k] = (k % 2 == 0) ? hex : stc::hex::kFaceToExodusSide[face];
  });
}

static bool bad_sheet(stc_context* ctx, uint32_t sheet) {
  if (sheet < ctx->dual->dual.sheet_euler.size()) return false;
  ctx->diag.fail(Status::not_found, "sheet %u does not exist (%zu sheets)", sheet,
                 ctx->dual->dual.sheet_euler.size());
  finish(ctx, Status::not_found);
  return true;
}

stc_status stc_get_sheet_info(stc_context* ctx, uint32_t sheet, stc_sheet_info* info) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!info || info->struct_size < sizeof(stc_sheet_info))
    return fail(ctx, Status::invalid_argument, "info must be non-NULL with struct_size set");
  if (need_dual(ctx) != STC_OK || bad_sheet(ctx, sheet)) return ctx->last;
  const stc::DualIndex& du = ctx->dual->dual;
  const stc::SheetId sh(sheet);
  info->hexes = du.sheet_hexes.row_size(sh);
  info->chords = du.sheet_chords.row_size(sh);
  info->loops = du.sheet_loops.row_size(sh);
  info->two_cells = du.sheet_two_cells[sh];
  info->euler_characteristic = du.sheet_euler[sh];
  info->self_intersecting = du.sheet_self_intersecting[sh] ? 1 : 0;
  return finish(ctx, Status::ok);
}

stc_status stc_get_sheet_hexes(stc_context* ctx, uint32_t sheet, uint32_t* hexes,
                               size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (need_dual(ctx) != STC_OK || bad_sheet(ctx, sheet)) return ctx->last;
  const stc::DualIndex& du = ctx->dual->dual;
  const stc::HexId* row = du.sheet_hexes.row(stc::SheetId(sheet));
  return fill_buffer(ctx, hexes, capacity, count, du.sheet_hexes.row_size(stc::SheetId(sheet)),
                     [&](uint32_t* o, size_t i) { o[i] = row[i].idx(); });
}

stc_status stc_get_sheet_chords(stc_context* ctx, uint32_t sheet, uint32_t* chords,
                                size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (need_dual(ctx) != STC_OK || bad_sheet(ctx, sheet)) return ctx->last;
  const stc::DualIndex& du = ctx->dual->dual;
  const stc::ChordId* row = du.sheet_chords.row(stc::SheetId(sheet));
  return fill_buffer(ctx, chords, capacity, count, du.sheet_chords.row_size(stc::SheetId(sheet)),
                     [&](uint32_t* o, size_t i) { o[i] = row[i].idx(); });
}

stc_status stc_get_sheet_loops(stc_context* ctx, uint32_t sheet, uint32_t* loops,
                               size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (need_dual(ctx) != STC_OK || bad_sheet(ctx, sheet)) return ctx->last;
  const stc::DualIndex& du = ctx->dual->dual;
  const stc::LoopId* row = du.sheet_loops.row(stc::SheetId(sheet));
  return fill_buffer(ctx, loops, capacity, count, du.sheet_loops.row_size(stc::SheetId(sheet)),
                     [&](uint32_t* o, size_t i) { o[i] = row[i].idx(); });
}

stc_status stc_get_hex_dual(stc_context* ctx, uint32_t hex, uint32_t chords[3],
                            uint32_t sheets[3]) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!chords || !sheets)
    return fail(ctx, Status::invalid_argument, "chords and sheets must not be NULL");
  if (need_dual(ctx) != STC_OK) return ctx->last;
  if (hex >= ctx->dual->num_hexes()) {
    ctx->diag.fail(Status::not_found, "hex %u does not exist (%zu hexes)", hex,
                   ctx->dual->num_hexes());
    return finish(ctx, Status::not_found);
  }
  const stc::DualIndex& du = ctx->dual->dual;
  for (int a = 0; a < 3; ++a) {
    chords[a] = du.hex_chord[3 * hex + a].idx();
    sheets[a] = du.hex_sheet[3 * hex + a].idx();
  }
  return finish(ctx, Status::ok);
}

static bool bad_loop(stc_context* ctx, uint32_t loop) {
  if (loop < ctx->dual->dual.loop_sheet.size()) return false;
  ctx->diag.fail(Status::not_found, "loop %u does not exist (%zu loops)", loop,
                 ctx->dual->dual.loop_sheet.size());
  finish(ctx, Status::not_found);
  return true;
}

stc_status stc_get_loop_faces(stc_context* ctx, uint32_t loop, uint32_t* faces,
                              size_t capacity, size_t* count) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (need_dual(ctx) != STC_OK || bad_loop(ctx, loop)) return ctx->last;
  const stc::Stc& s = *ctx->dual;
  const stc::DualIndex& du = s.dual;
  const stc::QuadId* row = du.loop_quads.row(stc::LoopId(loop));
  const size_t n = du.loop_quads.row_size(stc::LoopId(loop));
  return fill_buffer(ctx, faces, capacity, count, 2 * n, [&](uint32_t* o, size_t k) {
    const stc::HalfFaceId hf = s.quad_link[row[k / 2]];
    o[k] = (k % 2 == 0) ? stc::hex_of(hf).idx() : stc::hex::kFaceToExodusSide[stc::local_face(hf)];
  });
}

stc_status stc_get_loop_sheet(stc_context* ctx, uint32_t loop, uint32_t* sheet) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!sheet) return fail(ctx, Status::invalid_argument, "sheet must not be NULL");
  if (need_dual(ctx) != STC_OK || bad_loop(ctx, loop)) return ctx->last;
  *sheet = ctx->dual->dual.loop_sheet[stc::LoopId(loop)].idx();
  return finish(ctx, Status::ok);
}

stc_status stc_write_sheet_diagrams(stc_context* ctx, const char* dir) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!dir) return fail(ctx, Status::invalid_argument, "dir must not be NULL");
  if (need_dual(ctx) != STC_OK) return ctx->last;
  return finish(ctx, stc::write_sheet_diagrams(*ctx->dual, dir, ctx->diag));
}

namespace {

// What the boundary pillow decided and measured (stc_weave_report's pillow fields).
struct PillowTrial {
  stc::geom::BoundaryShape shape;
  stc::geom::BoundaryPillowReport pillow;
  // Trial smoothings (0 when not run): without the pillow, with 1..4 layers.
  size_t inverted_without = 0, inverted_with[4] = {};
  double min_without = 0, min_with[4] = {};
  double seconds = 0;
  // boundary_pillow returned with m = mesh_from_stc(s) and s unchanged (no trial needed): the
  // caller need not build m again.
  bool mesh_is_current = false;
};

// The boundary mesh of m: its nodes and the STC's boundary quads, as stc_write_boundary_obj
// writes it for the final check.
Status boundary_surface(const stc::Stc& s, const stc::Mesh& m, stc::Mesh& out, stc::Diag& d) {
  out.clear();
  if (!out.xyz.copy_from(m.xyz) || !out.quads.copy_from(s.quad_nodes))
    return d.fail(Status::out_of_memory, "out of memory");
  return Status::ok;
}

// STC_PILLOW_WHEN_NEEDED: nothing happens unless a hex has a bad corner fixed by the surface or
// the placement has an inverted hex (smoothing never makes a mesh worse, so a placement without
// one keeps none: a box is untouched). Then a copy of the mesh is smoothed as stc_smooth would,
// and the STC is pillowed, one layer at a time up to po.layers (a further layer only while the
// last one left inverted hexes), each smoothed the same way (plantri survey: trials on 64 of
// the 72 meshes, 15.9 s in all, about three times the final smoothing of those meshes, 5.0 s). The state kept is the best of these that passes the mesh check against
// its boundary: fewest inverted hexes, then the highest min scaled Jacobian; the unpillowed mesh
// when no pillow is strictly better. always: po.layers layers without trials. m is scratch (the
// caller rebuilds it from s).
Status boundary_pillow(stc::Stc& s, const stc::Mesh* input, const stc::geom::BoundaryPillowOptions& po,
                       const stc::WedgeOptions& wo, bool always, const stc::TimeLimit& limit, stc::Mesh& m,
                       PillowTrial& t, SmoothMemo*& memo, stc::Alloc& a, stc::Diag& d) {
  STC_TRY(stc::geom::boundary_shape(s, 0.2, t.shape, d));
  if (always) return stc::geom::pillow_boundary(s, po, wo, t.pillow, d);
  STC_TRY(mesh_from_stc(s, m, d));
  if (t.shape.fixed_bad == 0 && !stc::geom::has_inverted_hex(m)) {
    t.mesh_is_current = true;
    return Status::ok;
  }
  const double t0 = stc::wall_seconds();
  stc::geom::SmoothOptions so;
  so.laplacian_iterations = 20;  // stc_smooth's defaults
  stc::geom::SmoothReport r;
  // The smoothing of the state kept is stc_smooth's result (SmoothMemo): memo holds the best
  // trial's, cur the one being made. Running out of memory for them only loses the reuse.
  SmoothMemo* cur = make<SmoothMemo>(a);
  const auto smooth_trial = [&]() {
    const bool keep = cur && cur->before.xyz.copy_from(m.xyz) && cur->before.hexes.copy_from(m.hexes);
    // The weave's time limits bound the trials' smoothing too.
    if (limit.set()) {
      const stc::TimeLimit::Hit h = limit.reached();
      char what[64];
      if (h != stc::TimeLimit::none)
        return d.fail(Status::limit_exceeded, "%s reached before the boundary pillow's trials",
                      limit.describe(h, what, sizeof what));
      so.max_seconds = limit.wall_left();
      so.max_cpu_seconds = limit.cpu_left();
    }
    const Status s2 = smooth_on_surface(m, input, so, r, a, d);
    if (s2 == Status::ok && keep && cur->after.copy_from(m.xyz)) {
      cur->options = so;
      cur->report = r;
    } else if (cur) {
      cur->before.xyz.clear();  // matches no mesh with nodes
      cur->before.hexes.clear();
    }
    return s2;
  };
  const auto take_trial = [&]() {
    SmoothMemo* x = memo;
    memo = cur;
    cur = x ? x : make<SmoothMemo>(a);
  };
  Status st0 = smooth_trial();
  if (st0 != Status::ok) {
    destroy(a, cur);
    return st0;
  }
  take_trial();
  t.inverted_without = r.inverted_after;
  t.min_without = r.min_sj_after;
  size_t best_inv = r.inverted_after;
  double best_min = r.min_sj_after;
  uint32_t best = 0;  // layers of the best state
  stc::StcSnapshot snap(a), best_snap(a);
  stc::Mesh* surface = make<stc::Mesh>(a);
  Status st = surface ? snap.save(s, d) : d.fail(Status::out_of_memory, "out of memory");
  stc::geom::BoundaryPillowOptions one = po;
  one.layers = 1;
  uint32_t made = 0;
  for (uint32_t layer = 1; layer <= po.layers && st == Status::ok && (layer == 1 || r.inverted_after > 0);
       ++layer) {
    stc::geom::BoundaryPillowReport pr;
    // Each further layer is the thinner one under the boundary (BoundaryPillowOptions::depth).
    one.depth = po.depth / double(1u << (layer - 1));
    st = stc::geom::pillow_boundary(s, one, wo, pr, d);
    if (st != Status::ok) break;
    made = layer;
    stc::geom::MeshCheckReport mc;
    st = mesh_from_stc(s, m, d);
    if (st == Status::ok) st = smooth_trial();
    if (st == Status::ok) st = boundary_surface(s, m, *surface, d);
    if (st == Status::ok) st = stc::geom::check_hex_mesh(m, surface, mc, d);
    if (st != Status::ok || !mc.valid) break;
    t.inverted_with[layer - 1] = r.inverted_after;
    t.min_with[layer - 1] = r.min_sj_after;
    if (r.inverted_after < best_inv || (r.inverted_after == best_inv && r.min_sj_after > best_min)) {
      best_inv = r.inverted_after;
      best_min = r.min_sj_after;
      best = layer;
      st = best_snap.save(s, d);
      take_trial();
    }
  }
  destroy(a, surface);
  destroy(a, cur);
  t.seconds = stc::wall_seconds() - t0;
  if (st == Status::out_of_memory || st == Status::limit_exceeded) return st;
  d.clear();  // a pillow that failed its checks is not kept, and is no failure of the weave
  if (best == made && made > 0) {
    t.pillow.layers = best;
    t.pillow.hexes_after = stc::count_live_hexes(s);
    return Status::ok;
  }
  if (best > 0) {
    t.pillow.layers = best;
    STC_TRY(best_snap.restore(s, d));
    t.pillow.hexes_after = stc::count_live_hexes(s);
    return Status::ok;
  }
  return made > 0 || st != Status::ok ? snap.restore(s, d) : Status::ok;
}

// The caller's report as far as stc_weave got (stc_weave_report.stage): r is zeroed but for
// struct_size. done: the finished mesh and its STC (stage STC_STAGE_DONE), else null: the weave's
// figures are then the woven STC's, and a failed resolution gives its pass's counts and the
// wedges it names.
void fill_weave_report(stc_weave_report& r, stc_weave_stage stage, const stc::WeaveReport& wr,
                       const stc::ResolutionReport& rr, const PillowTrial& pt,
                       const stc::Mesh* mesh, const stc::Stc* done) {
  r.stage = stage;
  r.searches = wr.searches;
  r.closings_tested = wr.closings_tested;
  r.closings_resolved = wr.closings_resolved;
  r.closings_invalid = wr.closings_invalid;
  r.seconds = wr.seconds;
  // Not woven: the hexes made when a limit or a cancel stopped the weave (else 0).
  r.hexes = wr.hexes;
  if (stage == STC_STAGE_NOT_WOVEN) return;
  r.volumes = wr.volumes;
  r.hexes = done ? mesh->hexes.size() : wr.hexes;
  r.nodes = done ? mesh->xyz.size() : wr.nodes;
  r.chords = done ? done->dual.num_chords() : wr.chords;
  r.sheets = done ? done->dual.num_sheets() : wr.sheets;
  r.blind_chords = done ? done->dual.num_blind_chords() : wr.blind_chords;
  r.open_chords = r.chords - r.blind_chords;
  r.seams = wr.seams;
  r.merges = wr.merges;
  r.wedges_formed = wr.wedges;
  r.blind_created = wr.blind_created;
  r.steps = wr.steps;
  // After a failed resolution its steps are undone: what its one-at-a-time pass had done.
  const stc::ResolutionCounts& c = stage == STC_STAGE_WOVEN ? rr.pass : rr;
  r.wedges_collapsed = c.collapsed;
  r.wedges_driven = c.driven;
  r.wedges_met = c.met;
  for (int k = 0; k < 4; ++k) r.loop_cases[k] = c.cases[k];
  r.surface_quads_collapsed = c.quads_collapsed;
  r.surface_quads_opened = c.quads_opened;
  r.surface_quads_removed = rr.quads_removed;
  r.surface_quads_added = rr.quads_added;
  r.resolve_steps = c.steps;
  r.drives_undone = c.drives_undone;
  r.knot_searched = rr.searched ? 1 : 0;
  r.knot_search_trials = rr.search_trials;
  r.wedges_left = rr.left.size();
  for (size_t k = 0; k < rr.left.size() && k < STC_WEAVE_REPORT_WEDGES; ++k) {
    r.wedge_hex[k] = rr.left[k].hex.idx();
    r.wedge_apex[k] = rr.left[k].apex.idx();
  }
  r.invalid_steps_undone = rr.invalid_steps_undone;
  r.invalid_finishes = rr.invalid_finishes;
  if (stage == STC_STAGE_WOVEN) return;
  r.degree2_formed = rr.degree2_found;
  r.degree2_removed = rr.degree2_removed;
  r.surface_changed = rr.changes.empty() ? 0 : 1;
  r.hexes_before_pillow = pt.pillow.hexes_before;
  if (stage == STC_STAGE_RESOLVED) return;
  r.pillow_layers = pt.pillow.layers;
  r.boundary_bad_hexes = pt.shape.fixed_bad;
  r.trial_inverted = pt.inverted_without;
  r.trial_min_scaled_jacobian = pt.min_without;
  for (int k = 0; k < 4; ++k) {
    r.trial_inverted_pillowed[k] = pt.inverted_with[k];
    r.trial_min_scaled_jacobian_pillowed[k] = pt.min_with[k];
  }
  r.trial_seconds = pt.seconds;
}

// Copies r into the caller's report, up to its struct_size.
void give_weave_report(stc_weave_report* report, const stc_weave_report& r) {
  if (!report) return;
  const size_t size = report->struct_size < sizeof r ? report->struct_size : sizeof r;
  const size_t caller = report->struct_size;
  memcpy(report, &r, size);
  report->struct_size = caller;
}

}  // namespace

stc_status stc_weave(stc_context* ctx, const stc_weave_options* options, stc_weave_report* report) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  stc_weave_options o;
  memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.allow_wedges = 1;
  // Callers built against 0.1 end before `resolve`: they get the defaults of the newer fields.
  const size_t options_v1 = offsetof(stc_weave_options, resolve);
  const size_t report_v1 = offsetof(stc_weave_report, wedges_collapsed);
  if (report && report->struct_size < report_v1)
    return fail(ctx, Status::invalid_argument, "stc_weave_report.struct_size is too small");
  // From here on every return fills the report as far as the call got (zero: not woven).
  stc_weave_report out;
  memset(&out, 0, sizeof out);
  give_weave_report(report, out);
  if (options) {
    if (options->struct_size < options_v1)
      return fail(ctx, Status::invalid_argument, "stc_weave_options.struct_size is too small");
    memcpy(&o, options, options->struct_size < sizeof o ? options->struct_size : sizeof o);
    o.struct_size = sizeof o;
  }
  if (!has_mesh(ctx) || ctx->mesh->quads.empty())
    return fail(ctx, Status::no_mesh, "no quad surface loaded: load one with stc_load_surface or stc_read_mesh");
  if (o.max_seconds < 0) return fail(ctx, Status::invalid_argument, "max_seconds must be >= 0");
  if (!(o.max_cpu_seconds >= 0))
    return fail(ctx, Status::invalid_argument, "max_cpu_seconds must be >= 0");
  if (o.resolve < 0 || o.resolve > STC_RESOLVE_NONE)
    return finish(ctx, ctx->diag.fail(Status::invalid_argument, "stc_weave_options.resolve = %d is not an stc_resolve_strategy", o.resolve));
  if (o.boundary_pillow < 0 || o.boundary_pillow > STC_PILLOW_ALWAYS)
    return finish(ctx, ctx->diag.fail(Status::invalid_argument, "stc_weave_options.boundary_pillow = %d is not an stc_boundary_pillow", o.boundary_pillow));
  if (o.pillow_layers < 0 || o.pillow_layers > 4)
    return finish(ctx, ctx->diag.fail(Status::invalid_argument, "stc_weave_options.pillow_layers = %d is not in 0..4", o.pillow_layers));

  ProgressBridge bridge;
  bridge.host = o.progress;
  bridge.user = o.progress_user;
  bridge.limit = stc::TimeLimit(o.max_seconds, o.max_cpu_seconds);
  stc::WeaveOptions wo;
  wo.progress = progress_bridge;
  wo.progress_user = &bridge;
  wo.max_steps = o.max_steps;
  wo.max_hexes = o.max_hexes;
  wo.max_seconds = o.max_seconds;
  wo.max_cpu_seconds = o.max_cpu_seconds;
  wo.allow_wedges = o.allow_wedges != 0;
  wo.validate_each_step = o.validate_each_step != 0;
  stc::ResolveOptions ro;
  ro.strategy = o.resolve == STC_RESOLVE_COLLAPSE ? stc::ResolveStrategy::collapse_only
                : o.resolve == STC_RESOLVE_DRIVE  ? stc::ResolveStrategy::drive_only
                                                  : stc::ResolveStrategy::drive_then_collapse;
  ro.preserve_surface = o.preserve_surface != 0;
  ro.wedge.validate = true;  // every step is checked and undone when invalid
  // The weave looks for closings whose wedges resolve with these options.
  if (o.resolve != STC_RESOLVE_NONE) wo.resolve = &ro;

  stc::Stc* woven = make<stc::Stc>(ctx->alloc);
  stc::Mesh* m = make<stc::Mesh>(ctx->alloc);
  stc::WeaveReport wr(ctx->alloc);
  stc::ResolutionReport rr(ctx->alloc);
  Status st = (woven && m) ? Status::ok : ctx->diag.fail(Status::out_of_memory, "out of memory");
  stc_weave_stage stage = STC_STAGE_NOT_WOVEN;
  if (st == Status::ok) st = stc::weave(*ctx->mesh, wo, *woven, wr, ctx->diag);
  if (st == Status::cancelled && bridge.timed_out != stc::TimeLimit::none) {
    char what[64];
    wr.hexes = bridge.hexes;
    st = ctx->diag.fail(Status::limit_exceeded, "%s reached after %zu hexes",
                        bridge.limit.describe(bridge.timed_out, what, sizeof what), bridge.hexes);
  }
  if (st == Status::ok) stage = STC_STAGE_WOVEN;
  if (st == Status::ok && wr.wedges > 0) {
    if (o.resolve == STC_RESOLVE_NONE) {
      // The wedges left are all of them (the report lists them).
      st = stc::find_wedges(*woven, rr.left, ctx->diag);
      if (st == Status::ok)
        st = ctx->diag.fail(Status::unsupported,
                            "weaving formed %zu wedges and stc_weave_options.resolve is "
                            "STC_RESOLVE_NONE: a mesh with wedges is not a hex mesh",
                            wr.wedges);
    } else {
      // The cavity re-weave only for the closing kept: on every tested closing it would cost
      // whole weaves of cavities.
      stc::ResolveOptions kept = ro;
      kept.reweave_cavity = o.reweave_cavity != 0;
      kept.cavity_limit = bridge.limit;  // the deadlines of this call, not a fresh start
      st = stc::resolve_wedges(*woven, kept, rr, ctx->diag);
      if (st == Status::ok) wr.hexes = stc::count_live_hexes(*woven);
    }
  }
  if (st == Status::ok) stage = STC_STAGE_RESOLVED;
  // The boundary pillow (stc_weave.h says when), on the resolved STC before it becomes a mesh.
  PillowTrial pt;
  SmoothMemo* memo = nullptr;  // the trial's smoothing of the state kept, for stc_smooth
  if (st == Status::ok) pt.pillow.hexes_before = pt.pillow.hexes_after = stc::count_live_hexes(*woven);
  if (st == Status::ok && o.boundary_pillow != STC_PILLOW_OFF) {
    stc::geom::BoundaryPillowOptions po;
    po.layers = o.pillow_layers > 0 ? (uint32_t)o.pillow_layers : 2u;
    st = boundary_pillow(*woven, rr.changes.empty() ? nullptr : ctx->mesh, po, ro.wedge,
                         o.boundary_pillow == STC_PILLOW_ALWAYS, bridge.limit, *m, pt, memo,
                         ctx->alloc, ctx->diag);
  }
  if (st == Status::ok && !pt.mesh_is_current) st = mesh_from_stc(*woven, *m, ctx->diag);
  if (st != Status::ok) {
    fill_weave_report(out, stage, wr, rr, pt, nullptr, nullptr);
    give_weave_report(report, out);
    destroy(ctx->alloc, woven);
    destroy(ctx->alloc, m);
    destroy(ctx->alloc, memo);
    return finish(ctx, st);
  }
  // A changed boundary keeps the input surface: stc_smooth slides the new nodes on it.
  stc::Mesh* input = nullptr;
  if (!rr.changes.empty()) {
    input = ctx->mesh;
    ctx->mesh = nullptr;
  }
  adopt(ctx, m, woven);
  ctx->input_surface = input;
  ctx->smooth_memo = memo;
  fill_weave_report(out, STC_STAGE_DONE, wr, rr, pt, ctx->mesh, ctx->dual);
  give_weave_report(report, out);
  return finish(ctx, Status::ok);
}

stc_status stc_write_boundary_obj(stc_context* ctx, const char* path, int overwrite) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (!path || !*path) return fail(ctx, Status::invalid_argument, "no output path");
  if (!ctx->dual || !ctx->mesh)
    return fail(ctx, Status::no_mesh, "no hex mesh with an STC: weave or load one first");
  stc::Mesh b(ctx->alloc);
  if (!b.xyz.copy_from(ctx->dual->node_xyz) || !b.quads.copy_from(ctx->dual->quad_nodes))
    return fail(ctx, Status::out_of_memory, "out of memory copying the boundary");
  return finish(ctx, stc::write_obj(path, b, overwrite != 0, ctx->diag));
}

static stc_status edit_current(stc_context* ctx, bool coarsen, uint32_t a, uint32_t b, uint32_t c,
                               stc_drive_direction dir, stc_edit_report* report) {
  if (report && report->struct_size < sizeof(stc_edit_report))
    return fail(ctx, Status::invalid_argument, "stc_edit_report.struct_size is too small");
  if (need_dual(ctx) != STC_OK) return ctx->last;
  // Edit a copy of the STC, so that a failure leaves the context as it was.
  stc::Stc* s = make<stc::Stc>(ctx->alloc);
  stc::Mesh* m = make<stc::Mesh>(ctx->alloc);
  if (!s || !m) {
    destroy(ctx->alloc, s);
    destroy(ctx->alloc, m);
    return fail(ctx, Status::out_of_memory, "out of memory");
  }
  Status st = stc::build_stc_from_hexes(*ctx->mesh, *s, ctx->diag);
  stc::EditOptions o;
  stc::EditReport r;
  if (st == Status::ok) {
    if (coarsen) {
      stc::HalfFaceId hf;
      st = stc::face_from_exodus(*s, a, b, &hf, ctx->diag);
      if (st == Status::ok) st = stc::coarsen(*s, hf, o, r, ctx->diag);
    } else {
      const size_t nn = s->node_xyz.size();
      if (a == 0 || b == 0 || c == 0 || a > nn || b > nn || c > nn) {
        st = ctx->diag.fail(Status::not_found, "refine: nodes %u,%u,%u: node ids run 1..%zu", a,
                            b, c, nn);
      } else {
        o.policy.direction = dir == STC_DRIVE_LEFT    ? stc::DriveDirection::left
                             : dir == STC_DRIVE_RIGHT ? stc::DriveDirection::right
                                                      : stc::DriveDirection::straight;
        st = stc::refine(*s, stc::NodeId(a - 1), stc::NodeId(b - 1), stc::NodeId(c - 1), o, r,
                         ctx->diag);
      }
    }
  }
  if (report) {
    const size_t size = report->struct_size;
    memset(report, 0, sizeof *report);
    report->struct_size = size;
    report->hexes_before = r.hexes_before;
    report->hexes_after = r.hexes_after;
    report->quads_before = r.quads_before;
    report->quads_after = r.quads_after;
    report->sheets_before = r.sheets_before;
    report->sheets_after = r.sheets_after;
    report->loops_before = r.loops_before;
    report->loops_after = r.loops_after;
    report->steps = r.steps;
    report->wedges_formed = r.wedges_formed;
    report->first_case = (stc_loop_case)r.first_case;
    report->last_case = (stc_loop_case)r.last_case;
    report->degree2_found = r.degree2_found;
    report->degree2_removed = r.degree2_removed;
    report->min_scaled_jacobian_before = r.min_sj_before;
    report->min_scaled_jacobian_after = r.min_sj_after;
    report->inverted_after = r.inverted_after;
    report->stuck_hex = r.stuck_hex.idx();
    report->stuck_apex = r.stuck_apex.idx();
    report->stuck_step = r.stuck_step;
  }
  if (st == Status::ok) st = stc::stc_to_mesh(*s, ctx->mesh, *m, ctx->diag);
  if (st != Status::ok) {
    destroy(ctx->alloc, s);
    destroy(ctx->alloc, m);
    return finish(ctx, st);
  }
  adopt(ctx, m, s);
  return finish(ctx, Status::ok);
}

stc_status stc_coarsen(stc_context* ctx, uint32_t elem, uint32_t side, stc_edit_report* report) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  return edit_current(ctx, true, elem, side, 0, STC_DRIVE_STRAIGHT, report);
}

stc_status stc_refine(stc_context* ctx, uint32_t n1, uint32_t n2, uint32_t n3,
                      stc_drive_direction direction, stc_edit_report* report) {
  if (!ctx) return STC_ERROR_INVALID_ARGUMENT;
  begin(ctx);
  if (direction != STC_DRIVE_STRAIGHT && direction != STC_DRIVE_LEFT && direction != STC_DRIVE_RIGHT)
    return fail(ctx, Status::invalid_argument, "direction must be straight, left or right");
  return edit_current(ctx, false, n1, n2, n3, direction, report);
}

}  // extern "C"
