"""Two one-instruction kernels that Numba does not offer: a square root without errno
handling, and an atomic counter.

``math.sqrt`` compiles to a call of the C library's ``sqrt``, which LLVM guards with a
branch (``x >= 0 ? sqrtsd : call sqrt``) so that errno is set for negative x; the
branch keeps a loop around it from becoming SIMD code, and has no vector form.
:func:`sqrt` is the ``llvm.sqrt`` intrinsic itself, for a float64 or a vector of lanes:
the same correctly rounded result for every x (nan for x < 0), one instruction.
"""

from __future__ import annotations

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic


@intrinsic
def sqrt(typingctx, x):  # noqa: ARG001 (Numba's intrinsic signature)
    """Square root of a float64 or of each lane of an :class:`exoarm._simd.F64Vec`
    (IEEE, correctly rounded; nan below 0)."""
    from exoarm._simd import F64Vec, f64vec, vector_call

    if isinstance(x, F64Vec):
        return f64vec(x), vector_call("sqrt")
    if not isinstance(x, types.Float):
        return None
    sig = types.float64(types.float64)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.DoubleType(), [ir.DoubleType()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.sqrt.f64")
        val = context.cast(builder, args[0], signature.args[0], types.float64)
        return builder.call(fn, [val])

    return sig, codegen


@intrinsic
def take_next(typingctx, counter):  # noqa: ARG001 (Numba's intrinsic signature)
    """Atomically add 1 to counter[0] (an int64 array) and return its previous value."""
    sig = types.int64(counter)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary,
                                       [context.get_constant(types.intp, 0)])
        one = context.get_constant(types.int64, 1)
        return builder.atomic_rmw("add", ptr, one, "monotonic")

    return sig, codegen
