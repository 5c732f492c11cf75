"""CasADi SX functions -> LLVM IR (llvmlite), with a C calling convention.

Each model function becomes

    void NAME(double t, const double *y, const double *yp, const double *p, const double *m,
              [double cj,] double *out)

which writes the nonzeros of its one output (column-major, CasADi's order) to ``out``; an
entry no instruction writes is a structural zero.  The body is the function's instruction list
translated one to one: CasADi's work slots become SSA values.

Long functions are cut into pieces of ``PIECE_INSTRUCTIONS`` instructions, each its own LLVM
function, so that the optimiser's cost stays linear in the model size (it grows faster than
linearly within one huge basic block).  Values that a later piece reads are passed through a
work array the entry function allocates on the heap; everything else stays in registers.
"""

import casadi as ca
from llvmlite import ir

DOUBLE = ir.DoubleType()
DOUBLE_POINTER = DOUBLE.as_pointer()
INT64 = ir.IntType(64)
BYTE_POINTER = ir.IntType(8).as_pointer()
PIECE_INSTRUCTIONS = 3000

# operations that map to one LLVM instruction
_ARITHMETIC = {ca.OP_ADD: "fadd", ca.OP_SUB: "fsub", ca.OP_MUL: "fmul", ca.OP_DIV: "fdiv"}
# comparisons give 1.0 or 0.0; "ordered" ones are false when either side is NaN, as in C
_COMPARISONS = {ca.OP_LT: "<", ca.OP_LE: "<=", ca.OP_EQ: "=="}
# unary functions LLVM knows as intrinsics (it may expand them inline)
_INTRINSICS = {ca.OP_EXP: "llvm.exp", ca.OP_LOG: "llvm.log", ca.OP_SQRT: "llvm.sqrt",
               ca.OP_SIN: "llvm.sin", ca.OP_COS: "llvm.cos", ca.OP_FABS: "llvm.fabs",
               ca.OP_FLOOR: "llvm.floor", ca.OP_CEIL: "llvm.ceil"}
_BINARY_INTRINSICS = {ca.OP_POW: "llvm.pow", ca.OP_CONSTPOW: "llvm.pow",
                      ca.OP_FMIN: "llvm.minnum", ca.OP_FMAX: "llvm.maxnum",
                      ca.OP_COPYSIGN: "llvm.copysign"}
# the C library's functions
_LIBM_UNARY = {ca.OP_TAN: "tan", ca.OP_ASIN: "asin", ca.OP_ACOS: "acos", ca.OP_ATAN: "atan",
               ca.OP_SINH: "sinh", ca.OP_COSH: "cosh", ca.OP_TANH: "tanh",
               ca.OP_ASINH: "asinh", ca.OP_ACOSH: "acosh", ca.OP_ATANH: "atanh",
               ca.OP_ERF: "erf", ca.OP_LOG1P: "log1p", ca.OP_EXPM1: "expm1"}
_LIBM_BINARY = {ca.OP_ATAN2: "atan2", ca.OP_FMOD: "fmod", ca.OP_HYPOT: "hypot",
                ca.OP_REMAINDER: "remainder"}


def emit_loop(function, builder, count, body):
    """for (i = 0; i < count; i++) body(i), i an i64; ``body`` may add blocks of its own."""
    before = builder.block
    header = function.append_basic_block("loop")
    inside = function.append_basic_block("body")
    after = function.append_basic_block("after")
    builder.branch(header)
    builder.position_at_end(header)
    index = builder.phi(INT64)
    index.add_incoming(ir.Constant(INT64, 0), before)
    builder.cbranch(builder.icmp_signed("<", index, count), inside, after)
    builder.position_at_end(inside)
    body(index)
    index.add_incoming(builder.add(index, ir.Constant(INT64, 1)), builder.block)
    builder.branch(header)
    builder.position_at_end(after)


def emit_rows(module, name, function, sizes):
    """``void name(i64 count, double *t, double *ys, double *yps, double *p, double *ms,
    double *out)``: the model function ``function`` (an LLVM function) for every row of the
    row-major arrays ys, yps (``sizes["y"]`` columns), ms (``sizes["m"]``) and out
    (``sizes["out"]``)."""
    rows = ir.Function(module, ir.FunctionType(ir.VoidType(), [INT64] + [DOUBLE_POINTER] * 6),
                       name=name)
    count, t, ys, yps, p, ms, out = rows.args
    builder = ir.IRBuilder(rows.append_basic_block("entry"))

    def row(index):
        def at(array, width):
            return builder.gep(array, [builder.mul(index, ir.Constant(INT64, width))])

        builder.call(function, [builder.load(builder.gep(t, [index])), at(ys, sizes["y"]),
                                at(yps, sizes["y"]), p, at(ms, sizes["m"]),
                                at(out, sizes["out"])])

    emit_loop(rows, builder, count, row)
    builder.ret_void()
    return rows


class Untranslatable(ValueError):
    """A CasADi operation with no translation here (the caller falls back to CasADi)."""


def declare(module, name, return_type, argument_types):
    """The function ``name`` of ``module``, declared on first use."""
    existing = module.globals.get(name)
    if existing is not None:
        return existing
    return ir.Function(module, ir.FunctionType(return_type, argument_types), name=name)


def model_function_type(with_cj):
    arguments = [DOUBLE] + [DOUBLE_POINTER] * 4 + ([DOUBLE] if with_cj else []) + [DOUBLE_POINTER]
    return ir.FunctionType(ir.VoidType(), arguments)


def emit_function(module, function, name):
    """Emit the SX ``function`` (inputs t, y, yp, p, m[, cj]; one output) as ``name``."""
    if function.n_out() != 1:
        raise ValueError(f"{name}: one output expected")
    with_cj = function.n_in() == 6
    entry = ir.Function(module, model_function_type(with_cj), name=name)
    args = list(entry.args)
    builder = ir.IRBuilder(entry.append_basic_block("entry"))
    out = args[-1]
    _zero(module, builder, out, function.nnz_out(0))
    count = function.n_instructions()
    if count <= PIECE_INSTRUCTIONS:
        _Translator(module, function, builder, args, work=None, live_after=None).run(0, count)
        builder.ret_void()
        return entry
    live_after = _last_reads(function)
    malloc = declare(module, "malloc", BYTE_POINTER, [INT64])
    free = declare(module, "free", ir.VoidType(), [BYTE_POINTER])
    raw = builder.call(malloc, [ir.Constant(INT64, 8 * max(1, function.sz_w()))])
    work = builder.bitcast(raw, DOUBLE_POINTER)
    piece_type = ir.FunctionType(ir.VoidType(), list(entry.function_type.args) + [DOUBLE_POINTER])
    for index, start in enumerate(range(0, count, PIECE_INSTRUCTIONS)):
        piece = ir.Function(module, piece_type, name=f"{name}.piece{index}")
        piece.linkage = "internal"
        piece_builder = ir.IRBuilder(piece.append_basic_block("entry"))
        piece_args = list(piece.args)
        _Translator(module, function, piece_builder, piece_args[:-1], work=piece_args[-1],
                    live_after=live_after).run(start, min(count, start + PIECE_INSTRUCTIONS))
        piece_builder.ret_void()
        builder.call(piece, args + [work])
    builder.call(free, [raw])
    builder.ret_void()
    return entry


def _zero(module, builder, pointer, count):
    if count == 0:
        return
    memset = module.declare_intrinsic("llvm.memset", [BYTE_POINTER, INT64])
    builder.call(memset, [builder.bitcast(pointer, BYTE_POINTER), ir.Constant(ir.IntType(8), 0),
                          ir.Constant(INT64, 8 * count), ir.Constant(ir.IntType(1), 0)])


def _last_reads(function):
    """For each instruction that writes a work slot: the last instruction reading that value."""
    writer_of_slot, last = {}, {}
    for k in range(function.n_instructions()):
        op = function.instruction_id(k)
        if op == ca.OP_INPUT or op == ca.OP_CONST:
            reads = []
        elif op == ca.OP_OUTPUT:
            reads = function.instruction_input(k)[:1]
        else:
            reads = function.instruction_input(k)
        for slot in reads:
            if slot in writer_of_slot:
                last[writer_of_slot[slot]] = k
        if op != ca.OP_OUTPUT:
            writer_of_slot[function.instruction_output(k)[0]] = k
    return last


class _Translator:
    """Translates instructions [start, stop) of one function with one builder."""

    def __init__(self, module, function, builder, args, work, live_after):
        self.module = module
        self.function = function
        self.builder = builder
        self.args = args                # t, y, yp, p, m, [cj,] out
        self.work = work                # the work array between pieces, or None
        self.live_after = live_after    # writer instruction -> last reading instruction
        self.values = {}                # slot -> (writer instruction, LLVM value)

    def run(self, start, stop):
        f = self.function
        for k in range(start, stop):
            op = f.instruction_id(k)
            if op == ca.OP_OUTPUT:
                position = f.instruction_output(k)[1]
                target = self.builder.gep(self.args[-1], [ir.Constant(INT64, position)])
                self.builder.store(self.read(f.instruction_input(k)[0]), target)
                continue
            self.values[f.instruction_output(k)[0]] = (k, self.compute(k, op))
        if self.work is not None:
            for slot, (writer, value) in self.values.items():
                if self.live_after.get(writer, -1) >= stop:
                    self.builder.store(value, self._slot(slot))

    def _slot(self, slot):
        return self.builder.gep(self.work, [ir.Constant(INT64, slot)])

    def read(self, slot):
        if slot not in self.values:  # written by an earlier piece
            self.values[slot] = (-1, self.builder.load(self._slot(slot)))
        return self.values[slot][1]

    def compute(self, k, op):
        f, b = self.function, self.builder
        if op == ca.OP_CONST:
            return ir.Constant(DOUBLE, float(f.instruction_constant(k)))
        if op == ca.OP_INPUT:
            which, position = f.instruction_input(k)
            argument = self.args[which]
            if isinstance(argument.type, ir.DoubleType):  # t or cj
                return argument
            return b.load(b.gep(argument, [ir.Constant(INT64, position)]))
        inputs = f.instruction_input(k)
        a = self.read(inputs[0])
        if op in _ARITHMETIC:
            return getattr(b, _ARITHMETIC[op])(a, self.read(inputs[1]))
        if op in _COMPARISONS:
            return self._flag(b.fcmp_ordered(_COMPARISONS[op], a, self.read(inputs[1])))
        if op == ca.OP_NE:
            return self._flag(b.fcmp_unordered("!=", a, self.read(inputs[1])))
        if op in (ca.OP_AND, ca.OP_OR):
            left, right = self._true(a), self._true(self.read(inputs[1]))
            return self._flag(b.and_(left, right) if op == ca.OP_AND else b.or_(left, right))
        if op == ca.OP_NOT:
            return self._flag(b.fcmp_ordered("==", a, ir.Constant(DOUBLE, 0.0)))
        if op == ca.OP_IF_ELSE_ZERO:
            return b.select(self._true(a), self.read(inputs[1]), ir.Constant(DOUBLE, 0.0))
        if op == ca.OP_NEG:
            return b.fneg(a)
        if op == ca.OP_ASSIGN:
            return a
        if op == ca.OP_SQ:
            return b.fmul(a, a)
        if op == ca.OP_TWICE:
            return b.fadd(a, a)
        if op == ca.OP_INV:
            return b.fdiv(ir.Constant(DOUBLE, 1.0), a)
        if op == ca.OP_SIGN:
            zero = ir.Constant(DOUBLE, 0.0)
            negative = b.select(b.fcmp_ordered("<", a, zero), ir.Constant(DOUBLE, -1.0), zero)
            return b.select(b.fcmp_ordered(">", a, zero), ir.Constant(DOUBLE, 1.0), negative)
        if op in _INTRINSICS:
            return b.call(self.module.declare_intrinsic(_INTRINSICS[op], [DOUBLE]), [a])
        if op in _BINARY_INTRINSICS:
            intrinsic = self.module.declare_intrinsic(_BINARY_INTRINSICS[op], [DOUBLE],
                                                      ir.FunctionType(DOUBLE, [DOUBLE, DOUBLE]))
            return b.call(intrinsic, [a, self.read(inputs[1])])
        if op in _LIBM_UNARY:
            return b.call(declare(self.module, _LIBM_UNARY[op], DOUBLE, [DOUBLE]), [a])
        if op in _LIBM_BINARY:
            callee = declare(self.module, _LIBM_BINARY[op], DOUBLE, [DOUBLE, DOUBLE])
            return b.call(callee, [a, self.read(inputs[1])])
        raise Untranslatable(f"CasADi operation {op} has no LLVM translation")

    def _true(self, value):
        """value != 0 (NaN counts as true, as in C)."""
        return self.builder.fcmp_unordered("!=", value, ir.Constant(DOUBLE, 0.0))

    def _flag(self, condition):
        return self.builder.uitofp(condition, DOUBLE)
