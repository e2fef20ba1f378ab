"""A 4-lane float64 vector type for Numba, so the scalar physics runs on 4 trajectories.

``F64x4`` is LLVM's ``<4 x double>``: arithmetic (``+ - * /``, unary ``-``, ``** 2``),
``abs``, :func:`exoarm._llvm.sqrt`, ``math.floor`` and comparisons work on it
element-wise, mixed with float or int scalars (broadcast to every lane). So a pure
arithmetic kernel written for floats (``exoarm.physics.human.human_force``,
``kinematics.compose_dh``, ``paper_dynamics.paper_formulas``, ...) compiles unchanged
for vectors: Numba specializes it on the argument type, and each operation is one SIMD
instruction on 4 lanes, each lane rounding exactly as the scalar code does. Branches on
values cannot be vectorized: use :func:`select` (comparisons give a mask, ``F64x4Mask``).

Memory: :func:`load` and :func:`store` move 4 consecutive float64 of a 1-D array (lane
l of slot s at index ``4 s + l``).
"""

from __future__ import annotations

import math
import operator

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic, models, overload, register_model

WIDTH = 4
_D = ir.DoubleType()
_V = ir.VectorType(_D, WIDTH)
_M = ir.VectorType(ir.IntType(1), WIDTH)


class F64x4(types.Type):
    def __init__(self) -> None:
        super().__init__(name="F64x4")


class F64x4Mask(types.Type):
    def __init__(self) -> None:
        super().__init__(name="F64x4Mask")


f64x4 = F64x4()
f64x4mask = F64x4Mask()


@register_model(F64x4)
class _VecModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _V)


@register_model(F64x4Mask)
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
    return value if isinstance(ty, F64x4) else _splat_value(context, builder, value, ty)


def _is_num(t) -> bool:
    return isinstance(t, (types.Float, types.Integer))


@intrinsic
def splat(typingctx, x):  # noqa: ARG001
    """The vector with every lane equal to the scalar x."""
    if not _is_num(x):
        return None

    def codegen(context, builder, sig, args):
        return _splat_value(context, builder, args[0], sig.args[0])

    return f64x4(x), codegen


@intrinsic
def load(typingctx, arr, index):  # noqa: ARG001
    """arr[index : index + 4] as a vector (arr: 1-D contiguous float64)."""
    if not (isinstance(arr, types.Array) and arr.dtype == types.float64):
        return None

    def codegen(context, builder, sig, args):
        aryty = sig.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        idx = context.cast(builder, args[1], sig.args[1], types.intp)
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [idx])
        vptr = builder.bitcast(ptr, _V.as_pointer())
        return builder.load(vptr, align=8)

    return f64x4(arr, index), codegen


@intrinsic
def store(typingctx, arr, index, v):  # noqa: ARG001
    """arr[index : index + 4] = v."""
    if not (isinstance(arr, types.Array) and isinstance(v, F64x4)):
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
    if not isinstance(v, F64x4):
        return None

    def codegen(context, builder, sig, args):
        idx = context.cast(builder, args[1], sig.args[1], types.int32)
        return builder.extract_element(args[0], idx)

    return types.float64(v, i), codegen


def select(mask, a, b):
    """``a if mask else b``: lane-wise for a mask, plain for a bool (compiled code only)."""
    return a if mask else b


@overload(select)
def _ov_select(mask, a, b):
    if isinstance(mask, F64x4Mask):
        return lambda mask, a, b: _vselect(mask, a, b)
    if isinstance(mask, types.Boolean):
        return lambda mask, a, b: a if mask else b
    return None


@intrinsic
def _vselect(typingctx, mask, a, b):  # noqa: ARG001
    if not isinstance(mask, F64x4Mask) or not (_is_num(a) or isinstance(a, F64x4)) \
            or not (_is_num(b) or isinstance(b, F64x4)):
        return None

    def codegen(context, builder, sig, args):
        va = _as_vec(context, builder, args[1], sig.args[1])
        vb = _as_vec(context, builder, args[2], sig.args[2])
        return builder.select(args[0], va, vb)

    return f64x4(mask, a, b), codegen


@intrinsic
def insert(typingctx, v, i, x):  # noqa: ARG001
    """v with lane i replaced by the scalar x."""
    if not (isinstance(v, F64x4) and _is_num(x)):
        return None

    def codegen(context, builder, sig, args):
        idx = context.cast(builder, args[1], sig.args[1], types.int32)
        val = context.cast(builder, args[2], sig.args[2], types.float64)
        return builder.insert_element(args[0], val, idx)

    return f64x4(v, i, x), codegen


@intrinsic
def any_lane(typingctx, mask):  # noqa: ARG001
    """True if the mask holds in some lane."""
    if not isinstance(mask, F64x4Mask):
        return None

    def codegen(context, builder, sig, args):
        bits = builder.bitcast(args[0], ir.IntType(WIDTH))
        return builder.icmp_unsigned("!=", bits, ir.Constant(ir.IntType(WIDTH), 0))

    return types.boolean(mask), codegen


def _involves_vec(*ts) -> bool:
    return any(isinstance(t, F64x4) for t in ts) and all(
        isinstance(t, F64x4) or _is_num(t) for t in ts)


def _both_masks(a, b) -> bool:
    return isinstance(a, F64x4Mask) and isinstance(b, F64x4Mask)


def _binary(op_name: str):
    @intrinsic
    def impl(typingctx, a, b):  # noqa: ARG001
        if not _involves_vec(a, b):
            return None

        def codegen(context, builder, sig, args):
            va = _as_vec(context, builder, args[0], sig.args[0])
            vb = _as_vec(context, builder, args[1], sig.args[1])
            return getattr(builder, op_name)(va, vb)  # no fast-math flags (exoarm._jit)

        return f64x4(a, b), codegen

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

        return f64x4mask(a, b), codegen

    return impl


def vector_call(name: str):
    """Codegen calling the LLVM intrinsic ``llvm.<name>.v4f64`` on one vector argument
    (also used by :func:`exoarm._llvm.sqrt` for vectors)."""
    def codegen(context, builder, sig, args):
        fnty = ir.FunctionType(_V, [_V])
        fn = cgutils.get_or_insert_function(builder.module, fnty, f"llvm.{name}.v4f64")
        return builder.call(fn, [args[0]])

    return codegen


def _unary_intrinsic(name: str):
    @intrinsic
    def impl(typingctx, a):  # noqa: ARG001
        if not isinstance(a, F64x4):
            return None
        return f64x4(a), vector_call(name)

    return impl


_vadd, _vsub, _vmul, _vdiv = (_binary(n) for n in ("fadd", "fsub", "fmul", "fdiv"))
_vsqrt, _vfloor, _vabs = (_unary_intrinsic(n) for n in ("sqrt", "floor", "fabs"))


@intrinsic
def _vneg(typingctx, a):  # noqa: ARG001
    if not isinstance(a, F64x4):
        return None

    def codegen(context, builder, sig, args):
        return builder.fneg(args[0])

    return f64x4(a), codegen


def _make_vector_overload(impl, accepts):
    def ov(a, b):
        if accepts(a, b):
            return lambda a, b: impl(a, b)
        return None
    return ov


for _op, _impl in ((operator.add, _vadd), (operator.sub, _vsub), (operator.mul, _vmul),
                   (operator.truediv, _vdiv)):
    overload(_op)(_make_vector_overload(_impl, _involves_vec))

for _op, _cmp in ((operator.lt, "<"), (operator.le, "<="), (operator.gt, ">"),
                  (operator.ge, ">="), (operator.eq, "=="), (operator.ne, "!=")):
    overload(_op)(_make_vector_overload(_compare(_cmp), _involves_vec))


@overload(operator.neg)
def _ov_neg(a):
    if isinstance(a, F64x4):
        return lambda a: _vneg(a)
    return None


def _mask_op(op_name: str):
    @intrinsic
    def impl(typingctx, a, b):  # noqa: ARG001
        if not _both_masks(a, b):
            return None

        def codegen(context, builder, sig, args):
            return getattr(builder, op_name)(args[0], args[1])

        return f64x4mask(a, b), codegen

    return impl


for _op, _impl in ((operator.or_, _mask_op("or_")), (operator.and_, _mask_op("and_"))):
    overload(_op)(_make_vector_overload(_impl, _both_masks))


@overload(operator.pow)
def _ov_pow(a, b):
    if isinstance(a, F64x4) and isinstance(b, types.IntegerLiteral) and b.literal_value == 2:
        return lambda a, b: _vmul(a, a)
    return None


@overload(abs)
def _ov_abs(a):
    if isinstance(a, F64x4):
        return lambda a: _vabs(a)
    return None


@overload(math.floor)
def _ov_floor(a):
    if isinstance(a, F64x4):
        return lambda a: _vfloor(a)
    return None


@overload(math.sqrt)
def _ov_sqrt(a):
    if isinstance(a, F64x4):
        return lambda a: _vsqrt(a)
    return None
