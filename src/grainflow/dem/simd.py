"""The force kernel's indirect passes eight pairs at a time, written as LLVM vector IR.

Numba compiles the passes of ``kernels.pair_forces`` that read and write
through the pair list to scalar code (their loads are indirect, the sort's
stores compress), so this module spells their vector code out through
``numba.extending.intrinsic``, with LLVM's target-independent operations only:
:func:`pack_block` packs what the passes read of eight grains into one 64-byte
row each (a transpose); :func:`sort_block` picks the touching pairs out of eight
listed ones, with eight 32-byte row loads of the packed block and a transpose
per side (gathers of one value per lane are no faster than scalar loads on this
machine) and ``vector.compress`` into registers, stored whole;
:func:`gather_block` reads the packed rows of eight touching pairs the same way;
:func:`history_block` stores the history of eight listed pairs, expanded from
the contact law's columns.  The arithmetic is the scalar loops' floating-point
operations in their order: the results are bitwise the same.

:data:`VECTOR_PASSES` says whether ``kernels`` uses them: on a processor with
AVX-512 (elsewhere LLVM would lower the compress through the stack) and with
the JIT on (an intrinsic has no Python body).  The measurements are in
docs/benchmark.md (fourteenth round).
"""

import numba
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

#: pairs per block
LANES = 8
#: columns of the packed block (float64 (N, PACK_WIDTH), one 64-byte row per
#: grain): what the sort reads (x, y, R, one unused) and what the gather reads
#: (v_x, v_y, R omega, 1/m), each a 32-byte half
PK_X, PK_Y, PK_R = 0, 1, 2
PK_VX, PK_VY, PK_RW, PK_INVM = 4, 5, 6, 7
PACK_WIDTH = 8
HALF = 4

_F64 = ir.DoubleType()
_I64 = ir.IntType(64)
_I32 = ir.IntType(32)
_I8 = ir.IntType(8)
_VF = ir.VectorType(_F64, LANES)
_VI32 = ir.VectorType(_I32, LANES)
_VI64 = ir.VectorType(_I64, LANES)
_VB = ir.VectorType(ir.IntType(1), LANES)
_ROW = ir.VectorType(_F64, HALF)


def _host_has_avx512():
    """True when LLVM reports AVX-512 F on this processor."""
    try:
        from llvmlite import binding
        return "+avx512f" in binding.get_host_cpu_features().flatten().split(",")
    except (RuntimeError, OSError):
        return False


#: the force kernel's pack, sort, gather and history run in vector blocks
VECTOR_PASSES = _host_has_avx512() and not numba.config.DISABLE_JIT


def _data(context, builder, ty, value):
    """The data pointer of array value (Numba type ty)."""
    return cgutils.create_struct_proxy(ty)(context, builder, value=value).data


def _splat(builder, scalar, vtype):
    """scalar in every lane of a vector of type vtype."""
    v = builder.insert_element(ir.Constant(vtype, None), scalar, ir.Constant(_I32, 0))
    return builder.shuffle_vector(v, ir.Constant(vtype, None), ir.Constant(_VI32, [0] * LANES))


def _shuffle(builder, a, b, lanes):
    """The lanes (indices into a then b) of two vectors."""
    return builder.shuffle_vector(a, b, ir.Constant(ir.VectorType(_I32, len(lanes)), lanes))


def _load_vector(builder, base, index, etype, vtype, align):
    """A vector of type vtype loaded from base[index] (elements of etype)."""
    ptr = builder.gep(base, [index], source_etype=etype)
    return builder.load(builder.bitcast(ptr, vtype.as_pointer()), align=align)


def _packed_rows(builder, packed, idx, first):
    """Columns first..first+3 of the packed block for the grains idx (<8 x i64>),
    four vectors of eight: eight row loads and a transpose."""
    rows = []
    for lane in range(LANES):
        i = builder.extract_element(idx, ir.Constant(_I32, lane))
        at = builder.add(builder.mul(i, ir.Constant(_I64, PACK_WIDTH)), ir.Constant(_I64, first))
        rows.append(_load_vector(builder, packed, at, _F64, _ROW, 8))
    # [row 2m | row 2m+1], then columns 0 and 1 of four grains, 2 and 3, then of eight
    pairs = [_shuffle(builder, rows[2 * m], rows[2 * m + 1], list(range(8))) for m in range(4)]
    xy_lo = _shuffle(builder, pairs[0], pairs[1], [0, 4, 8, 12, 1, 5, 9, 13])
    r_lo = _shuffle(builder, pairs[0], pairs[1], [2, 6, 10, 14, 3, 7, 11, 15])
    xy_hi = _shuffle(builder, pairs[2], pairs[3], [0, 4, 8, 12, 1, 5, 9, 13])
    r_hi = _shuffle(builder, pairs[2], pairs[3], [2, 6, 10, 14, 3, 7, 11, 15])
    lo, hi = [0, 1, 2, 3, 8, 9, 10, 11], [4, 5, 6, 7, 12, 13, 14, 15]
    return (_shuffle(builder, xy_lo, xy_hi, lo), _shuffle(builder, xy_lo, xy_hi, hi),
            _shuffle(builder, r_lo, r_hi, lo), _shuffle(builder, r_lo, r_hi, hi))


def _compress_store(builder, value, base, offset, mask, etype, suffix):
    """The lanes of value under mask, packed to the front, stored whole at base[offset]."""
    vtype = value.type
    fn = cgutils.get_or_insert_function(
        builder.module, ir.FunctionType(vtype, [vtype, _VB, vtype]),
        "llvm.experimental.vector.compress." + suffix)
    packed = builder.call(fn, [value, mask, ir.Constant(vtype, None)])
    ptr = builder.gep(base, [offset], source_etype=etype)
    builder.store(packed, builder.bitcast(ptr, vtype.as_pointer()), align=4)


def _is_c_array(ty, dtype, ndim):
    """Whether Numba type ty is a C-contiguous array of dtype and ndim dimensions."""
    return isinstance(ty, types.Array) and ty.dtype == dtype and ty.ndim == ndim and ty.layout == "C"


def _vector_at(builder, context, signature, args, n, index, etype, vtype):
    """Eight elements of array argument n from index on."""
    return _load_vector(builder, _data(context, builder, signature.args[n], args[n]), index,
                        etype, vtype, 4)


def _store_vector(builder, context, signature, args, n, index, value):
    """value stored at array argument n (float64) from index on."""
    ptr = builder.gep(_data(context, builder, signature.args[n], args[n]), [index],
                      source_etype=_F64)
    builder.store(value, builder.bitcast(ptr, _VF.as_pointer()), align=8)


@intrinsic
def sort_block(typingctx, packed, owner, nbr, k, ck, ci, cj, dx_out, dy_out, rsum_out, nc, Lx):
    """The touching pairs of listed pairs k..k+7, as ``kernels._sort_pairs``
    finds them one at a time: pair k + l (rows owner[k + l], nbr[k + l]) goes
    to ck[nc + ...], its rows to ci and cj and its separation and summed radii
    to dx_out, dy_out, rsum_out in the same columns, when touching.  Writes
    eight columns from nc (the caller's arrays must have them); returns the
    mask of the touching pairs (bit l for pair k + l) plus 256 times their
    number.  packed: float64 (N, PACK_WIDTH); k, nc: int64; Lx: the period in
    x (d)."""
    uints = (owner, ck, ci, cj)
    if not (_is_c_array(packed, types.float64, 2) and _is_c_array(nbr, types.int32, 1)
            and all(_is_c_array(a, types.uint32, 1) for a in uints)
            and all(_is_c_array(a, types.float64, 1) for a in (dx_out, dy_out, rsum_out))
            and all(t == types.int64 for t in (k, nc)) and Lx == types.float64):
        return None
    sig = types.int64(packed, owner, nbr, k, ck, ci, cj, dx_out, dy_out, rsum_out, nc, Lx)

    def codegen(context, builder, signature, args):
        k, nc, Lx = args[3], args[10], args[11]
        ptr = {n: _data(context, builder, signature.args[n], args[n]) for n in range(10)
               if n != 3}
        rows_i = _load_vector(builder, ptr[1], k, _I32, _VI32, 4)
        rows_j = _load_vector(builder, ptr[2], k, _I32, _VI32, 4)
        xi, yi, ri, _ = _packed_rows(builder, ptr[0], builder.zext(rows_i, _VI64), 0)
        xj, yj, rj, _ = _packed_rows(builder, ptr[0], builder.sext(rows_j, _VI64), 0)
        # periodic.minimum_image: dx > Lx/2 -> dx - Lx, dx < -Lx/2 -> dx + Lx
        dx = builder.fsub(xi, xj)
        period = _splat(builder, Lx, _VF)
        half = _splat(builder, builder.fmul(ir.Constant(_F64, 0.5), Lx), _VF)
        dx = builder.select(builder.fcmp_ordered(">", dx, half), builder.fsub(dx, period),
                            builder.select(builder.fcmp_ordered("<", dx, builder.fneg(half)),
                                           builder.fadd(dx, period), dx))
        dy = builder.fsub(yi, yj)
        rsum = builder.fadd(ri, rj)
        d2 = builder.fadd(builder.fmul(dx, dx), builder.fmul(dy, dy))
        touching = builder.fcmp_unordered("<", d2, builder.fmul(rsum, rsum))  # not d2 >= rsum^2
        pairs = builder.add(_splat(builder, builder.trunc(k, _I32), _VI32),
                            ir.Constant(_VI32, list(range(LANES))))
        _compress_store(builder, pairs, ptr[4], nc, touching, _I32, "v8i32")
        _compress_store(builder, rows_i, ptr[5], nc, touching, _I32, "v8i32")
        _compress_store(builder, rows_j, ptr[6], nc, touching, _I32, "v8i32")
        _compress_store(builder, dx, ptr[7], nc, touching, _F64, "v8f64")
        _compress_store(builder, dy, ptr[8], nc, touching, _F64, "v8f64")
        _compress_store(builder, rsum, ptr[9], nc, touching, _F64, "v8f64")
        mask = builder.bitcast(touching, _I8)
        popcount = cgutils.get_or_insert_function(builder.module, ir.FunctionType(_I8, [_I8]),
                                                  "llvm.ctpop.i8")
        count = builder.zext(builder.call(popcount, [mask]), _I64)
        return builder.add(builder.zext(mask, _I64), builder.mul(count, ir.Constant(_I64, 256)))

    return sig, codegen


@intrinsic
def gather_block(typingctx, packed, ci, cj, c, sinv_out, dvx_out, dvy_out, rwi_out, rwj_out):
    """What the contact law reads of the grains of touching pairs c..c+7 (rows
    ci[c + l], cj[c + l]), as ``kernels._gather_contacts`` computes it: the
    summed inverse masses, the relative velocity and R omega of each side, into
    columns c..c+7 of the five out rows.  packed: float64 (N, PACK_WIDTH); c:
    int64."""
    outs = (sinv_out, dvx_out, dvy_out, rwi_out, rwj_out)
    if not (_is_c_array(packed, types.float64, 2) and c == types.int64
            and all(_is_c_array(a, types.uint32, 1) for a in (ci, cj))
            and all(_is_c_array(a, types.float64, 1) for a in outs)):
        return None
    sig = types.void(packed, ci, cj, c, *outs)

    def codegen(context, builder, signature, args):
        c = args[3]
        pk = _data(context, builder, signature.args[0], args[0])
        i = builder.zext(_vector_at(builder, context, signature, args, 1, c, _I32, _VI32), _VI64)
        j = builder.zext(_vector_at(builder, context, signature, args, 2, c, _I32, _VI32), _VI64)
        vxi, vyi, rwi, invmi = _packed_rows(builder, pk, i, HALF)
        vxj, vyj, rwj, invmj = _packed_rows(builder, pk, j, HALF)
        for n, value in ((4, builder.fadd(invmi, invmj)), (5, builder.fsub(vxi, vxj)),
                         (6, builder.fsub(vyi, vyj)), (7, rwi), (8, rwj)):
            _store_vector(builder, context, signature, args, n, c, value)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def pack_block(typingctx, x, y, rad, vx, vy, w, invm, packed, i0):
    """Rows i0..i0+7 of the packed block from the grains' rows (x, y, R, v_x,
    v_y, omega, 1/m, each float64 (N)): eight loads of eight, R omega, and a
    transpose into eight 64-byte rows, stored whole (as ``kernels._pack_grain``
    writes them one at a time, column 3 zero).  i0: int64."""
    rows = (x, y, rad, vx, vy, w, invm)
    if not (all(_is_c_array(a, types.float64, 1) for a in rows)
            and _is_c_array(packed, types.float64, 2) and i0 == types.int64):
        return None
    sig = types.void(*rows, packed, i0)

    def codegen(context, builder, signature, args):
        i0 = args[8]
        col = [_vector_at(builder, context, signature, args, n, i0, _F64, _VF) for n in range(7)]
        xs, ys, rs, vxs, vys, ws, invms = col
        cols = [xs, ys, rs, ir.Constant(_VF, [0.0] * LANES), vxs, vys, builder.fmul(rs, ws), invms]
        # 8 x 8 transpose in three rounds of two-source shuffles
        lo = [0, 8, 1, 9, 2, 10, 3, 11]
        hi = [4, 12, 5, 13, 6, 14, 7, 15]
        p = [_shuffle(builder, cols[2 * m], cols[2 * m + 1], h) for m in range(4) for h in (lo, hi)]
        # p[2m]: grains 0-3 of columns 2m, 2m+1 interleaved; p[2m+1]: grains 4-7
        a = [0, 1, 8, 9, 2, 3, 10, 11]
        b = [4, 5, 12, 13, 6, 7, 14, 15]
        q = {}
        for half in range(2):  # grains 0-3, 4-7
            for quad in range(2):  # columns 0-3, 4-7
                u, v = p[4 * quad + half], p[4 * quad + 2 + half]
                q[half, quad] = (_shuffle(builder, u, v, a), _shuffle(builder, u, v, b))
        pk = _data(context, builder, signature.args[7], args[7])
        first = [0, 1, 2, 3, 8, 9, 10, 11]
        second = [4, 5, 6, 7, 12, 13, 14, 15]
        for half in range(2):
            for pair in range(2):  # grains 4 half + 2 pair, + 1
                u, v = q[half, 0][pair], q[half, 1][pair]
                for lane, mask in enumerate((first, second)):
                    g = 4 * half + 2 * pair + lane
                    at = builder.mul(builder.add(i0, ir.Constant(_I64, g)),
                                     ir.Constant(_I64, PACK_WIDTH))
                    ptr = builder.gep(pk, [at], source_etype=_F64)
                    builder.store(_shuffle(builder, u, v, mask),
                                  builder.bitcast(ptr, _VF.as_pointer()), align=8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def history_block(typingctx, mask, c, d_in, fn_in, slide_in, cdt, cfn, cst, k):
    """The history of listed pairs k..k+7 after the contact law, as
    ``kernels._store_history`` writes it one pair at a time: the touching
    pairs (bits of mask, ``sort_block``'s) take delta_t, F_n and the state
    (2 sliding, 1 stuck) from columns c, c+1, ... of d_in, fn_in, slide_in
    (expanded into their lanes); the others that touched before are cleared,
    the rest left as they are.  mask, c, k: int64."""
    if not (all(t == types.int64 for t in (mask, c, k))
            and all(_is_c_array(a, types.float64, 1) for a in (d_in, fn_in, slide_in, cdt, cfn))
            and _is_c_array(cst, types.uint8, 1)):
        return None
    sig = types.void(mask, c, d_in, fn_in, slide_in, cdt, cfn, cst, k)

    def codegen(context, builder, signature, args):
        mask, c, k = args[0], args[1], args[8]
        ptr = {n: _data(context, builder, signature.args[n], args[n]) for n in range(2, 8)}
        touching = builder.bitcast(builder.trunc(mask, _I8), _VB)
        expand = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(_VF, [ir.PointerType(), _VB, _VF]),
            "llvm.masked.expandload.v8f64")
        zero = ir.Constant(_VF, [0.0] * LANES)
        new = [builder.call(expand, [builder.gep(ptr[n], [c], source_etype=_F64), touching, zero])
               for n in (2, 3, 4)]
        v8 = ir.VectorType(_I8, LANES)
        old_state = _load_vector(builder, ptr[7], k, _I8, v8, 1)
        touched = builder.icmp_unsigned("!=", old_state, ir.Constant(v8, [0] * LANES))
        for n, value in ((5, new[0]), (6, new[1])):
            old = _load_vector(builder, ptr[n], k, _F64, _VF, 8)
            apart = builder.select(touched, zero, old)
            at = builder.gep(ptr[n], [k], source_etype=_F64)
            builder.store(builder.select(touching, value, apart),
                          builder.bitcast(at, _VF.as_pointer()), align=8)
        sliding = builder.fcmp_unordered("!=", new[2], zero)
        state = builder.select(sliding, ir.Constant(v8, [2] * LANES), ir.Constant(v8, [1] * LANES))
        state = builder.select(touching, state, ir.Constant(v8, [0] * LANES))
        at = builder.gep(ptr[7], [k], source_etype=_I8)
        builder.store(state, builder.bitcast(at, v8.as_pointer()), align=1)
        return context.get_dummy_value()

    return sig, codegen
