"""One thread for the numerical libraries while a model simulates.

The matrices of a simulation are small (a consistent initialisation, an event's projection,
a sparse factorisation of a few thousand unknowns): OpenBLAS and OpenMP threads only spin on
them, and on a busy machine a 100 x 100 solve then takes 60 ms instead of 0.1 ms.  Simulating
runs inside ``single_threaded()``, which limits them to one thread and restores them after.
"""

import functools


@functools.lru_cache(maxsize=1)
def _controller():
    # created once the SUNDIALS libraries are loaded, so that their OpenMP is controlled too
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def single_threaded():
    """A context in which BLAS and OpenMP use one thread."""
    return _controller().limit(limits=1)
