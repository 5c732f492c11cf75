"""The symbolic system that blocks write into, before any structural processing.

Every unknown is a scalar CasADi SX symbol with a unique name (the dotted path of what it is);
derivatives are further symbols named ``der(<name>)``.  Parameters and modes are symbols too,
so that changing a value or a mode never rebuilds anything.
"""

import casadi as ca


class Variable:
    __slots__ = ("name", "unit", "symbol", "guess", "log", "order", "base")

    def __init__(self, name, unit, symbol, guess, log, order=0, base=None):
        self.name = name
        self.unit = unit
        self.symbol = symbol
        self.guess = guess
        self.log = log
        self.order = order          # 0 for the variable, 1 for its derivative, ...
        self.base = base if base is not None else name


class SymbolicSystem:
    def __init__(self):
        self.time = ca.SX.sym("t")
        self.variables = []             # Variable, in creation order (derivatives included)
        self.by_name = {}               # symbol name -> Variable
        self.derivative_of = {}         # name -> name of its derivative
        self.parameters = []            # (path, name, size or None, SX symbols, value)
        self._parameter_symbols = {}
        self.equations = []             # (expr, path, label)
        self.initials = []              # (expr, value expr, path, parameter or None, must, label)
        self.outputs = []               # (name, expr, unit, log)
        self.modes = []                 # (path, name, initial, log, labels, symbol)
        self.zero_crossings = []        # (expr, path, label)
        self.switched = []              # (velocity expr, active expr, path, name)
        self.guards = []                # (expr, path, message)
        self.stored = []                # (path, energy expr)
        self.dissipated = []            # (path, power expr)
        self.supplied = []              # (path, power expr)

    # ---- symbols -------------------------------------------------------------------------
    def new_variable(self, name, unit, guess=0.0, log=True):
        if name in self.by_name:
            raise TypeError(f"variable {name!r} declared twice")
        symbol = ca.SX.sym(name)
        variable = Variable(name, unit, symbol, float(guess), log)
        self.variables.append(variable)
        self.by_name[name] = variable
        return symbol

    def derivative(self, x):
        if not (isinstance(x, ca.SX) and x.is_symbolic() and x.is_scalar()):
            raise TypeError(f"der() takes a variable symbol, got {x}")
        name = x.name()
        if name not in self.by_name:
            raise TypeError(f"der() of {name!r}, which is not a variable")
        if name in self.derivative_of:
            return self.by_name[self.derivative_of[name]].symbol
        base = self.by_name[name]
        der_name = f"der({name})"
        symbol = ca.SX.sym(der_name)
        variable = Variable(der_name, f"({base.unit})/s", symbol, 0.0, False, base.order + 1,
                            base.base)
        self.variables.append(variable)
        self.by_name[der_name] = variable
        self.derivative_of[name] = der_name
        return symbol

    def time_derivative(self, expr):
        """d(expr)/dt, with the derivatives of the variables it contains as symbols."""
        expr = ca.SX(expr)
        symbols = [s for s in ca.symvar(expr) if s.name() in self.by_name]
        rate = ca.jacobian(expr, self.time)
        if symbols:
            vector = ca.vertcat(*symbols)
            rates = ca.vertcat(*[self.derivative(s) for s in symbols])
            rate = rate + ca.jtimes(expr, vector, rates)
        return rate

    def parameter_symbol(self, path, name, value, is_vector):
        key = (path, name)
        if key not in self._parameter_symbols:
            if is_vector:
                size = len(value)
                symbols = [ca.SX.sym(f"{path}.{name}[{i}]") for i in range(size)]
                symbol = ca.vertcat(*symbols)
            else:
                size = None
                symbols = [ca.SX.sym(f"{path}.{name}")]
                symbol = symbols[0]
            self.parameters.append((path, name, size, symbols, value))
            self._parameter_symbols[key] = symbol
        return self._parameter_symbols[key]

    def new_mode(self, path, name, initial, log=True, labels=None):
        symbol = ca.SX.sym(f"mode:{path}.{name}")
        self.modes.append((path, name, initial, log, labels, symbol))
        return symbol

    # ---- relations -----------------------------------------------------------------------
    def add_equation(self, expr, path, label=""):
        expr = ca.SX(expr)
        if not expr.is_scalar():
            raise TypeError(f"{path}: an equation must be scalar ({label})")
        self.equations.append((expr, path, label))

    def add_initial(self, expr, value, path, parameter, must, label):
        self.initials.append((ca.SX(expr), ca.SX(value), path, parameter, must, label))

    def add_output(self, name, expr, unit, log=True):
        self.outputs.append((name, ca.SX(expr), unit, log))

    def add_zero_crossing(self, expr, path, label=""):
        self.zero_crossings.append((ca.SX(expr), path, label))

    def add_switched_constraint(self, expr, active, path, name):
        self.switched.append((ca.SX(expr), ca.SX(active), path, name))

    def add_guard(self, expr, path, message):
        self.guards.append((ca.SX(expr), path, message))
