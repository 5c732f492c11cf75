"""LLVM IR -> object code (cached on disk) -> callable machine code in this process.

``build_object`` optimises a module and returns its object code, a few hundred kilobytes at most
for a vehicle-sized model, compiled in a fraction of a second.  ``load`` links object code into
the process: functions it calls but does not define (the C library's, SUNDIALS' accessors) are
resolved from the addresses given, and from the process itself.  Loaded code stays for the
life of the process (``_LOADED``), so its addresses stay valid while anything may call them.
"""

import ctypes
import ctypes.util
import functools
import hashlib

OPTIMIZATION_LEVEL = 2  # of the IR passes
CODEGEN_LEVEL = 0       # of instruction selection and register allocation (see _target_machine)


@functools.lru_cache(maxsize=1)
def _target_machine():
    import llvmlite.binding as llvm

    llvm.initialize_native_target()
    llvm.initialize_native_asmprinter()
    # the C library's maths functions (tanh, atan2, ...) resolve from libm at load time
    for library in ("m", "c"):
        path = ctypes.util.find_library(library)
        if path:
            llvm.load_library_permanently(path)
    target = llvm.Target.from_default_triple()
    # the backend's optimising register allocator and scheduler grow faster than linearly on
    # long straight-line code (a 2,000-block model: 15 s at level 2 against 0.5 s at level 0),
    # while the code they produce for it runs about as fast: the IR passes did the work
    return target.create_target_machine(opt=CODEGEN_LEVEL, reloc="pic", codemodel="jitdefault")


def build_object(ir_module):
    """Optimise an llvmlite ``ir.Module`` and return its object code (bytes)."""
    import llvmlite.binding as llvm

    machine = _target_machine()
    ir_module.triple = machine.triple
    ir_module.data_layout = str(machine.target_data)
    module = llvm.parse_assembly(str(ir_module))
    module.verify()
    tuning = llvm.create_pipeline_tuning_options(speed_level=OPTIMIZATION_LEVEL)
    # straight-line code: vectorising it costs compile time (superlinear in a function's
    # length) and gained nothing measurable
    tuning.slp_vectorization = False
    tuning.loop_vectorization = False
    passes = llvm.create_pass_builder(machine, tuning)
    passes.getModulePassManager().run(module, passes)
    return machine.emit_object(module)


class MachineCode:
    """Object code linked into this process: ``address(name)`` of each function it defines."""

    def __init__(self, engine):
        self._engine = engine

    def address(self, name):
        address = self._engine.get_function_address(name)
        if not address:
            raise KeyError(f"the compiled model code has no function {name!r}")
        return address


_LOADED = {}


def load(object_code, symbols):
    """Link ``object_code``; ``symbols`` maps names it calls to their addresses."""
    digest = hashlib.sha256(object_code).hexdigest()
    if digest in _LOADED:
        return _LOADED[digest]
    import llvmlite.binding as llvm

    for name, address in symbols.items():
        llvm.add_symbol(name, address)
    machine = _target_machine()
    engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), machine)
    engine.add_object_file(llvm.ObjectFileRef.from_data(object_code))
    engine.finalize_object()
    _LOADED[digest] = MachineCode(engine)
    return _LOADED[digest]

