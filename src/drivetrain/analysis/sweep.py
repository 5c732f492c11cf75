"""Parameter sweeps: many variants of one model, in local worker processes or on Dask.

    sweep = dt.sweep(model, {"d.damping_coefficient": [0.1, 0.2, 0.3]}, stop_time=2.0)
    sweep[0]["J.w"]               # variant 0's full SimulationResult
    sweep.to_dataframe()          # one row per variant: parameters, status, error, final values

How the work is shared out.  The model is compiled once, here, before anything is sent.  The
model is then pickled together with its compiled system (the equations, the generated code and
its structure key) and that one payload goes to every worker: for local processes once per
process, for Dask once per worker (``client.scatter``).  A worker calls ``model.compile()``,
which finds the compiled system under its structure key and compiles nothing; every variant
only sets numbers with ``model.set`` and calls ``model.simulate``.  A variant that changes an
option (a structural parameter) gets its own compiled system, also built here before sending.

On another machine the worker needs the same drivetrain version (the structure key includes a
fingerprint of the package: another version compiles afresh, correctly but slowly).  The machine
code of the generated functions is cached in ``DRIVETRAIN_CACHE``: a worker that shares that
folder with the client (or has run the model before) loads it; one that does not compiles it
once, on its first variant.

A variant that fails (a bad value, a simulation error) gives a row with its error; the other
variants go on.
"""

import hashlib
import itertools
import os
import pickle
import sys
import threading
import time

from ..errors import ModelError, SimulationError
from ._parameters import declaration_of, is_structural, values_restored


def sweep(model, variants, *, client=None, processes=None, log=None, progress=True,
          **settings):
    """Simulate ``model`` once per variant and collect the results (a ``SweepResult``).

    ``variants``: a dict of parameter path -> list of values (every combination: the full grid,
    the last name varying fastest), or a list of dicts (given points, e.g. Monte Carlo draws).
    Values are written as in model files (numbers in the default unit, or strings with units).
    ``client``: a ``dask.distributed.Client``; the variants run on its cluster.  Otherwise they
    run in ``processes`` local worker processes (default: one per CPU; 1 runs them here).
    ``log``: what each result keeps (as in ``simulate``; default the model's ``log``).
    ``progress``: a progress bar on stderr (on a terminal).  Other keywords are simulation
    settings (``stop_time``, ``solver``, ...), as ``simulate`` takes them.
    """
    points = variant_points(variants)
    model.settings(**settings)  # unknown or invalid settings fail here, not in every variant
    payloads, groups = _payloads(model, points)
    jobs = []  # (payload index, [(index, values)]) in batches
    workers = _worker_count(client, processes)
    size = max(1, len(points) // (workers * 8))
    for payload_index, members in groups.items():
        for start in range(0, len(members), size):
            jobs.append((payload_index, [(i, points[i]) for i in members[start:start + size]]))
    bar = SweepProgress(len(points)) if progress and sys.stderr.isatty() else None
    if client is not None:
        outcomes = _run_on_dask(client, payloads, jobs, log, settings, bar)
    elif workers == 1:
        outcomes = []
        for payload_index, items in jobs:
            outcomes.extend(run_variants(payloads[payload_index], items, log, settings))
            if bar:
                bar.add(outcomes[-len(items):])
    else:
        outcomes = _run_locally(workers, payloads, jobs, log, settings, bar)
    if bar:
        bar.close()
    outcomes.sort(key=lambda outcome: outcome.index)
    return SweepResult(points, outcomes)


def variant_points(variants):
    """The list of variants (dicts of parameter path -> value) that ``variants`` describes."""
    if isinstance(variants, dict):
        names = list(variants)
        lists = []
        for name in names:
            values = variants[name]
            if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
                raise ModelError(f"sweep: the values of {name!r} must be a list, got {values!r}")
            values = list(values)
            if not values:
                raise ModelError(f"sweep: {name!r} has an empty list of values")
            lists.append(values)
        return [dict(zip(names, combination)) for combination in itertools.product(*lists)]
    if isinstance(variants, (list, tuple)):
        for k, point in enumerate(variants):
            if not isinstance(point, dict):
                raise ModelError(f"sweep: variant {k} must be a dict of parameter -> value, got "
                                 f"{point!r}")
        return [dict(point) for point in variants]
    raise ModelError("sweep: variants must be a dict of parameter -> list of values (a grid) or "
                     f"a list of dicts (given points), got {type(variants).__name__}")


def _worker_count(client, processes):
    if client is not None:
        return max(1, sum(client.nthreads().values()))
    if processes is None:
        return os.cpu_count() or 1
    if isinstance(processes, bool) or not isinstance(processes, int) or processes < 1:
        raise ModelError(f"sweep: processes must be a whole number >= 1, got {processes!r}")
    return processes


# ---- payloads: the pickled, compiled model per structure ---------------------------------------
def _structural(model, path):
    return is_structural(declaration_of(model, path, "sweep"))


def _payloads(model, points):
    """(payloads, {payload index: [variant indices]}): the variants grouped by the values of
    their structural parameters, each group's model compiled here and pickled."""
    structural = sorted({path for point in points for path in point
                         if _structural(model, path)})
    groups = {}
    keys = {}
    for index, point in enumerate(points):
        key = repr([(path, point.get(path)) for path in structural])
        groups.setdefault(keys.setdefault(key, len(keys)), []).append(index)
    model.compile().load()  # the machine code too: it travels with the pickle
    base = pickle.dumps(model)
    payloads = []
    for members in groups.values():
        first = points[members[0]]
        changes = [(path, first[path]) for path in structural if path in first]
        if not changes:
            payloads.append(Payload(base))
            continue
        variant = pickle.loads(base)
        try:
            for path, value in changes:
                variant.set(path, value)
            variant.compile().load()
        except ModelError:
            pass  # each variant of the group reports the error itself
        payloads.append(Payload(pickle.dumps(variant)))
    return payloads, groups


class Payload:
    """A pickled model and the digest that names it in the workers' cache."""

    def __init__(self, data):
        self.data = data
        self.digest = hashlib.sha256(data).hexdigest()


_local = threading.local()


def _model_for(payload):
    """The unpickled model of a payload, once per worker thread; its compiled system is found
    by its structure key (no recompiling) and its generated code loaded."""
    cache = getattr(_local, "models", None)
    if cache is None:
        cache = _local.models = {}
    model = cache.get(payload.digest)
    if model is None:
        model = pickle.loads(payload.data)
        try:
            model.compile().load()
        except ModelError:
            pass  # each variant reports it
        cache[payload.digest] = model
    return model


# ---- running variants ---------------------------------------------------------------------------
class Outcome:
    """What one variant gave: its result (or the partial result of a failed run) and error."""

    def __init__(self, index, values, result, error, seconds):
        self.index, self.values = index, values
        self.result, self.error, self.seconds = result, error, seconds

    @property
    def ok(self):
        return self.error is None


def run_variants(payload, items, log, settings):
    """Run ``items`` ([(index, {path: value})]) on the payload's model, one after the other."""
    model = _model_for(payload)
    return [_run_one(model, index, values, log, settings) for index, values in items]


def _run_one(model, index, values, log, settings):
    started = time.perf_counter()
    try:
        with values_restored(model, [p for p in values if isinstance(p, str) and "." in p]):
            for path, value in values.items():
                model.set(path, value)
            result, error = model.simulate(log=log, **settings), None
    except SimulationError as problem:
        result, error = problem.partial_result, str(problem)
    except ModelError as problem:
        result, error = None, str(problem)
    except Exception as problem:  # noqa: BLE001 - a variant's failure must not stop the sweep
        result, error = None, f"{type(problem).__name__}: {problem}"
    return Outcome(index, values, result, error, time.perf_counter() - started)


def _run_locally(workers, payloads, jobs, log, settings, bar):
    import concurrent.futures

    outcomes = []
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_variants, payloads[p], items, log, settings)
                   for p, items in jobs]
        for future in concurrent.futures.as_completed(futures):
            batch = future.result()
            outcomes.extend(batch)
            if bar:
                bar.add(batch)
    return outcomes


def _run_on_dask(client, payloads, jobs, log, settings, bar):
    from distributed import as_completed

    scattered = client.scatter(payloads, broadcast=True)
    futures = [client.submit(run_variants, scattered[p], items, log, settings, pure=False)
               for p, items in jobs]
    outcomes = []
    for future in as_completed(futures):
        batch = future.result()
        outcomes.extend(batch)
        if bar:
            bar.add(batch)
    return outcomes


class SweepProgress:
    """A one-line count of finished variants on stderr; cleared at the end."""

    WIDTH = 30

    def __init__(self, total, stream=None):
        self.total, self.done, self.failed = total, 0, 0
        self.stream = stream or sys.stderr

    def add(self, outcomes):
        self.done += len(outcomes)
        self.failed += sum(1 for o in outcomes if not o.ok)
        filled = int(round(self.WIDTH * self.done / max(1, self.total)))
        failed = f", {self.failed} failed" if self.failed else ""
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.WIDTH - filled)}] "
                          f"{self.done}/{self.total} variants{failed} ")
        self.stream.flush()

    def close(self):
        self.stream.write("\r" + " " * (self.WIDTH + 40) + "\r")
        self.stream.flush()


# ---- results ------------------------------------------------------------------------------------
class SweepResult:
    """The variants of a sweep and what each gave, in the order of the variants."""

    def __init__(self, variants, outcomes):
        self.variants = variants
        self._outcomes = outcomes

    def __len__(self):
        return len(self._outcomes)

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def __getitem__(self, index):
        """The full SimulationResult of variant ``index`` (for a failed run: the results up to
        the failure; a variant that never started raises its error)."""
        outcome = self._outcomes[index]
        if outcome.result is None:
            raise ModelError(f"sweep variant {outcome.index} ({_describe(outcome.values)}) "
                             f"failed: {outcome.error}")
        return outcome.result

    @property
    def errors(self):
        """{variant index: error message} of the variants that failed."""
        return {o.index: o.error for o in self._outcomes if not o.ok}

    def to_dataframe(self, final=None, summaries=None):
        """One row per variant: its parameter values, ``status`` (``ok``/``failed``),
        ``error``, ``seconds`` (its wall time), and summary values.

        ``final``: variable names whose value at the end of the run becomes a column (default:
        every logged variable); ``summaries``: {column: function(result) -> number}.  A failed
        run's summaries come from its results up to the failure, where there are any.
        """
        import numpy as np
        import pandas as pd

        if final is None:
            first = next((o.result for o in self._outcomes if o.result is not None), None)
            final = list(first.names) if first is not None else []
        rows = []
        for outcome in self._outcomes:
            row = dict(outcome.values)
            row["status"] = "ok" if outcome.ok else "failed"
            row["error"] = outcome.error or ""
            row["seconds"] = outcome.seconds
            result = outcome.result
            for name in final:
                has = result is not None and len(result) and name in result
                row[name] = float(result[name][-1]) if has else np.nan
            for column, function in (summaries or {}).items():
                try:
                    row[column] = float(function(result)) if result is not None else np.nan
                except Exception:  # noqa: BLE001 - a summary that cannot be taken is missing
                    row[column] = np.nan
            rows.append(row)
        return pd.DataFrame(rows)


def _describe(values):
    return ", ".join(f"{k}={v!r}" for k, v in values.items())
