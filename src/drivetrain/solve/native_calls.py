"""Calling machine code by its address from numba-compiled loops.

The loops of the solvers are the same for every model and compiled once per installation
(``cache=True``); the model's functions reach them as integer addresses.  (A ctypes function
object used as a global would be baked into the compiled loop and disable numba's cache.)  Each
intrinsic below turns an address into a function pointer of a fixed C signature and calls it:

    model function     void (double t, double *y, double *yp, double *p, double *m, double *out)
    Jacobian           void (double t, double *y, double *yp, double *p, double *m, double cj,
                             double *out)
    IDASolve           int (void *mem, double tout, double *tret, N_Vector y, N_Vector yp,
                            int task)
"""

import numba
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

_DOUBLE = ir.DoubleType()
_DOUBLE_POINTER = _DOUBLE.as_pointer()
_BYTE_POINTER = ir.IntType(8).as_pointer()


def _pointer(builder, address, pointee_type):
    return builder.inttoptr(address, pointee_type)


@intrinsic
def _call_model(typingctx, address, t, y, yp, p, m, out):
    signature = types.void(types.intp, types.float64, *[types.intp] * 5)

    def codegen(context, builder, sig, args):
        function_type = ir.FunctionType(ir.VoidType(), [_DOUBLE] + [_DOUBLE_POINTER] * 5)
        function = _pointer(builder, args[0], function_type.as_pointer())
        builder.call(function, [args[1]] + [_pointer(builder, a, _DOUBLE_POINTER)
                                            for a in args[2:]])
        return context.get_dummy_value()

    return signature, codegen


@intrinsic
def _call_jacobian(typingctx, address, t, y, yp, p, m, cj, out):
    signature = types.void(types.intp, types.float64, *[types.intp] * 4, types.float64,
                           types.intp)

    def codegen(context, builder, sig, args):
        function_type = ir.FunctionType(ir.VoidType(), [_DOUBLE] + [_DOUBLE_POINTER] * 4
                                        + [_DOUBLE, _DOUBLE_POINTER])
        function = _pointer(builder, args[0], function_type.as_pointer())
        pointers = [_pointer(builder, a, _DOUBLE_POINTER) for a in args[2:6]]
        builder.call(function, [args[1]] + pointers
                     + [args[6], _pointer(builder, args[7], _DOUBLE_POINTER)])
        return context.get_dummy_value()

    return signature, codegen


@intrinsic
def _call_ida_solve(typingctx, address, memory, tout, tret, y, yp, task):
    signature = types.int32(types.intp, types.intp, types.float64, types.intp, types.intp,
                            types.intp, types.int32)

    def codegen(context, builder, sig, args):
        int32 = ir.IntType(32)
        function_type = ir.FunctionType(int32, [_BYTE_POINTER, _DOUBLE, _DOUBLE_POINTER,
                                                _BYTE_POINTER, _BYTE_POINTER, int32])
        function = _pointer(builder, args[0], function_type.as_pointer())
        return builder.call(function, [_pointer(builder, args[1], _BYTE_POINTER), args[2],
                                       _pointer(builder, args[3], _DOUBLE_POINTER),
                                       _pointer(builder, args[4], _BYTE_POINTER),
                                       _pointer(builder, args[5], _BYTE_POINTER), args[6]])

    return signature, codegen


@numba.njit(cache=True)
def call_model(address, t, y, yp, p, m, out):
    """The model function at ``address`` on numpy arrays."""
    _call_model(address, t, y.ctypes.data, yp.ctypes.data, p.ctypes.data, m.ctypes.data,
                out.ctypes.data)


@numba.njit(cache=True)
def call_jacobian(address, t, y, yp, p, m, cj, out):
    """The Jacobian function at ``address`` on numpy arrays."""
    _call_jacobian(address, t, y.ctypes.data, yp.ctypes.data, p.ctypes.data, m.ctypes.data,
                   cj, out.ctypes.data)


@numba.njit(cache=True)
def ida_solve(address, memory, tout, tret, y_vector, yp_vector, task):
    """IDASolve (at ``address``) into the N_Vectors y_vector, yp_vector; tret: a 1-array."""
    return _call_ida_solve(address, memory, tout, tret.ctypes.data, y_vector, yp_vector, task)
