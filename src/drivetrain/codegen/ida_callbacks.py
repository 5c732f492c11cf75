"""The functions SUNDIALS IDA calls, in LLVM IR: adapters from IDA's signatures to the model's.

IDA passes its vectors as ``N_Vector`` and its Jacobian as a ``SUNMatrix``; the adapters take
the data pointers out with SUNDIALS' own accessors (``N_VGetArrayPointer``,
``SUNDenseMatrix_Data``, ``SUNSparseMatrix_*``, resolved when the machine code is loaded) and
call the compiled model functions.  ``user_data`` points to a block of 64-bit words (see
``USER_DATA``) that the variable-step driver fills with the addresses of its arrays.

    residual:  int (double t, N_Vector y, N_Vector yp, N_Vector r, void *user_data)
               returns 1 ("recoverable": IDA retries with a shorter step) when an entry of the
               residual is not finite, 0 otherwise
    Jacobian:  int (double t, double cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix J,
                    void *user_data, N_Vector, N_Vector, N_Vector)
               dense: J = 0, then each nonzero is written at its column-major position;
               sparse (CSC): the nonzeros are CasADi's column-major order, which is CSC order,
               and the column pointers and row indices are copied in (SUNDIALS clears them)
    roots:     int (double t, N_Vector y, N_Vector yp, double *g, void *user_data)
"""

from llvmlite import ir

from .llvm_ir import BYTE_POINTER, DOUBLE, DOUBLE_POINTER, INT64, declare, emit_loop

INT32 = ir.IntType(32)
INT32_POINTER = INT32.as_pointer()
INT64_POINTER = INT64.as_pointer()

# the words of user_data, by position
USER_DATA = ("p", "m", "jacobian_values", "dense_positions", "nonzeros", "unknowns",
             "column_pointers", "row_indices")


def emit_callbacks(module, prefix, residual, jacobian, roots):
    """Add ``<prefix>ida_residual``, ``ida_jacobian_dense``, ``ida_jacobian_sparse`` and
    ``ida_roots`` to ``module``, calling the model functions given (LLVM functions)."""
    _residual_adapter(module, f"{prefix}ida_residual", residual)
    _jacobian_adapter(module, f"{prefix}ida_jacobian_dense", jacobian, sparse=False)
    _jacobian_adapter(module, f"{prefix}ida_jacobian_sparse", jacobian, sparse=True)
    _roots_adapter(module, f"{prefix}ida_roots", roots)


class _Adapter:
    def __init__(self, module, name, argument_types):
        self.module = module
        self.function = ir.Function(module, ir.FunctionType(INT32, argument_types), name=name)
        self.builder = ir.IRBuilder(self.function.append_basic_block("entry"))

    def vector_data(self, vector):
        get = declare(self.module, "N_VGetArrayPointer", DOUBLE_POINTER, [BYTE_POINTER])
        return self.builder.call(get, [vector])

    def word(self, user_data, name):
        words = self.builder.bitcast(user_data, INT64_POINTER)
        index = ir.Constant(INT64, USER_DATA.index(name))
        return self.builder.load(self.builder.gep(words, [index]))

    def pointer(self, user_data, name, pointer_type=DOUBLE_POINTER):
        return self.builder.inttoptr(self.word(user_data, name), pointer_type)

    def parameters_and_modes(self, user_data):
        return self.pointer(user_data, "p"), self.pointer(user_data, "m")

    def loop(self, count, body):
        emit_loop(self.function, self.builder, count, body)

    def copy(self, target, source, count_bytes):
        memcpy = self.module.declare_intrinsic("llvm.memcpy", [BYTE_POINTER, BYTE_POINTER, INT64])
        b = self.builder
        b.call(memcpy, [b.bitcast(target, BYTE_POINTER), b.bitcast(source, BYTE_POINTER),
                        count_bytes, ir.Constant(ir.IntType(1), 0)])

    def done(self, value=0):
        self.builder.ret(ir.Constant(INT32, value))


def _residual_adapter(module, name, residual):
    a = _Adapter(module, name, [DOUBLE, BYTE_POINTER, BYTE_POINTER, BYTE_POINTER, BYTE_POINTER])
    t, y, yp, r, user_data = a.function.args
    p, m = a.parameters_and_modes(user_data)
    out = a.vector_data(r)
    b = a.builder
    b.call(residual, [t, a.vector_data(y), a.vector_data(yp), p, m, out])
    failed = a.function.append_basic_block("not_finite")

    def check(index):
        value = b.load(b.gep(out, [index]))
        difference = b.fsub(value, value)  # NaN exactly when value is NaN or infinite
        go_on = a.function.append_basic_block("finite")
        b.cbranch(b.fcmp_unordered("uno", difference, difference), failed, go_on)
        b.position_at_end(go_on)

    a.loop(a.word(user_data, "unknowns"), check)
    a.done(0)
    b.position_at_end(failed)
    a.done(1)


def _jacobian_adapter(module, name, jacobian, sparse):
    a = _Adapter(module, name, [DOUBLE, DOUBLE] + [BYTE_POINTER] * 8)
    t, cj, y, yp, _r, matrix, user_data = a.function.args[:7]
    p, m = a.parameters_and_modes(user_data)
    b = a.builder
    nonzeros = a.word(user_data, "nonzeros")
    if sparse:
        data = b.call(declare(module, "SUNSparseMatrix_Data", DOUBLE_POINTER, [BYTE_POINTER]),
                      [matrix])
        b.call(jacobian, [t, a.vector_data(y), a.vector_data(yp), p, m, cj, data])
        pointers = b.call(declare(module, "SUNSparseMatrix_IndexPointers", INT32_POINTER,
                                  [BYTE_POINTER]), [matrix])
        rows = b.call(declare(module, "SUNSparseMatrix_IndexValues", INT32_POINTER,
                              [BYTE_POINTER]), [matrix])
        columns_plus_one = b.add(a.word(user_data, "unknowns"), ir.Constant(INT64, 1))
        a.copy(pointers, a.pointer(user_data, "column_pointers", INT32_POINTER),
               b.mul(columns_plus_one, ir.Constant(INT64, 4)))
        a.copy(rows, a.pointer(user_data, "row_indices", INT32_POINTER),
               b.mul(nonzeros, ir.Constant(INT64, 4)))
        a.done(0)
        return
    values = a.pointer(user_data, "jacobian_values")
    b.call(jacobian, [t, a.vector_data(y), a.vector_data(yp), p, m, cj, values])
    data = b.call(declare(module, "SUNDenseMatrix_Data", DOUBLE_POINTER, [BYTE_POINTER]),
                  [matrix])
    unknowns = a.word(user_data, "unknowns")
    memset = module.declare_intrinsic("llvm.memset", [BYTE_POINTER, INT64])
    size = b.mul(b.mul(unknowns, unknowns), ir.Constant(INT64, 8))
    b.call(memset, [b.bitcast(data, BYTE_POINTER), ir.Constant(ir.IntType(8), 0), size,
                    ir.Constant(ir.IntType(1), 0)])
    positions = a.pointer(user_data, "dense_positions", INT64_POINTER)

    def scatter(index):
        position = b.load(b.gep(positions, [index]))
        b.store(b.load(b.gep(values, [index])), b.gep(data, [position]))

    a.loop(nonzeros, scatter)
    a.done(0)


def _roots_adapter(module, name, roots):
    a = _Adapter(module, name, [DOUBLE, BYTE_POINTER, BYTE_POINTER, DOUBLE_POINTER, BYTE_POINTER])
    t, y, yp, g, user_data = a.function.args
    p, m = a.parameters_and_modes(user_data)
    a.builder.call(roots, [t, a.vector_data(y), a.vector_data(yp), p, m, g])
    a.done(0)
