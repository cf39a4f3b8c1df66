"""One BLAS/OpenMP thread where the kit computes a number it stores or compares.

A multi-threaded BLAS splits a matrix product into blocks and sums them in an order that
depends on the thread count, so the last bit of a DMP fit changes between one and two threads;
a contact simulation driven by that primitive amplifies the bit into another peak force, or
another outcome. The kit's matrices are small (hundreds of kernels), where one thread costs
little, so the functions that compute fits, rollouts and simulations run under
:func:`single_threaded` whatever ``OMP_NUM_THREADS`` says. Limits nest and are restored on exit.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TypeVar

__all__ = ["single_threaded"]

F = TypeVar("F", bound=Callable)


def single_threaded(func: F) -> F:
    """Run ``func`` with every loaded BLAS and OpenMP library limited to one thread.

    The limit is taken when the call starts, so libraries loaded earlier in the process (numpy's
    and scipy's OpenBLAS, torch's OpenMP) are all covered; it costs about a millisecond a call,
    so decorate whole fits and simulations, not per-sample steps.
    """

    @functools.wraps(func)
    def limited(*args, **kwargs):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1):
            return func(*args, **kwargs)

    return limited  # type: ignore[return-value]
