"""A compiled system bound to numbers: parameters, modes, the current state and the event loop.

The solvers (variable and fixed step) drive a ``Runtime``; it evaluates the generated functions,
finds consistent states, runs the blocks' mode-transition rules on one consistent state (all
blocks decide together, then the state is projected onto the new modes, until nothing changes)
and turns failures into a SimulationError that carries the results so far.
"""

import numpy as np

from ..core.component import Component
from ..errors import SimulationError
from .initialize import (Problem, RedundantMusts, conflict, forward_substitution, rates_after,
                         solve_consistent)

MAX_MODE_ITERATIONS = 20
LOOSEST_ALGEBRAIC_TOLERANCE = 100.0  # an algebraic unknown's atol, at most this times the states'
RESTART_NEWTON_STEPS = 2  # Newton steps that make a restart state consistent
TIME_RESOLUTION = 16 * np.finfo(float).eps  # relative: the times IDA can tell apart
DENSE_INDEX1 = 200  # unknowns up to which the index-1 matrix is factored dense
FLIPS = " ⇄ "  # between the values a mode flips between, in an error


class ModeState:
    """What a block's ``transition`` rule sees: its own quantities by local name."""

    def __init__(self, runtime, path, t, observed, initial):
        self._runtime = runtime
        self._path = path
        self.t = t
        self._observed = observed
        self.initial = initial

    def __getitem__(self, name):
        index = self._runtime.observable_index.get(f"{self._path}.{name}")
        if index is None:
            raise KeyError(f"{self._path}: no quantity {name!r} to decide modes on")
        return float(self._observed[index])

    def mode(self, name="mode"):
        return float(self._runtime.m[self._runtime.mode_index[(self._path, name)]])


class Runtime:
    def __init__(self, compiled, flat, start_time=0.0):
        self.compiled = compiled
        self.n = compiled.n
        self.components = flat.leaves
        self.p = bind_parameters(compiled, flat)
        self.m = np.array([float(initial) for _, _, initial, _, _ in compiled.modes])
        self.native = compiled.load()
        self.mode_index = {(path, name): i for i, (path, name, *_) in enumerate(compiled.modes)}
        self.observable_index = {name: i for i, (name, _, _) in enumerate(compiled.observables)}
        self.t0 = float(start_time)
        self.y = compiled.guesses.copy()
        self.yp = np.zeros(self.n)
        self.events = []
        self.deciders = [(path, comp) for path, comp in flat.leaves.items()
                         if type(comp).transition is not Component.transition]
        self.switched_index = {path: k for k, (path, _) in enumerate(compiled.switched)}
        self.sharers = [(path, comp) for path, comp in flat.leaves.items()
                        if hasattr(comp, "share_modes") and path in self.switched_index]
        self.musts = []
        for k, (path, parameter, must, _) in enumerate(compiled.initials):
            if parameter is not None and must is None:
                must = parameter in self.components[path].explicit
            self.musts.append(bool(must))
        sizes = compiled.sizes
        self._r = np.zeros(self.n)
        self._jv = np.zeros(sizes["jac_nnz"])
        self._g = np.zeros(sizes["roots"])
        self._obs = np.zeros(sizes["observe"])
        self._fix = np.zeros(sizes["fixings"])
        self._fixj = np.zeros(sizes["fix_nnz"])
        self._sw = np.zeros(sizes["switched"])
        self._swa = np.zeros(sizes["switched"])
        self._swj = np.zeros(sizes["sw_nnz"])
        self.n_zero_crossings = len(compiled.zero_crossings)
        self._functions = compiled.functions

    # ---- generated functions -------------------------------------------------------------
    # every function runs as machine code when the model has it (native), else CasADi
    # evaluates it.  The *_into forms write into a given array; the plain forms return a copy.
    def _evaluate(self, name, out, t, y, yp, *extra):
        if self.native is not None:
            self.native.call(name, t, y, yp, self.p, self.m, *extra, out)
            return out
        return self._functions.into(name, out, t, y, yp, self.p, self.m, *extra)

    def residual_into(self, t, y, yp, out):
        return self._evaluate("residual", out, t, y, yp)

    def jacobian_into(self, t, y, yp, cj, out):
        return self._evaluate("jacobian", out, t, y, yp, cj)

    def roots_into(self, t, y, yp, out):
        return self._evaluate("roots", out, t, y, yp)

    def residual(self, t, y, yp):
        return self.residual_into(t, y, yp, self._r).copy()

    def jacobian(self, t, y, yp, cj):
        return self.jacobian_into(t, y, yp, cj, self._jv).copy()

    def roots(self, t, y, yp):
        return self.roots_into(t, y, yp, self._g).copy()

    def _at_event(self, name, buffer, t, y, yp):
        """A function that runs at events and at the start (copied out)."""
        return self._evaluate(name, buffer, t, y, yp).copy()

    def observe(self, t, y, yp):
        return self._evaluate("observe", self._obs, t, y, yp).copy()

    def observe_rows(self, times, ys, yps, ms):
        """Observed quantities for many rows at once (rows x quantities)."""
        if self.native is None:
            return self._functions.rows("observe", times, ys, yps, self.p, ms)
        out = np.zeros((len(times), self.compiled.sizes["observe"]))
        if len(times):
            self.native.observe_rows(np.asarray(times, dtype=float), ys, yps, self.p, ms, out)
        return out

    def fixings(self, t, y, yp):
        return self._at_event("fixings", self._fix, t, y, yp)

    def fixings_jacobian(self, t, y, yp):
        return self._at_event("fixings_jacobian", self._fixj, t, y, yp)

    def switched(self, t, y, yp):
        return self._at_event("switched", self._sw, t, y, yp)

    def switched_active(self, t, y, yp):
        return self._at_event("switched_active", self._swa, t, y, yp)

    def switched_jacobian(self, t, y, yp):
        return self._at_event("switched_jacobian", self._swj, t, y, yp)

    def stored_curvature(self, t, y, yp):
        return self._at_event("stored_curvature", np.zeros(self.n), t, y, yp)

    # ---- states --------------------------------------------------------------------------
    def initialize(self, recorder):
        """Consistent state at the start time, then the blocks' initial mode decisions."""
        musts = [k for k, must in enumerate(self.musts) if must]
        guesses = [k for k, must in enumerate(self.musts) if not must]
        before = self.m.copy()
        self.y = forward_substitution(self, self.t0, self.y, self.yp)
        self.share_redundant_locks(self.t0, self.y, self.yp, before)
        self._record_changes(self.t0, before)
        y, yp = self._solve_keeping(self.t0, self.y, self.yp, musts,
                                    lambda hard: Problem(hard, guesses))
        y, yp = self.decide_modes(self.t0, y, yp, recorder, initial=True)
        self.y, self.yp = y, yp
        return y, yp

    def project(self, t, y, yp, keep_required=False):
        """The consistent state nearest (mass-weighted) to y after a mode change or an input's
        jump or kink, with the rates of all unknowns as they are just after t; with
        ``keep_required`` (at the start) the required initial values hold exactly."""
        diff = np.flatnonzero(self.compiled.differential)
        # a velocity's weight is its mass or inertia: the curvature of the stored (kinetic)
        # energy; any other unknown (a position) weighs its coefficient in the equations of
        # motion
        curvature = self.stored_curvature(t, y, yp)
        kinetic = (curvature > 0.0) & self.compiled.velocities
        weight = np.where(kinetic, curvature, self._masses(t, y, yp))[diff]
        floor = 1e-9 * (weight.max() if weight.size and weight.max() > 0 else 1.0)
        weight = np.maximum(weight, floor)
        hard = [k for k, must in enumerate(self.musts) if must] if keep_required else []
        reference = np.array(y)
        y, yp = self._solve_keeping(t, y, yp, hard, lambda kept: Problem(
            kept, [], reference=reference, reference_weight=weight))
        return y, rates_after(self, t, y, yp)

    def _masses(self, t, y, yp):
        """The mass of each unknown: the largest |dF/dy'| in its column over the equations of
        motion (an inertia's J, a mass's m; 1 for a position).

        A switched lock holds as d(w_B - w_F)/dt = 0, so its row weighs every velocity it ties by
        1; counting it would weigh a 0.5 kg*m^2 inertia as 1, and the projection onto the lock
        would then not conserve momentum (it made energy).  Such constraint rows count only for
        an unknown that no equation of motion weighs."""
        c = self.compiled
        j0 = self.jacobian(t, y, yp, 0.0)
        j1 = np.abs(self.jacobian(t, y, yp, 1.0) - j0)
        constraint_rows = np.array([label.startswith("constraint ")
                                    for _, label in c.equation_labels], dtype=bool)
        of_motion = ~constraint_rows[c.jac_rows]
        mass = np.zeros(self.n)
        np.maximum.at(mass, c.jac_cols[of_motion], j1[of_motion])
        any_row = np.zeros(self.n)
        np.maximum.at(any_row, c.jac_cols, j1)
        return np.where(mass > 0.0, mass, any_row)

    def _solve_keeping(self, t, y, yp, hard, problem_for):
        """solve_consistent with the required values ``hard``; required values implied by the
        others are left out of the solve and checked afterwards (a conflict names them)."""
        try:
            return solve_consistent(self, t, y, yp, problem_for(hard))
        except RedundantMusts as redundant:
            y, yp = solve_consistent(self, t, y, yp, problem_for(redundant.kept))
            values = self.fixings(t, y, yp)
            for k in redundant.dropped:
                scale = 1.0 + abs(values[k]) + float(np.max(np.abs(y)))
                if abs(values[k]) > 1e-8 * scale:
                    raise conflict(self, k, redundant.kept) from None
            return y, yp

    def restart_point(self, t, y, yp, rtol, atol):
        """(y, y') to restart the integrator from: consistent, with the rates of the algebraic
        unknowns filled in (IDA's predictor uses them).

        A state taken from the integrator's interpolation at a root satisfies F = 0 only to the
        interpolation's error, and IDA cannot start from algebraic unknowns that are off by
        more than its tolerances (its error test then fails at any step size).  Newton steps on
        F(t, y, y') = 0 for the algebraic unknowns and the differential rates, the differential
        unknowns kept (as IDA's own initial-condition calculation does), correct such a state;
        a state whose corrections are far inside the tolerances is left exactly as it is, so
        that an event function sitting at zero does not flicker in sign.  Then, differentiating
        F = 0 along the solution, F_z z' + F_x' x'' = -(F_t + F_x x') gives the algebraic
        rates z' (z algebraic, x differential); the left matrix is the index-1 one."""
        c = self.compiled
        algebraic = ~c.differential
        if not algebraic.any():
            return y, yp
        y, yp = np.array(y, dtype=float), np.array(yp, dtype=float)
        solve = self._index1_solver(t, y, yp)
        if solve is None:  # singular: restart from the state as it is
            return y, yp
        for _ in range(RESTART_NEWTON_STEPS):
            step = solve(-self.residual(t, y, yp))
            scale = rtol * np.abs(y[algebraic]) + atol[algebraic]
            if not np.all(np.isfinite(step)) or np.max(np.abs(step[algebraic]) / scale) < 0.01:
                break
            y[algebraic] += step[algebraic]
            yp[c.differential] += step[c.differential]
        delta = 1e-7 * (1.0 + abs(t))
        ahead = np.where(c.differential, y + delta * yp, y)
        change = (self.residual(t + delta, ahead, yp) - self.residual(t, y, yp)) / delta
        rates = solve(-change)
        if np.all(np.isfinite(rates)):
            yp[algebraic] = rates[algebraic]
        return y, yp

    def algebraic_tolerances(self, t, y, yp, atol):
        """Absolute tolerances with those of the algebraic unknowns carried over from the states
        they follow.

        An algebraic unknown z that follows the states x changes by dz = (dz/dx) dx, so an error
        the states' tolerances allow shows in z magnified by that gain (a stiff spring's torque
        k phi: by k).  Its tolerance is the gain times theirs, never below atol and at most
        LOOSEST_ALGEBRAIC_TOLERANCE times it: with the states' own, z's error test demands far
        more of the states than their tests do (a damper behind a stiff spring: 1,300,000
        residual evaluations for one second instead of 400); without the bound, the states'
        accuracy through a long run (a damping ratio read off the oscillation) suffers.
        The gains, dz/dx = -(M^-1 F_x) restricted to z (M the index-1 matrix), are estimated on
        three vectors of random signs scaled by the states' tolerances."""
        import scipy.sparse as sp

        c = self.compiled
        tolerances = np.array(atol, dtype=float)
        states = np.flatnonzero(c.differential)
        if states.size == 0 or states.size == self.n:
            return tolerances
        solve = self._index1_solver(t, y, yp)
        if solve is None:  # singular here: keep the tolerances as they are
            return tolerances
        j0 = self.jacobian(t, y, yp, 0.0)
        on_states = c.differential[c.jac_cols]
        state_column = np.cumsum(c.differential) - 1
        entries = (j0[on_states], (c.jac_rows[on_states], state_column[c.jac_cols[on_states]]))
        if self.n <= DENSE_INDEX1:
            f_x = np.zeros((self.n, states.size))
            np.add.at(f_x, entries[1], entries[0])
        else:
            f_x = sp.csc_matrix(entries, shape=(self.n, states.size))
        signs = np.random.default_rng(7).choice([-1.0, 1.0], size=(states.size, 3))
        change = solve(-(f_x @ (signs * tolerances[states, None])))
        gains = np.max(np.abs(change), axis=1)
        algebraic = ~c.differential
        if np.all(np.isfinite(gains)):
            loosest = LOOSEST_ALGEBRAIC_TOLERANCE * tolerances[algebraic]
            tolerances[algebraic] = np.clip(gains[algebraic], tolerances[algebraic], loosest)
        return tolerances

    @staticmethod
    def resolvable(t, yp, atol):
        """Absolute tolerances no finer than what the time's resolution lets an unknown be
        known to: an input rising at 4e6 Pa/s is known only to that rate times the spacing of
        floating-point numbers near t (1e-17 s near 0.1 s, 6e-11 Pa), and below that IDA's
        error test can never pass (it stops with max_num_steps)."""
        resolution = TIME_RESOLUTION * max(abs(t), 1.0)
        return np.maximum(atol, resolution * np.abs(yp))

    def _index1_values(self, t, y, yp):
        """The entries (at the Jacobian's positions) of the index-1 matrix: dF/dz for the
        algebraic unknowns z and dF/dx' for the differential ones x."""
        c = self.compiled
        j0 = self.jacobian(t, y, yp, 0.0)
        j1 = self.jacobian(t, y, yp, 1.0) - j0
        return np.where(c.differential[c.jac_cols], j1, j0)

    def _index1_matrix(self, t, y, yp):
        """The index-1 matrix, sparse."""
        import scipy.sparse as sp

        c = self.compiled
        return sp.csc_matrix((self._index1_values(t, y, yp), (c.jac_rows, c.jac_cols)),
                             shape=(self.n, self.n))

    def _index1_solver(self, t, y, yp):
        """A solve with the index-1 matrix, factored once; None when it is singular.  Dense
        up to DENSE_INDEX1 unknowns, where that is faster than a sparse factorisation."""
        import scipy.linalg
        import scipy.sparse.linalg as spla

        if self.n > DENSE_INDEX1:
            try:
                return spla.splu(self._index1_matrix(t, y, yp)).solve
            except RuntimeError:
                return None
        c = self.compiled
        matrix = np.zeros((self.n, self.n))
        np.add.at(matrix, (c.jac_rows, c.jac_cols), self._index1_values(t, y, yp))
        factors = scipy.linalg.lu_factor(matrix, check_finite=False)
        if not np.all(np.abs(np.diag(factors[0])) > 0.0):
            return None
        return lambda b: scipy.linalg.lu_solve(factors, b, check_finite=False)

    def decide_modes(self, t, y, yp, recorder, initial=False):
        """Run every block's transition rule on one consistent state until no mode changes.

        All blocks decide on the same state, then the state is projected onto the new modes
        and they decide again.  The iteration is bounded: after MAX_MODE_ITERATIONS rounds
        the run ends with an error that names the blocks, the modes that flip and the
        quantities they decide on."""
        if not self.deciders:
            return y, yp
        flips = {}  # mode index: the values it took
        before_projection = None
        for _ in range(MAX_MODE_ITERATIONS):
            observed = self.observe(t, y, yp)
            if before_projection is not None:
                self._book_projection_loss(t, y, before_projection, observed)
            changes = []
            for path, component in self.deciders:
                new = component.transition(ModeState(self, path, t, observed, initial))
                for name, value in (new or {}).items():
                    index = self.mode_index[(path, name)]
                    if float(value) != self.m[index]:
                        changes.append((index, path, name, self.m[index], float(value)))
            if not changes:
                return y, yp
            before = self.m.copy()
            for index, path, name, old, new in changes:
                self.m[index] = new
            self.hold_simultaneous_breakaways(t, y, yp, before, observed)
            self.share_redundant_locks(t, y, yp, before)
            self._record_changes(t, before)
            for index in np.flatnonzero(self.m != before):
                flips.setdefault(index, []).extend([before[index], self.m[index]])
            if not initial:
                before_projection = (y.copy(), yp.copy())
            y, yp = self.project(t, y, yp, keep_required=initial)
        raise self.failure(self._unsettled(t, y, yp, flips), recorder)

    def _unsettled(self, t, y, yp, flips):
        """The error text for a mode iteration that does not settle: each block whose modes
        flip, with the values they flip between and the quantities its rule decides on."""
        observed = self.observe(t, y, yp)
        blocks = {}
        for index, values in flips.items():
            path, name, _, log, labels = self.compiled.modes[index]
            modes = blocks.setdefault(path, [])
            if log or labels:  # an internal flag is not named
                shown = list(dict.fromkeys(_label(self.compiled, index, v) for v in values))
                modes.append(f"{name} {FLIPS.join(shown)}")
        parts = []
        for path, modes in blocks.items():
            component = self.components[path]
            text = path + (": " + ", ".join(modes) if modes else "")
            if hasattr(component, "mode_quantities"):
                state = ModeState(self, path, t, observed, False)
                text += " (" + ", ".join(
                    f"{what} {value:.3g}" + (f" {unit}" if unit else "") for what, value, unit
                    in component.mode_quantities(state)) + ")"
            parts.append(text)
        return (f"mode iteration at t = {t:.6g} s did not settle: the modes of these blocks "
                f"keep flipping: {'; '.join(parts)}")

    def _book_projection_loss(self, t, y, before_projection, observed):
        """Book the energy of the jump that a projection after a mode change made (y the state
        after it, ``observed`` its observed quantities; both stored energies counted with the
        new modes: a stored energy that the mode change itself redefines, a hard stop's contact
        spring, is not a loss).

        A clutch locks with its slip inside the velocity band, not exactly at zero, and the
        projection onto the lock is an impulse.  An impulse that changes the velocities by dv
        dissipates 1/2 dv^T M dv (Carnot's theorem for a plastic impact; M the inertias and
        masses): with E the stored energy and y0 the state before, that is
        (E(y) - 2 E(y0) + E(2 y0 - y)) / 2, exact for E quadratic in the velocities.  The energy
        that the jump adds to the store and to the heat, E(y) - E(y0) + loss, is the work of
        the impulse on the sources that hold a velocity (zero when no velocity source is in the
        impulse's path)."""
        y0, yp0 = before_projection
        column = self.compiled.energy_columns[0]
        stored_before = self.observe(t, y0, yp0)[column]
        stored_after = observed[column]
        mirrored = self.observe(t, 2.0 * y0 - y, yp0)[column]
        loss = max(0.0, 0.5 * (stored_after - 2.0 * stored_before + mirrored))
        supplied, dissipated = self.compiled.accumulators
        y[dissipated] += loss
        y[supplied] += stored_after - stored_before + loss

    def _record_changes(self, t, before):
        from ..events import Event, cause_of

        for index in np.flatnonzero(self.m != before):
            path, name, _, log, labels = self.compiled.modes[index]
            if log or labels:  # internal flags change silently
                self.events.append(Event(
                    float(t), path, name, _label(self.compiled, index, before[index]),
                    _label(self.compiled, index, self.m[index]),
                    cause_of(self, t, path, before, self.m)))

    def share_redundant_locks(self, t, y, yp, before):
        """Locks whose velocity constraint the others already impose carry no torque.

        Blocks that can share a lock (``share_modes`` / ``carry_modes`` and ``holds_lock``) are
        all relieved, then re-locked one at a time, those that carried before first, each only
        if its constraint is independent of the equations and of the locks taken so far.  The
        rule: the locks that hold first carry the torque; a redundant one carries none until
        they let go (its constraint is tested again at every event), so two clutches in series
        or a clutch parallel to a gear path never make the equations singular."""
        candidates = [(path, comp) for path, comp in self.sharers
                      if self._holds(comp, path, self.m)]
        if not candidates:
            return
        # a lock that was relieved and now claims the torque itself goes first
        claimed = [item for item in candidates if self._carried(item, self.m)
                   and self._in_modes(item, before, item[1].share_modes)]
        for path, comp in candidates:
            self._set_modes(path, comp.share_modes)
        from .initialize import constraint_matrix

        accepted = [constraint_matrix(self, t, y, yp)]
        rank = np.linalg.matrix_rank(accepted[0])
        sw_j = self.switched_jacobian(t, y, yp)
        c = self.compiled
        carried_before = [item for item in candidates if self._carried(item, before)]
        ordered = claimed + [item for item in carried_before if item not in claimed]
        ordered += [item for item in candidates if item not in ordered]
        for path, comp in ordered:
            row = np.zeros((1, accepted[0].shape[1]))
            select = c.sw_rows == self.switched_index[path]
            np.add.at(row[0], c.sw_cols[select], sw_j[select])
            trial = np.vstack(accepted + [row])
            if np.linalg.matrix_rank(trial) > rank:
                accepted.append(row)
                rank += 1
                self._set_modes(path, comp.carry_modes)

    def hold_simultaneous_breakaways(self, t, y, yp, before, observed):
        """Locks that break away together where their slipping together leaves a motion
        undetermined (two clutches in series with no inertia between them): only the one that
        passes the least torque slipping (its kinetic capacity) slips; the others stay locked.

        They are locked again one at a time, the largest kinetic capacity first (on a tie, the
        one later in the model), until the equations are regular.  This is what a small inertia
        between them would do: the clutch whose friction is weaker slips, and the others carry
        its kinetic torque, below their static limits, which the torque had just reached."""
        released = [(path, comp) for path, comp in self.sharers
                    if self._holds(comp, path, before) and not self._holds(comp, path, self.m)]
        if len(released) < 2 or self._regular(t, y, yp):
            return
        order = {path: k for k, path in enumerate(self.components)}
        capacity = {path: comp.slip_capacity(ModeState(self, path, t, observed, False))
                    for path, comp in released}
        released.sort(key=lambda item: (-capacity[item[0]], -order[item[0]]))
        decided = self.m.copy()
        for path, _ in released[:-1]:
            for (owner, _), index in self.mode_index.items():
                if owner == path:
                    self.m[index] = before[index]
            if self._regular(t, y, yp):
                return
        self.m[:] = decided  # the break-aways are not the cause: the projection reports it

    def _regular(self, t, y, yp):
        """Whether the equations and the active switched constraints have full row rank."""
        import scipy.sparse as sp

        from .initialize import equations_and_constraints, independent_rows

        rows = equations_and_constraints(self, t, y, yp)
        return independent_rows(rows, sp.csr_matrix((0, rows.shape[1]))) is not None

    def _holds(self, component, path, modes):
        return component.holds_lock(lambda name: modes[self.mode_index[(path, name)]])

    def _carried(self, item, modes):
        return self._in_modes(item, modes, item[1].carry_modes)

    def _in_modes(self, item, modes, values):
        path = item[0]
        return all(modes[self.mode_index[(path, n)]] == v for n, v in values.items())

    def _set_modes(self, path, values):
        for name, value in values.items():
            self.m[self.mode_index[(path, name)]] = float(value)

    def handle_event(self, t, y, yp, recorder):
        """Modes decided at an event (the state is projected when a mode changes; an event that
        changes nothing restarts from the state as it is, so that a state sitting on an event
        function's zero is not nudged back and forth across it)."""
        return self.decide_modes(t, np.array(y), np.array(yp), recorder)

    def violated_guard(self, t, y, yp, at_root=False):
        """(block, message) of the first guard of a block violated (at a root: reached), or
        None."""
        if not self.compiled.guards:
            return None
        g = self.roots(t, y, yp)[self.n_zero_crossings:]
        for value, guard in zip(g, self.compiled.guards):
            if value > 0 or (at_root and value > -1e-9 * (1.0 + abs(value))):
                return guard
        return None

    def check_guards(self, t, y, yp, recorder, at_root=False):
        """Stop with an error when a guard of a block is violated (at a root: reached)."""
        guard = self.violated_guard(t, y, yp, at_root)
        if guard is not None:
            path, message = guard
            raise self.failure(f"{path}: {message} at t = {t:.6g} s", recorder)

    def failure(self, message, recorder):
        partial = recorder.result() if recorder is not None else None
        return SimulationError(message, partial)


def _label(compiled, index, value):
    labels = compiled.modes[index][4]
    if labels and int(value) in labels:
        return labels[int(value)]
    return f"{value:g}"


def bind_parameters(compiled, flat):
    p = np.zeros(compiled.n_parameters)
    derived_cache = {}
    for path, name, size, offset in compiled.parameters:
        component = flat.leaves[path]
        if name.startswith("~"):
            if path not in derived_cache:
                derived_cache[path] = component.derived_parameters()
            value = derived_cache[path][name[1:]]
        else:
            value = component.values[name]
        if size is None:
            p[offset] = float(value)
        else:
            values = np.asarray(value, dtype=float).ravel()
            if values.size != size:
                raise SimulationError(f"{path}.{name}: size changed from {size} to {values.size}")
            p[offset:offset + size] = values
    return p
