"""A float64 vector type for Numba, so the scalar physics runs on several trajectories.

``F64Vec`` is LLVM's ``<W x double>`` for W = :data:`WIDTH` lanes (8 with AVX-512,
else 4: :data:`exoarm._jit.LANE_WIDTH`): arithmetic (``+ - * /``, unary ``-``, ``** 2``),
``abs``, :func:`exoarm._llvm.sqrt`, ``math.floor`` and comparisons work on it
element-wise, mixed with float or int scalars (broadcast to every lane). So a pure
arithmetic kernel written for floats (``exoarm.physics.saturation.saturation``,
``kinematics.compose_dh``, the components' equations, ...) compiles unchanged
for vectors: Numba specializes it on the argument type, and each operation is one SIMD
instruction on all lanes, each lane rounding exactly as the scalar code does. Branches on
values cannot be vectorized: use :func:`select` (comparisons give a mask, ``F64VecMask``).

Memory: a 2-D "slot array" of shape (slots, W) holds slot s of lane l at ``[s, l]``;
:func:`ld` and :func:`st` read and write a slot as a vector (and, for a 1-D array, as a
float: the one-run form of the same code). :func:`load` and :func:`store` move W
consecutive float64 of a 1-D array.
"""

from __future__ import annotations

import math
import operator

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import (
    NativeValue,
    intrinsic,
    models,
    overload,
    register_model,
    typeof_impl,
    unbox,
)

from exoarm._jit import INLINE, LANE_WIDTH

WIDTH = LANE_WIDTH
"""Lanes of a vector: 8 on a CPU with AVX-512, else 4 (:func:`exoarm._jit._lane_width`)."""
_D = ir.DoubleType()
_V = ir.VectorType(_D, WIDTH)
_M = ir.VectorType(ir.IntType(1), WIDTH)


class F64Vec(types.Type):
    def __init__(self) -> None:
        super().__init__(name=f"F64x{WIDTH}")


class F64VecMask(types.Type):
    def __init__(self) -> None:
        super().__init__(name=f"F64x{WIDTH}Mask")


f64vec = F64Vec()
f64vecmask = F64VecMask()


@register_model(F64Vec)
class _VecModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _V)


@register_model(F64VecMask)
class _MaskModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _M)


def _splat_value(context, builder, value, ty):
    x = context.cast(builder, value, ty, types.float64)
    v = ir.Constant(_V, ir.Undefined)
    for i in range(WIDTH):
        v = builder.insert_element(v, x, ir.Constant(ir.IntType(32), i))
    return v


def _as_vec(context, builder, value, ty):
    return value if isinstance(ty, F64Vec) else _splat_value(context, builder, value, ty)


def _is_num(t) -> bool:
    return isinstance(t, (types.Float, types.Integer))


@intrinsic
def splat(typingctx, x):  # noqa: ARG001
    """The vector with every lane equal to the scalar x."""
    if not _is_num(x):
        return None

    def codegen(context, builder, sig, args):
        return _splat_value(context, builder, args[0], sig.args[0])

    return f64vec(x), codegen


@intrinsic
def load(typingctx, arr, index):  # noqa: ARG001
    """arr[index : index + WIDTH] as a vector (arr: 1-D contiguous float64)."""
    if not (isinstance(arr, types.Array) and arr.dtype == types.float64):
        return None

    def codegen(context, builder, sig, args):
        aryty = sig.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        idx = context.cast(builder, args[1], sig.args[1], types.intp)
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [idx])
        vptr = builder.bitcast(ptr, _V.as_pointer())
        return builder.load(vptr, align=8)

    return f64vec(arr, index), codegen


@intrinsic
def store(typingctx, arr, index, v):  # noqa: ARG001
    """arr[index : index + WIDTH] = v."""
    if not (isinstance(arr, types.Array) and isinstance(v, F64Vec)):
        return None

    def codegen(context, builder, sig, args):
        aryty = sig.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        idx = context.cast(builder, args[1], sig.args[1], types.intp)
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [idx])
        vptr = builder.bitcast(ptr, _V.as_pointer())
        builder.store(args[2], vptr, align=8)
        return context.get_dummy_value()

    return types.none(arr, index, v), codegen


@intrinsic
def lane(typingctx, v, i):  # noqa: ARG001
    """Lane i of v as a float."""
    if not isinstance(v, F64Vec):
        return None

    def codegen(context, builder, sig, args):
        idx = context.cast(builder, args[1], sig.args[1], types.int32)
        return builder.extract_element(args[0], idx)

    return types.float64(v, i), codegen


def select(mask, a, b):
    """``a if mask else b``: lane-wise for a mask, plain for a bool (compiled code only)."""
    return a if mask else b


@overload(select, jit_options=INLINE)
def _ov_select(mask, a, b):
    if isinstance(mask, F64VecMask):
        return lambda mask, a, b: _vselect(mask, a, b)
    if isinstance(mask, types.Boolean):
        if isinstance(a, F64Vec) or isinstance(b, F64Vec):
            return lambda mask, a, b: as_vector(a) if mask else as_vector(b)
        return lambda mask, a, b: a if mask else b
    return None


@intrinsic
def _vselect(typingctx, mask, a, b):  # noqa: ARG001
    if not isinstance(mask, F64VecMask) or not (_is_num(a) or isinstance(a, F64Vec)) \
            or not (_is_num(b) or isinstance(b, F64Vec)):
        return None

    def codegen(context, builder, sig, args):
        va = _as_vec(context, builder, args[1], sig.args[1])
        vb = _as_vec(context, builder, args[2], sig.args[2])
        return builder.select(args[0], va, vb)

    return f64vec(mask, a, b), codegen


@intrinsic
def insert(typingctx, v, i, x):  # noqa: ARG001
    """v with lane i replaced by the scalar x."""
    if not (isinstance(v, F64Vec) and _is_num(x)):
        return None

    def codegen(context, builder, sig, args):
        idx = context.cast(builder, args[1], sig.args[1], types.int32)
        val = context.cast(builder, args[2], sig.args[2], types.float64)
        return builder.insert_element(args[0], val, idx)

    return f64vec(v, i, x), codegen


@intrinsic
def any_lane(typingctx, mask):  # noqa: ARG001
    """True if the mask holds in some lane."""
    if not isinstance(mask, F64VecMask):
        return None

    def codegen(context, builder, sig, args):
        bits = builder.bitcast(args[0], ir.IntType(WIDTH))
        return builder.icmp_unsigned("!=", bits, ir.Constant(ir.IntType(WIDTH), 0))

    return types.boolean(mask), codegen


def _involves_vec(*ts) -> bool:
    return any(isinstance(t, F64Vec) for t in ts) and all(
        isinstance(t, F64Vec) or _is_num(t) for t in ts)


def _both_masks(a, b) -> bool:
    return isinstance(a, F64VecMask) and isinstance(b, F64VecMask)


def _binary(op_name: str):
    @intrinsic
    def impl(typingctx, a, b):  # noqa: ARG001
        if not _involves_vec(a, b):
            return None

        def codegen(context, builder, sig, args):
            va = _as_vec(context, builder, args[0], sig.args[0])
            vb = _as_vec(context, builder, args[1], sig.args[1])
            return getattr(builder, op_name)(va, vb)  # no fast-math flags (exoarm._jit)

        return f64vec(a, b), codegen

    return impl


def _compare(op: str):
    @intrinsic
    def impl(typingctx, a, b):  # noqa: ARG001
        if not _involves_vec(a, b):
            return None

        def codegen(context, builder, sig, args):
            va = _as_vec(context, builder, args[0], sig.args[0])
            vb = _as_vec(context, builder, args[1], sig.args[1])
            if op == "!=":  # as Python's float !=: true when either is nan
                return builder.fcmp_unordered(op, va, vb)
            return builder.fcmp_ordered(op, va, vb)

        return f64vecmask(a, b), codegen

    return impl


def vector_call(name: str):
    """Codegen calling the LLVM intrinsic ``llvm.<name>.v<WIDTH>f64`` on one vector argument
    (also used by :func:`exoarm._llvm.sqrt` for vectors)."""
    def codegen(context, builder, sig, args):
        fnty = ir.FunctionType(_V, [_V])
        fn = cgutils.get_or_insert_function(builder.module, fnty, f"llvm.{name}.v{WIDTH}f64")
        return builder.call(fn, [args[0]])

    return codegen


def _unary_intrinsic(name: str):
    @intrinsic
    def impl(typingctx, a):  # noqa: ARG001
        if not isinstance(a, F64Vec):
            return None
        return f64vec(a), vector_call(name)

    return impl


_vadd, _vsub, _vmul, _vdiv = (_binary(n) for n in ("fadd", "fsub", "fmul", "fdiv"))
_vsqrt, _vfloor, _vabs = (_unary_intrinsic(n) for n in ("sqrt", "floor", "fabs"))


@intrinsic
def _vneg(typingctx, a):  # noqa: ARG001
    if not isinstance(a, F64Vec):
        return None

    def codegen(context, builder, sig, args):
        return builder.fneg(args[0])

    return f64vec(a), codegen


def _make_vector_overload(impl, accepts):
    def ov(a, b):
        if accepts(a, b):
            return lambda a, b: impl(a, b)
        return None
    return ov


for _op, _impl in ((operator.add, _vadd), (operator.sub, _vsub), (operator.mul, _vmul),
                   (operator.truediv, _vdiv)):
    overload(_op, jit_options=INLINE)(_make_vector_overload(_impl, _involves_vec))

for _op, _cmp in ((operator.lt, "<"), (operator.le, "<="), (operator.gt, ">"),
                  (operator.ge, ">="), (operator.eq, "=="), (operator.ne, "!=")):
    overload(_op, jit_options=INLINE)(_make_vector_overload(_compare(_cmp), _involves_vec))


@overload(operator.neg, jit_options=INLINE)
def _ov_neg(a):
    if isinstance(a, F64Vec):
        return lambda a: _vneg(a)
    return None


def _mask_op(op_name: str):
    @intrinsic
    def impl(typingctx, a, b):  # noqa: ARG001
        if not _both_masks(a, b):
            return None

        def codegen(context, builder, sig, args):
            return getattr(builder, op_name)(args[0], args[1])

        return f64vecmask(a, b), codegen

    return impl


for _op, _impl in ((operator.or_, _mask_op("or_")), (operator.and_, _mask_op("and_"))):
    overload(_op, jit_options=INLINE)(_make_vector_overload(_impl, _both_masks))


@overload(operator.pow, jit_options=INLINE)
def _ov_pow(a, b):
    if isinstance(a, F64Vec) and isinstance(b, types.IntegerLiteral) and b.literal_value == 2:
        return lambda a, b: _vmul(a, a)
    return None


@overload(abs, jit_options=INLINE)
def _ov_abs(a):
    if isinstance(a, F64Vec):
        return lambda a: _vabs(a)
    return None


@overload(math.floor, jit_options=INLINE)
def _ov_floor(a):
    if isinstance(a, F64Vec):
        return lambda a: _vfloor(a)
    return None


@overload(math.sqrt, jit_options=INLINE)
def _ov_sqrt(a):
    if isinstance(a, F64Vec):
        return lambda a: _vsqrt(a)
    return None


# ---------------------------------------------------------------------------------------
# Generic access: one definition of an algorithm for one run and for WIDTH runs in lanes.
#
# A "slot array" is 1-D, shape (slots,), for one run, or 2-D, shape (slots, WIDTH),
# C-contiguous, for WIDTH runs side by side (lane l of slot s at [s, l]). ``ld`` reads a
# slot as a float or as a vector, ``st`` writes one; code written with them compiles for
# both, and the mode follows from the arrays' dimensions. ``ldi`` reads a structural
# integer (a count, an index), which every lane shares: it is lane 0's. A 2-D
# C-contiguous float64 array given to ``ld``, ``st``, ``lget`` or ``lset`` must be
# (slots, WIDTH), as :func:`slots` makes them: its row stride is taken to be WIDTH, a
# constant, rather than read from its shape (which cost a multiplication per access
# and the registers to hold the shapes; lane batches ran about 9 % faster without).


def _row_pointer(context, builder, aryty, ary, idx):
    """Address of slot idx's first lane. A C-contiguous slot array is (n, WIDTH) by
    construction (:func:`slots`), so its row stride is the constant WIDTH: the address
    folds into the load's addressing instead of a multiplication by the runtime shape."""
    if aryty.layout == "C":
        off = builder.mul(idx, context.get_constant(types.intp, WIDTH))
        return builder.gep(ary.data, [off], inbounds=True)
    zero = context.get_constant(types.intp, 0)
    return cgutils.get_item_pointer(context, builder, aryty, ary, [idx, zero])


@intrinsic
def _row_load(typingctx, arr, index):  # noqa: ARG001
    if not (isinstance(arr, types.Array) and arr.ndim == 2 and arr.dtype == types.float64):
        return None

    def codegen(context, builder, sig, args):
        aryty = sig.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        idx = context.cast(builder, args[1], sig.args[1], types.intp)
        ptr = _row_pointer(context, builder, aryty, ary, idx)
        return builder.load(builder.bitcast(ptr, _V.as_pointer()), align=8)

    return f64vec(arr, index), codegen


@intrinsic
def _row_store(typingctx, arr, index, v):  # noqa: ARG001
    if not (isinstance(arr, types.Array) and arr.ndim == 2 and isinstance(v, F64Vec)):
        return None

    def codegen(context, builder, sig, args):
        aryty = sig.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        idx = context.cast(builder, args[1], sig.args[1], types.intp)
        ptr = _row_pointer(context, builder, aryty, ary, idx)
        builder.store(args[2], builder.bitcast(ptr, _V.as_pointer()), align=8)
        return context.get_dummy_value()

    return types.none(arr, index, v), codegen


def _c_slots(a) -> bool:
    """A 2-D C-contiguous float64 array: a lane slot array, addressed at stride WIDTH."""
    return (isinstance(a, types.Array) and a.ndim == 2 and a.layout == "C"
            and a.dtype == types.float64)


def _lane_pointer(context, builder, sig, args):
    """Address of lane ``args[2]`` of slot ``args[1]`` of the slot array ``args[0]``."""
    ary = context.make_array(sig.args[0])(context, builder, args[0])
    idx = context.cast(builder, args[1], sig.args[1], types.intp)
    ln = context.cast(builder, args[2], sig.args[2], types.intp)
    return builder.gep(_row_pointer(context, builder, sig.args[0], ary, idx), [ln],
                       inbounds=True)


@intrinsic
def _lane_load(typingctx, arr, index, ln):  # noqa: ARG001
    if not _c_slots(arr):
        return None

    def codegen(context, builder, sig, args):
        return builder.load(_lane_pointer(context, builder, sig, args))

    return types.float64(arr, index, ln), codegen


@intrinsic
def _lane_store(typingctx, arr, index, ln, v):  # noqa: ARG001
    if not _c_slots(arr):
        return None

    def codegen(context, builder, sig, args):
        v = context.cast(builder, args[3], sig.args[3], types.float64)
        builder.store(v, _lane_pointer(context, builder, sig, args))
        return context.get_dummy_value()

    return types.none(arr, index, ln, v), codegen


def _is_slots(a, ndim: int) -> bool:
    return isinstance(a, types.Array) and a.ndim == ndim


def ld(A, s):
    """Slot s of a slot array: ``A[s]`` (1-D) or the vector of its lanes (2-D)."""
    return A[s]


@overload(ld, jit_options=INLINE)
def _ov_ld(A, s):
    if _is_slots(A, 1):
        return lambda A, s: A[s]
    if _is_slots(A, 2):
        return lambda A, s: _row_load(A, s)
    return None


def ldi(A, s):
    """Slot s of a slot array as an int, from lane 0 (structure every lane shares)."""
    return int(A[s])


@overload(ldi, jit_options=INLINE)
def _ov_ldi(A, s):
    if _is_slots(A, 1):
        return lambda A, s: int(A[s])
    if _is_slots(A, 2):
        return lambda A, s: int(A[s, 0])
    return None


def st(A, s, v):
    """Write v (a float, or a vector for 2-D) into slot s; a float fills every lane."""
    A[s] = v


@overload(st, jit_options=INLINE)
def _ov_st(A, s, v):
    if _is_slots(A, 1) and _is_num(v):
        def impl(A, s, v):
            A[s] = v
        return impl
    if _is_slots(A, 2) and isinstance(v, F64Vec):
        return lambda A, s, v: _row_store(A, s, v)
    if _is_slots(A, 2) and _is_num(v):
        return lambda A, s, v: _row_store(A, s, splat(v))
    return None


def lget(A, s, l):
    """Lane l of slot s, a float (1-D arrays have one lane)."""
    return A[s]


@overload(lget, jit_options=INLINE)
def _ov_lget(A, s, l):
    if _is_slots(A, 1):
        return lambda A, s, l: A[s]
    if _c_slots(A):
        return lambda A, s, l: _lane_load(A, s, l)
    if _is_slots(A, 2):
        return lambda A, s, l: A[s, l]
    return None


def lset(A, s, l, v):
    """Set lane l of slot s to the float v."""
    A[s] = v


@overload(lset, jit_options=INLINE)
def _ov_lset(A, s, l, v):
    if _is_slots(A, 1):
        def impl1(A, s, l, v):
            A[s] = v
        return impl1
    if _c_slots(A):
        def impl_c(A, s, l, v):
            _lane_store(A, s, l, v)
        return impl_c
    if _is_slots(A, 2):
        def impl2(A, s, l, v):
            A[s, l] = v
        return impl2
    return None


def lanes(z):
    """How many runs a value of z's type holds side by side: 1 for a float, WIDTH for a
    vector (a compile-time constant)."""
    return 1


@overload(lanes, jit_options=INLINE)
def _ov_lanes(z):
    if isinstance(z, F64Vec):
        return lambda z: WIDTH
    if _is_num(z) or isinstance(z, types.Boolean):
        return lambda z: 1
    return None


def slots(z, n):
    """A zeroed slot array of n slots for runs of z's type: shape (n,) or (n, WIDTH)."""
    import numpy as np

    return np.zeros(n)


@overload(slots, jit_options={"forceinline": True})
def _ov_slots(z, n):
    import numpy as np

    if isinstance(z, F64Vec):
        return lambda z, n: np.zeros((n, WIDTH))
    if _is_num(z):
        return lambda z, n: np.zeros(n)
    return None


@overload(lane, jit_options=INLINE)
def _ov_lane_float(v, i):
    if _is_num(v):
        return lambda v, i: v
    return None


@overload(insert, jit_options=INLINE)
def _ov_insert_float(v, i, x):
    if _is_num(v):
        return lambda v, i, x: x
    return None


@overload(any_lane, jit_options=INLINE)
def _ov_any_lane_bool(mask):
    if isinstance(mask, types.Boolean):
        return lambda mask: mask
    return None


@intrinsic
def _splat_mask(typingctx, b):  # noqa: ARG001
    if not isinstance(b, types.Boolean):
        return None

    def codegen(context, builder, sig, args):
        bit = context.cast(builder, args[0], sig.args[0], types.boolean)
        v = ir.Constant(_M, ir.Undefined)
        for i in range(WIDTH):
            v = builder.insert_element(v, bit, ir.Constant(ir.IntType(32), i))
        return v

    return f64vecmask(b), codegen


@intrinsic
def _mask_not(typingctx, m):  # noqa: ARG001
    if not isinstance(m, F64VecMask):
        return None

    def codegen(context, builder, sig, args):
        return builder.not_(args[0])

    return f64vecmask(m), codegen


def mask_not(m):
    """Logical not of a bool or of each lane of a mask."""
    return not m


@overload(mask_not, jit_options=INLINE)
def _ov_mask_not(m):
    if isinstance(m, F64VecMask):
        return lambda m: _mask_not(m)
    if isinstance(m, types.Boolean):
        return lambda m: not m
    return None


def _mixed_mask(a, b) -> bool:
    return ((isinstance(a, F64VecMask) and isinstance(b, types.Boolean))
            or (isinstance(a, types.Boolean) and isinstance(b, F64VecMask)))


@overload(operator.or_, jit_options=INLINE)
def _ov_or_mixed(a, b):
    if not _mixed_mask(a, b):
        return None
    if isinstance(a, types.Boolean):
        return lambda a, b: _splat_mask(a) | b
    return lambda a, b: a | _splat_mask(b)


@overload(operator.and_, jit_options=INLINE)
def _ov_and_mixed(a, b):
    if not _mixed_mask(a, b):
        return None
    if isinstance(a, types.Boolean):
        return lambda a, b: _splat_mask(a) & b
    return lambda a, b: a & _splat_mask(b)


def as_vector(x):
    """x as a vector: itself if it is one, else every lane equal to the number x."""
    return x


@overload(as_vector, jit_options=INLINE)
def _ov_as_vector(x):
    if isinstance(x, F64Vec):
        return lambda x: x
    if _is_num(x):
        return lambda x: splat(x)
    return None


def zero_like(A):
    """0.0 of the mode of slot array A: a float for 1-D, a vector for 2-D."""
    return 0.0


@overload(zero_like, jit_options=INLINE)
def _ov_zero_like(A):
    if _is_slots(A, 1):
        return lambda A: 0.0
    if _is_slots(A, 2):
        return lambda A: splat(0.0)
    return None


class _VectorMarker:
    """The Python object typed as a vector (:data:`VECTOR`)."""

    def __repr__(self) -> str:
        return "exoarm._simd.VECTOR"


VECTOR = _VectorMarker()
"""Pass to a generic kernel where a value's type selects the mode: it arrives as a
vector of zeros, so the kernel compiles for WIDTH lanes (0.0 selects one run)."""


@typeof_impl.register(_VectorMarker)
def _typeof_marker(val, c):
    return f64vec


@unbox(F64Vec)
def _unbox_marker(typ, obj, c):
    return NativeValue(ir.Constant(_V, [0.0] * WIDTH))
