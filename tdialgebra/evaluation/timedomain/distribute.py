"""Chunks of a simulation or of a processed combination as independent tasks for any ``map``-like executor.

The time domain is chunked by construction (:mod:`.simulate`: counter-based noise on fixed block grids;
:mod:`.process`: output samples [i0, i1) from the input window [i0 - halo, i1 + halo)), so every chunk is a
pure function of (configuration, i0, i1) and of its input window, byte-identical for any chunking. This
module turns a series into such tasks and runs them through ``executor(func, items)`` (the builtin
:func:`map` in-process, or a Dask client's map from :mod:`tdialgebra.cli.scheduler`; this module never
imports Dask), yielding ``(i0, values)`` *in order*.

Writing. Only the caller writes: it consumes the iterator and writes each chunk into the output file as it
arrives, in order, from one process (the client). HDF5 has no safe concurrent writers without MPI
(parallel HDF5) or SWMR's one-writer rule, so the workers never write; they return arrays. Memory stays
bounded by the executor's in-flight window times the chunk size. Inputs are read by the workers themselves
(``source(w0, w1)``, e.g. an HDF5 file opened read-only on each worker), so the client ships no data.

Large read-only objects (the light-time provider inside a configuration or a processor: ~10 MB per year of
orbit) are given to ``share(obj)`` once (a Dask scatter, broadcast to every worker) instead of being
pickled into every task; in-process ``share`` is the identity.

Chunk boundaries are aligned to the grids of the fixed blocks (the secondary-noise FIR blocks of
:data:`.simulate.SEC_BLOCK` samples, the processor's node blocks of :data:`.process.NODE_BLOCK` nodes, i.e.
``NODE_BLOCK x node_step`` samples) so that no block is computed by two tasks (bar the few nodes an
interpolation stencil reaches across a boundary).

>>> chunk_bounds(10, 4)
[(0, 4), (4, 8), (8, 10)]
"""

import copy

from orbits.base.errors import InputError
from tdialgebra.evaluation.timedomain.process import NODE_BLOCK
from tdialgebra.evaluation.timedomain.simulate import SEC_BLOCK, simulate_chunk

#: Default chunk lengths [samples]: 2^20 (3 days at 4 Hz; 6 links x 8 MB per chunk).
SIMULATE_CHUNK = 4 * SEC_BLOCK
PROCESS_CHUNK = 1 << 20


def _identity(obj):
    return obj


def chunk_bounds(n, chunk, start=0, stop=None, align=1):
    """[(i0, i1), ...] covering [start, stop) (default [0, n)) in chunks of ``chunk`` samples, rounded up to a
    multiple of ``align``; interior boundaries fall on multiples of the (rounded) chunk length."""
    stop = n if stop is None else int(stop)
    start = int(start)
    if isinstance(chunk, bool) or int(chunk) != chunk or chunk < 1:
        raise InputError(f"chunk must be a positive number of samples, got {chunk!r}")
    if not 0 <= start <= stop <= n:
        raise InputError(f"start/stop must satisfy 0 <= start <= stop <= {n}, got {start}, {stop}")
    size = -(-int(chunk) // align) * align
    first = (start // size + 1) * size
    edges = [start] + list(range(first, stop, size)) + [stop]
    return [(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def _simulate_task(args):
    config, i0, i1 = args
    return i0, simulate_chunk(config, i0, i1)


def _auto_align(chunk, block, align):
    """Round chunks up to the block grid when they are at least half a block (no block computed twice);
    smaller chunks are kept as asked (tests, tiny runs)."""
    if align is not None:
        return align
    return block if 2 * chunk >= block else 1


def simulate_chunks(config, chunk=SIMULATE_CHUNK, executor=map, share=_identity, align=None):
    """Yield ``(i0, {link: y[i0:i1]})`` for the whole simulation ``config``, in order.

    Each chunk is :func:`.simulate.simulate_chunk` on a worker; the result is the same bytes for any chunk,
    executor or worker count (the module docstring). ``chunk`` is rounded up to a multiple of ``align``
    (default: the FIR block when chunk is at least half a block, so that no block is filtered twice; else 1).
    Any value gives the same bytes.
    """
    shared = share(config)
    align = _auto_align(chunk, SEC_BLOCK, align)
    tasks = [(shared, i0, i1) for i0, i1 in chunk_bounds(config.n, chunk, align=align)]
    yield from executor(_simulate_task, tasks)


def _process_task(args):
    processor, source, i0, i1 = args
    processor = copy.copy(processor)
    processor._blocks = {}  # a cache of its own: tasks on threads of one worker share the processor
    w0, w1 = processor.window(i0, i1)
    return i0, processor.chunk(source(w0, w1), w0, i0, i1)


def process_chunks(processor, source, chunk=PROCESS_CHUNK, start=None, stop=None, executor=map, share=_identity):
    """Yield ``(i0, output[i0:i1])`` of a :class:`.process.Processor` over [start, stop), in order.

    source : picklable callable ``source(w0, w1) -> {link: y[w0:w1]}`` run on the workers (e.g. reading a
        file); the window is :meth:`.process.Processor.window`. Equal, bit for bit, to
        :meth:`.process.Processor.run` (the processor's chunk entry point is chunk-exact).
    """
    light = copy.copy(processor)
    light._blocks = {}  # not shipped: each task builds the offset blocks of its own chunk
    shared = share(light)
    start = 0 if start is None else start
    align = _auto_align(chunk, NODE_BLOCK * int(getattr(processor, "node_step", 1)), None)
    tasks = [(shared, source, i0, i1) for i0, i1 in chunk_bounds(processor.n, chunk, start, stop, align=align)]
    yield from executor(_process_task, tasks)


class ArraySource:
    """In-memory input for :func:`process_chunks` (tests, small runs): {link: array} -> windows."""

    def __init__(self, data):
        self.data = data

    def __call__(self, w0, w1):
        return {link: v[w0:w1] for link, v in self.data.items()}


def _drain(chunks, write, progress):
    for i0, values in chunks:
        write(i0, values)
        if progress is not None:
            first = values if not isinstance(values, dict) else next(iter(values.values()))
            progress.update(len(first))


def run_simulation(config, write, chunk=SIMULATE_CHUNK, executor=map, share=_identity, progress=None):
    """:func:`simulate_chunks` into ``write(i0, {link: y})``, called in order by this process only."""
    _drain(simulate_chunks(config, chunk, executor, share), write, progress)


def run_processor(processor, source, write, chunk=PROCESS_CHUNK, executor=map, share=_identity, progress=None):
    """:func:`process_chunks` into ``write(i0, values)``, called in order by this process only."""
    _drain(process_chunks(processor, source, chunk, executor=executor, share=share), write, progress)
