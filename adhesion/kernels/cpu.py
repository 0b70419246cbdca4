"""CPU settings the kernels compile and run with: LLVM's vectorizer options, the options of the
kernels that only other kernels call, and the MXCSR.

The package's ``__init__`` imports this module first, at import, and numba compiles a kernel only
at its first call, so the options hold for every kernel; a cached kernel keeps the code it was
compiled with.
"""

from __future__ import annotations

import platform

import llvmlite.binding as _llvm
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from contactlab import numba_cache

# the lattice's kernels are closures, one variant per lattice: saved to numba's cache under a lock,
# or processes compiling two variants at once can leave one's code under the other's name
numba_cache.install()

# numba gives no noalias on array arguments, so LLVM vectorizes a row loop only behind runtime
# overlap checks between every written and every read pointer: the fused block row (13 arrays,
# 19 stencil offsets) needs hundreds, far above LLVM's defaults (8, and 128 under a pragma), and
# stayed scalar. The checks run once per row call; set before any kernel compiles (a cached kernel
# keeps the code it was compiled with).
_llvm.set_option("", "-runtime-memory-check-threshold=4096")
_llvm.set_option("", "-vectorize-memory-check-threshold=4096")

#: the options of a kernel that only other kernels call: no entry from Python (numba's wrapper that
#: unboxes the arguments, a tuple of twelve arrays for the row kernels, compiled for every kernel)
INNER = {"cache": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}

_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")
_FTZ_DAZ = 0x8040  # MXCSR flush-to-zero (bit 15) and denormals-are-zero (bit 6)


def _ldmxcsr(builder, slot):
    fnty = ir.FunctionType(ir.VoidType(), [slot.type])
    builder.call(cgutils.get_or_insert_function(builder.module, fnty, "llvm.x86.sse.ldmxcsr"), [slot])


@intrinsic
def _flush_subnormals(typingctx):
    """Set FTZ and DAZ in this thread's MXCSR; returns the previous MXCSR (0 off x86, a no-op).

    A wave spreading into a lattice at rest leaves tails of subnormal displacements (< 2.2e-308)
    whose arithmetic costs ~100 cycles each (microcode assists), and a large layer ran several times
    slower for its first slide steps. Flushing them to zero changes values by < 1e-307.
    """

    def codegen(context, builder, signature, args):
        i32 = ir.IntType(32)
        if not _X86:
            return ir.Constant(i32, 0)
        slot = cgutils.alloca_once(builder, i32)
        fnty = ir.FunctionType(ir.VoidType(), [slot.type])
        builder.call(cgutils.get_or_insert_function(builder.module, fnty, "llvm.x86.sse.stmxcsr"), [slot])
        old = builder.load(slot)
        builder.store(builder.or_(old, ir.Constant(i32, _FTZ_DAZ)), slot)
        _ldmxcsr(builder, slot)
        return old

    return types.uint32(), codegen


@intrinsic
def _restore_mxcsr(typingctx, old):
    """Restore the MXCSR returned by _flush_subnormals (a no-op off x86)."""

    def codegen(context, builder, signature, args):
        if _X86:
            slot = cgutils.alloca_once(builder, ir.IntType(32))
            builder.store(args[0], slot)
            _ldmxcsr(builder, slot)
        return context.get_dummy_value()

    return types.none(old), codegen
