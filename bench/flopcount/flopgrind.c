/* flopgrind: a Valgrind tool that counts the floating-point operations a program executes,
 * by operation kind (add/sub, mul, div, sqrt, fused multiply-add, min/max), weighted by the
 * number of lanes each operation computes (addpd is 2, addsd 1). Part of uvms's benchmark
 * suite (bench/README.md, "Flop counts"): the counts of the kernels are measured with it.
 *
 * The program marks regions with two client requests (flopgrind.h):
 *   FLOPGRIND_START()            snapshot the counters;
 *   FLOPGRIND_STOP(label, n)     print the counts since the snapshot, divided by n.
 * Code in the maths library (libm, libmvec) is counted apart, so that
 * sin/cos can be reported separately from the kernels' own arithmetic.
 *
 * Method: every superblock is scanned once when it is translated; the FP operations of each
 * straight-line segment (up to a side exit, and the tail) are summed by kind and added to
 * in-memory counters by inline IR just before the segment's exit, so a segment's operations
 * are counted exactly when it runs to that exit. Comparisons, negations, absolute values and
 * conversions are not arithmetic and are not counted. */

#include "flopgrind.h"

#include "pub_tool_basics.h"
#include "pub_tool_debuginfo.h"
#include "pub_tool_libcbase.h"
#include "pub_tool_libcprint.h"
#include "pub_tool_machine.h"
#include "pub_tool_tooliface.h"
#include "valgrind.h"

enum { K_ADD, K_MUL, K_DIV, K_SQRT, K_FMA, K_MINMAX, K_COUNT };
static const HChar* kind_name[K_COUNT] = {"add", "mul", "div", "sqrt", "fma", "minmax"};

enum { S_PROGRAM, S_LIBM, S_COUNT };
static ULong counts[S_COUNT][K_COUNT];
static ULong snapshot[S_COUNT][K_COUNT];

/* Kind and lane count of an IR operation, or 0 lanes when it is not FP arithmetic. */
static Int classify(IROp op, Int* kind) {
  switch (op) {
    /* scalar, with rounding mode */
    case Iop_AddF64:
    case Iop_SubF64:
    case Iop_AddF32:
    case Iop_SubF32:
    case Iop_AddF64r32:
    case Iop_SubF64r32:
      *kind = K_ADD;
      return 1;
    case Iop_MulF64:
    case Iop_MulF32:
    case Iop_MulF64r32:
      *kind = K_MUL;
      return 1;
    case Iop_DivF64:
    case Iop_DivF32:
    case Iop_DivF64r32:
      *kind = K_DIV;
      return 1;
    case Iop_SqrtF64:
    case Iop_SqrtF32:
      *kind = K_SQRT;
      return 1;
    case Iop_MAddF64:
    case Iop_MSubF64:
    case Iop_MAddF32:
    case Iop_MSubF32:
    case Iop_MAddF64r32:
    case Iop_MSubF64r32:
      *kind = K_FMA;
      return 1;
    /* SSE lowest lane */
    case Iop_Add64F0x2:
    case Iop_Sub64F0x2:
    case Iop_Add32F0x4:
    case Iop_Sub32F0x4:
      *kind = K_ADD;
      return 1;
    case Iop_Mul64F0x2:
    case Iop_Mul32F0x4:
      *kind = K_MUL;
      return 1;
    case Iop_Div64F0x2:
    case Iop_Div32F0x4:
      *kind = K_DIV;
      return 1;
    case Iop_Sqrt64F0x2:
    case Iop_Sqrt32F0x4:
      *kind = K_SQRT;
      return 1;
    case Iop_Max64F0x2:
    case Iop_Min64F0x2:
    case Iop_Max32F0x4:
    case Iop_Min32F0x4:
      *kind = K_MINMAX;
      return 1;
    /* packed 128 bits */
    case Iop_Add64Fx2:
    case Iop_Sub64Fx2:
      *kind = K_ADD;
      return 2;
    case Iop_Mul64Fx2:
      *kind = K_MUL;
      return 2;
    case Iop_Div64Fx2:
      *kind = K_DIV;
      return 2;
    case Iop_Sqrt64Fx2:
      *kind = K_SQRT;
      return 2;
    case Iop_Max64Fx2:
    case Iop_Min64Fx2:
      *kind = K_MINMAX;
      return 2;
    case Iop_Add32Fx4:
    case Iop_Sub32Fx4:
      *kind = K_ADD;
      return 4;
    case Iop_Mul32Fx4:
      *kind = K_MUL;
      return 4;
    case Iop_Div32Fx4:
      *kind = K_DIV;
      return 4;
    /* packed 256 bits */
    case Iop_Add64Fx4:
    case Iop_Sub64Fx4:
      *kind = K_ADD;
      return 4;
    case Iop_Mul64Fx4:
      *kind = K_MUL;
      return 4;
    case Iop_Div64Fx4:
      *kind = K_DIV;
      return 4;
    case Iop_Sqrt64Fx4:
      *kind = K_SQRT;
      return 4;
    case Iop_Max64Fx4:
    case Iop_Min64Fx4:
      *kind = K_MINMAX;
      return 4;
    default:
      return 0;
  }
}

static IROp expr_op(const IRExpr* e) {
  switch (e->tag) {
    case Iex_Unop:
      return e->Iex.Unop.op;
    case Iex_Binop:
      return e->Iex.Binop.op;
    case Iex_Triop:
      return e->Iex.Triop.details->op;
    case Iex_Qop:
      return e->Iex.Qop.details->op;
    default:
      return Iop_INVALID;
  }
}

/* Inline IR: counts[set][k] += pending[k] for every non-zero pending[k]; then pending = 0. */
static void flush(IRSB* sb, Int set, ULong pending[K_COUNT]) {
  for (Int k = 0; k < K_COUNT; ++k) {
    if (pending[k] == 0) continue;
    IRExpr* addr = mkIRExpr_HWord((HWord)&counts[set][k]);
    IRTemp old = newIRTemp(sb->tyenv, Ity_I64);
    IRTemp sum = newIRTemp(sb->tyenv, Ity_I64);
    addStmtToIRSB(sb, IRStmt_WrTmp(old, IRExpr_Load(Iend_LE, Ity_I64, addr)));
    addStmtToIRSB(sb, IRStmt_WrTmp(sum, IRExpr_Binop(Iop_Add64, IRExpr_RdTmp(old),
                                                     IRExpr_Const(IRConst_U64(pending[k])))));
    addStmtToIRSB(sb,
                  IRStmt_Store(Iend_LE, mkIRExpr_HWord((HWord)&counts[set][k]), IRExpr_RdTmp(sum)));
    pending[k] = 0;
  }
}

/* The maths library: glibc's libm.so.6 (or libm-2.xx.so) and libmvec, by file name (not
 * libmujoco.so, say). */
static Int set_of(Addr a) {
  const HChar* obj = NULL;
  if (!VG_(get_objname)(VG_(current_DiEpoch)(), a, &obj) || obj == NULL) return S_PROGRAM;
  const HChar* slash = VG_(strrchr)(obj, '/');
  const HChar* base = slash != NULL ? slash + 1 : obj;
  if (VG_(strncmp)(base, "libm.so", 7) == 0 || VG_(strncmp)(base, "libm-", 5) == 0 ||
      VG_(strncmp)(base, "libmvec", 7) == 0)
    return S_LIBM;
  return S_PROGRAM;
}

static IRSB* fg_instrument(VgCallbackClosure* closure, IRSB* in, const VexGuestLayout* layout,
                           const VexGuestExtents* vge, const VexArchInfo* archinfo_host,
                           IRType gWordTy, IRType hWordTy) {
  (void)closure;
  (void)layout;
  (void)archinfo_host;
  (void)gWordTy;
  (void)hWordTy;
  const Int set = set_of((Addr)vge->base[0]);
  IRSB* out = deepCopyIRSBExceptStmts(in);
  ULong pending[K_COUNT] = {0};
  for (Int i = 0; i < in->stmts_used; ++i) {
    IRStmt* st = in->stmts[i];
    if (st == NULL) continue;
    if (st->tag == Ist_WrTmp) {
      Int kind = 0;
      const Int lanes = classify(expr_op(st->Ist.WrTmp.data), &kind);
      if (lanes > 0) pending[kind] += (ULong)lanes;
    } else if (st->tag == Ist_Exit) {
      flush(out, set, pending);
    }
    addStmtToIRSB(out, st);
  }
  flush(out, set, pending);
  return out;
}

static ULong flops_of(const ULong c[K_COUNT]) {
  return c[K_ADD] + c[K_MUL] + c[K_DIV] + c[K_SQRT] + 2 * c[K_FMA];
}

static void print_counts(const HChar* label, ULong n, Int set, const ULong c[K_COUNT]) {
  VG_(umsg)
  ("flopgrind: region=%s set=%s iterations=%llu flops=%llu", label,
   set == S_LIBM ? "libm" : "program", n, flops_of(c));
  for (Int k = 0; k < K_COUNT; ++k) VG_(umsg)(" %s=%llu", kind_name[k], c[k]);
  VG_(umsg)("\n");
}

static Bool fg_client_request(ThreadId tid, UWord* args, UWord* ret) {
  (void)tid;
  if (!VG_IS_TOOL_USERREQ('F', 'G', args[0])) return False;
  if (args[0] == FLOPGRIND_USERREQ_START) {
    for (Int s = 0; s < S_COUNT; ++s)
      for (Int k = 0; k < K_COUNT; ++k) snapshot[s][k] = counts[s][k];
    *ret = 0;
    return True;
  }
  if (args[0] == FLOPGRIND_USERREQ_STOP) {
    const HChar* label = (const HChar*)args[1];
    const ULong n = args[2] == 0 ? 1 : (ULong)args[2];
    for (Int s = 0; s < S_COUNT; ++s) {
      ULong d[K_COUNT];
      for (Int k = 0; k < K_COUNT; ++k) d[k] = counts[s][k] - snapshot[s][k];
      print_counts(label, n, s, d);
    }
    *ret = 0;
    return True;
  }
  return False;
}

static void fg_post_clo_init(void) {}

static void fg_fini(Int exitcode) {
  (void)exitcode;
  for (Int s = 0; s < S_COUNT; ++s) print_counts("whole-program", 1, s, counts[s]);
}

static void fg_pre_clo_init(void) {
  VG_(details_name)("flopgrind");
  VG_(details_version)("1.0");
  VG_(details_description)("floating-point operation counter (uvms bench)");
  VG_(details_copyright_author)("uvms developers");
  VG_(details_bug_reports_to)("the uvms issue tracker");
  VG_(basic_tool_funcs)(fg_post_clo_init, fg_instrument, fg_fini);
  VG_(needs_client_requests)(fg_client_request);
}

VG_DETERMINE_INTERFACE_VERSION(fg_pre_clo_init)
