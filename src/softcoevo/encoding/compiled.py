"""Compile a neat-python genome into a fast program with neat's exact network semantics.

* Feed-forward (``neat.nn.FeedForwardNetwork``): the nodes that feed an output through enabled
  connections are evaluated in topological order, each as ``act(bias + response * sum(links))``
  with the links summed left to right in genome order, over numpy arrays holding every query
  point at once.
* Recurrent (``neat.nn.RecurrentNetwork``, the authors' networks): every evaluated node reads the
  previous query's node values and the current inputs (two buffers), nodes without an enabled
  incoming connection stay 0.0, and the state carries over from query to query. A node outside
  any cycle is computed for all queries at once (numpy sums in neat's order, activations through
  the same libm calls: ``activations.EXACT``); only the nodes of a cycle (the output self-loops,
  evolved recurrent links) run a generated Python loop over the queries. The result is
  bit-identical to querying RecurrentNetwork in order; ``square``/``cube`` overflow gives +-inf
  where neat raises OverflowError (study-setup.md section 4, "Hazard").
  ``run_recurrent`` hands the program to the native evaluator (``native.py``, same arithmetic in
  C++) whenever it can run there, and takes the Python path described here otherwise.

Only the ``sum`` aggregation is supported (the study's configs use nothing else).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from functools import lru_cache
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .activations import EXACT, SCALAR, VECTOR
from .native import to_native
from .. import _cppn

__all__ = ["CompiledGenome", "CompiledNode", "compile_genome", "evaluate_feedforward", "run_recurrent"]


class CompiledNode(NamedTuple):
    """One evaluated node: value = activation(bias + response * sum(src_value * weight))."""

    key: int
    activation: str
    bias: float
    response: float
    sources: tuple[int, ...]
    weights: tuple[float, ...]


@dataclass(frozen=True)
class CompiledGenome:
    """The part of a genome that determines its outputs, in evaluation order.

    ``nodes`` is topologically ordered for feed-forward programs; for recurrent ones it holds
    every node with an enabled incoming connection (``zero_nodes`` are relevant nodes without
    one, whose value neat keeps at 0.0).
    """

    genome_key: object
    num_inputs: int
    output_keys: tuple[int, ...]
    nodes: tuple[CompiledNode, ...]
    recurrent: bool
    zero_nodes: frozenset[int] = frozenset()


def _genome_error(genome_key: object, msg: str) -> ValueError:
    return ValueError(f"genome {genome_key!r}: {msg}")


def compile_genome(genome: object, genome_config: object, *, recurrent: bool) -> CompiledGenome:
    """Extract the output-relevant network of ``genome`` under ``genome_config``.

    ``recurrent=False`` follows FeedForwardNetwork.create and rejects cyclic genomes (neat would
    silently return 0.0 for outputs behind a cycle); ``recurrent=True`` follows
    RecurrentNetwork.create. Raises ValueError naming the genome key when the genome does not fit
    the config (wrong input or output counts, dangling connections, unknown activation or
    aggregation).
    """
    try:
        gkey, nodes, connections = genome.key, genome.nodes, genome.connections  # type: ignore[attr-defined]
    except AttributeError:
        raise TypeError(f"genome must be a neat DefaultGenome, got {type(genome).__name__}") from None
    try:
        n_in = int(genome_config.num_inputs)  # type: ignore[attr-defined]
        n_out = int(genome_config.num_outputs)  # type: ignore[attr-defined]
    except AttributeError:
        raise TypeError(
            f"genome_config must be a neat DefaultGenomeConfig, got {type(genome_config).__name__}"
        ) from None
    output_keys = tuple(range(n_out))

    missing = [k for k in output_keys if k not in nodes]
    if missing:
        raise _genome_error(
            gkey,
            f"has no output node(s) {missing}; the config expects {n_out} outputs and {n_in} "
            f"inputs (is it a genome of the other CPPN population?)",
        )

    incoming: dict[int, tuple[list[int], list[float]]] = {}  # node -> (sources, weights)
    for (i, o), cg in connections.items():
        if cg.enabled:
            e = incoming.get(o)
            if e is None:
                incoming[o] = ([i], [cg.weight])
            else:
                e[0].append(i)
                e[1].append(cg.weight)

    # Nodes that feed an output through enabled connections (neat evaluates the same set, or a
    # superset that cannot influence the outputs), in topological order by an iterative DFS;
    # meeting a node still on the stack means a cycle. The links met are validated on the way
    # (links elsewhere cannot influence the outputs; neat ignores them too).
    no_links: tuple[list[int], list[float]] = ([], [])
    order: list[int] = []
    state: dict[int, int] = {}
    cyclic: set[int] = set()
    for root in output_keys:
        if root in state:
            continue
        state[root] = 1
        stack = [(root, iter(incoming.get(root, no_links)[0]))]
        while stack:
            node, it = stack[-1]
            for i in it:
                if i < 0:
                    if i < -n_in:
                        raise _connection_error(gkey, (i, node), n_in, nodes)
                    continue
                st = state.get(i)
                if st is None:
                    if i not in nodes:
                        raise _connection_error(gkey, (i, node), n_in, nodes)
                    state[i] = 1
                    stack.append((i, iter(incoming.get(i, no_links)[0])))
                    break
                if st == 1:
                    cyclic.add(i)
            else:
                stack.pop()
                state[node] = 2
                order.append(node)

    if recurrent:
        keys = sorted(k for k in order if k in incoming)
        zero = frozenset(k for k in order if k not in incoming)
    else:
        if cyclic:
            raise _genome_error(
                gkey,
                f"has recurrent connections (through nodes {sorted(cyclic)}); feed-forward "
                "evaluation is undefined (neat's FeedForwardNetwork would silently skip them): "
                "use mode='authors'",
            )
        keys, zero = order, frozenset()
    compiled = []
    for k in keys:
        ng = nodes[k]
        act = ng.activation
        if act not in SCALAR or ng.aggregation != "sum":
            if act not in SCALAR:
                raise _genome_error(gkey, f"node {k} has unknown activation {act!r}")
            raise _genome_error(
                gkey, f"node {k} has aggregation {ng.aggregation!r}; only 'sum' is supported"
            )
        srcs, ws = incoming.get(k, no_links)
        compiled.append(CompiledNode(k, act, ng.bias, ng.response, tuple(srcs), tuple(ws)))
    return CompiledGenome(gkey, n_in, output_keys, tuple(compiled), recurrent, zero)


def _connection_error(gkey: object, key: tuple[int, int], n_in: int, nodes: object) -> ValueError:
    i, o = key
    if i < -n_in:
        return _genome_error(
            gkey,
            f"connection {key} reads input {i} but the config has {n_in} inputs "
            f"(keys -1..-{n_in}); is it a genome of the other CPPN population?",
        )
    return _genome_error(gkey, f"connection {key} starts at node {i}, which the genome lacks")


def evaluate_feedforward(program: CompiledGenome, inputs: Sequence[np.ndarray]) -> np.ndarray:
    """Evaluate a feed-forward program at many points: ``inputs[i]`` holds input i at every
    point; the arrays broadcast together (a grid can be given as (1, 1, nx), (1, ny, 1),
    (nz, 1, 1) coordinate arrays, so a node that reads only x is computed once per x).
    Returns an array of shape (num_outputs, *broadcast_shape).

    Equals FeedForwardNetwork.activate point by point (to the rounding of numpy's
    exp/tanh/log/pow); overflow gives +-inf or NaN silently.
    """
    if program.recurrent:
        raise ValueError(f"genome {program.genome_key!r}: program was compiled as recurrent")
    if len(inputs) != program.num_inputs:
        raise ValueError(f"inputs: expected {program.num_inputs} arrays, got {len(inputs)}")
    arrs = [np.asarray(a, dtype=np.float64) for a in inputs]
    shape = np.broadcast_shapes(*(a.shape for a in arrs))
    outs = _feedforward_outputs(program, [a if a.ndim else a.reshape(1) for a in arrs])
    full = shape or (1,)
    return np.stack([np.broadcast_to(o, full) for o in outs]).reshape(len(outs), *shape)


# Arrays up to this size go through the scalar functions (a few Python calls beat a numpy
# twin's several ufunc calls); nodes that read no input are plain Python floats throughout.
_SMALL = 8


def _feedforward_outputs(program: CompiledGenome, arrs: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Output arrays (each shaped by the inputs it depends on; broadcast them to the grid)."""
    values: dict[int, object] = {-(i + 1): a for i, a in enumerate(arrs)}
    one = (1,) * max((a.ndim for a in arrs), default=0)  # shape of an input-independent value
    ndarray = np.ndarray
    with np.errstate(all="ignore"):
        for nd in program.nodes:
            srcs = nd.sources
            if srcs:
                ws = nd.weights
                s = values[srcs[0]] * ws[0]
                for j in range(1, len(srcs)):
                    t = values[srcs[j]] * ws[j]
                    if type(s) is ndarray and type(t) is ndarray and t.shape == s.shape:
                        np.add(s, t, out=s)
                    else:
                        s = s + t
            else:
                s = 0.0
            if type(s) is not ndarray:  # depends on no input: neat's own scalar arithmetic
                values[nd.key] = SCALAR[nd.activation](nd.bias + nd.response * s)
                continue
            if nd.response != 1.0:
                np.multiply(s, nd.response, out=s)
            np.add(s, nd.bias, out=s)
            if s.size <= _SMALL:
                f = SCALAR[nd.activation]
                values[nd.key] = np.array([f(v) for v in s.ravel().tolist()]).reshape(s.shape)
            else:
                values[nd.key] = VECTOR[nd.activation](s)
        outs = []
        for k in program.output_keys:
            v = values[k]
            outs.append(v if type(v) is ndarray else np.full(one, v))
        return outs


# -------------------------------------------------------------------------------------------
# Recurrent programs: generated straight-line Python over floats
# -------------------------------------------------------------------------------------------
# Python >= 3.12 sums floats with compensated summation; neat calls sum(), so do the same there.
_SEQUENTIAL_SUM = sys.version_info < (3, 12)


def _build_runner(program: CompiledGenome) -> Callable[[list[list[float]]], list[tuple[float, ...]]]:
    names: dict[int, str] = {}
    for idx, nd in enumerate(program.nodes):
        names[nd.key] = f"s{idx}"
    ns: dict[str, object] = {"ZERO": 0.0}
    used_inputs: set[int] = set()
    lines_node: list[str] = []
    for idx, nd in enumerate(program.nodes):
        terms = []
        for k, (src, w) in enumerate(zip(nd.sources, nd.weights)):
            wn = f"W{idx}_{k}"
            ns[wn] = w
            if src < 0:
                used_inputs.add(-src - 1)
                terms.append(f"i{-src - 1} * {wn}")
            elif src in names:
                terms.append(f"{names[src]} * {wn}")
            else:  # relevant node without incoming links: neat keeps it at 0.0
                terms.append(f"ZERO * {wn}")
        if _SEQUENTIAL_SUM:
            agg = "(" + " + ".join(["0.0", *terms]) + ")"
        else:
            agg = "sum((" + ", ".join(terms) + ",))"
        ns[f"A{idx}"] = SCALAR[nd.activation]
        ns[f"B{idx}"] = nd.bias
        ns[f"R{idx}"] = nd.response
        lines_node.append(f"        n{idx} = A{idx}(B{idx} + R{idx} * {agg})")
    n = len(program.nodes)
    src = ["def _run(I):"]
    for i in sorted(used_inputs):
        src.append(f"    I{i} = I[{i}]")
    for idx in range(n):
        src.append(f"    s{idx} = 0.0")
    src.append("    out = []")
    src.append("    app = out.append")
    src.append(f"    for t in range(len(I[0])):")
    for i in sorted(used_inputs):
        src.append(f"        i{i} = I{i}[t]")
    src.extend(lines_node)
    if n:
        src.append("        " + ", ".join(f"s{i}" for i in range(n)) + " = "
                   + ", ".join(f"n{i}" for i in range(n)))
    outs = [names.get(k, "ZERO") for k in program.output_keys]
    src.append("        app((" + ", ".join(outs) + ",))")
    src.append("    return out")
    exec(compile("\n".join(src), f"<cppn genome {program.genome_key!r}>", "exec"), ns)
    return ns["_run"]  # type: ignore[return-value]


# Loop bodies for the commonest activations, written out so the cycle loops avoid a Python call
# per query; each is the same expression as neat's (or the authors') function: Python's
# min(b, q) is "q if q < b else b" and max(b, q) is "q if q > b else b", NaN included.
_CLIP60 = ["q = {z}", "q = q if q < 60.0 else 60.0", "q = q if q > -60.0 else -60.0"]
_INLINE: dict[str, list[str]] = {
    "identity": ["{n} = {z}"],
    "abs": ["{n} = abs({z})"],
    "neg_abs": ["{n} = -abs({z})"],
    "sqrt_abs": ["{n} = sqrt(abs({z}))"],
    "neg_sqrt_abs": ["{n} = -sqrt(abs({z}))"],
    "sin": ["q = 5.0 * ({z})", *_CLIP60[1:], "{n} = sin(q)"],
    "sigmoid": ["q = 5.0 * ({z})", *_CLIP60[1:], "{n} = 1.0 / (1.0 + exp(-q))"],
    "tanh": ["q = 2.5 * ({z})", *_CLIP60[1:], "{n} = tanh(q)"],
    "clamped": ["q = {z}", "q = q if q < 1.0 else 1.0", "{n} = q if q > -1.0 else -1.0"],
    "relu": ["q = {z}", "{n} = q if q > 0.0 else 0.0"],
}
_LOOP_GLOBALS = {"sin": math.sin, "exp": math.exp, "tanh": math.tanh, "sqrt": math.sqrt}


@lru_cache(maxsize=4096)
def _compile_loop(source: str) -> object:
    """Compiled code of a generated cycle loop; constants live in the namespace, so genomes of
    the same shape share the code."""
    return compile(source, "<cppn cycle loop>", "exec")


def _sccs(program: CompiledGenome) -> list[list[CompiledNode]]:
    """Strongly connected components of the evaluated nodes, sources before consumers."""
    by_key = {nd.key: nd for nd in program.nodes}
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    comps: list[list[CompiledNode]] = []

    def visit(k: int) -> None:
        index[k] = low[k] = len(index)
        stack.append(k)
        on_stack.add(k)
        # edges point from a node to the nodes it reads (its dependencies)
        for src in by_key[k].sources:
            if src not in by_key:
                continue
            if src not in index:
                visit(src)
                low[k] = min(low[k], low[src])
            elif src in on_stack:
                low[k] = min(low[k], index[src])
        if low[k] == index[k]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(by_key[w])
                if w == k:
                    break
            comps.append(sorted(comp, key=lambda nd: nd.key))

    for nd in program.nodes:
        if nd.key not in index:
            visit(nd.key)
    return comps  # dependencies are emitted first


def _run_recurrent_scc(program: CompiledGenome, arr: np.ndarray) -> np.ndarray:
    """Exact recurrent evaluation, vectorised over time wherever no cycle forces a loop.

    A node outside any cycle depends only on inputs of the same query and on other nodes'
    values one query earlier, all known once the components it reads are done: its sums are
    numpy operations over all T queries (same operations, same order as neat's), its activation
    the exact array form (``activations.EXACT``: the same libm calls). Only the
    nodes of a cycle run a generated Python loop over the queries, with every term from outside
    the cycle precomputed. Requires left-to-right float summation (Python < 3.12).
    """
    T = arr.shape[0]
    zeros = np.zeros(T)
    series: dict[int, np.ndarray] = {-(i + 1): np.ascontiguousarray(arr[:, i]) for i in range(arr.shape[1])}
    for k in program.zero_nodes:
        series[k] = zeros
    delayed_cache: dict[int, np.ndarray] = {}

    def source(key: int) -> np.ndarray:
        """What a link from ``key`` reads at each query: inputs now, nodes one query earlier."""
        if key < 0:
            return series[key]
        d = delayed_cache.get(key)
        if d is None:
            d = np.empty(T)
            d[0] = 0.0
            d[1:] = series[key][:-1]
            delayed_cache[key] = d
        return d

    for comp in _sccs(program):
        members = {nd.key for nd in comp}
        if len(comp) == 1 and comp[0].key not in comp[0].sources:
            nd = comp[0]
            s = np.zeros(T)  # 0.0 + t0 + t1 + ... as Python's sum over floats
            for src, w in zip(nd.sources, nd.weights):
                s += source(src) * w
            z = nd.bias + nd.response * s
            series[nd.key] = EXACT[nd.activation](z)
            continue
        ns: dict[str, object] = {}
        cols: list[str] = []
        lines: list[str] = []
        names = {nd.key: f"s{j}" for j, nd in enumerate(comp)}
        for j, nd in enumerate(comp):
            pairs = list(zip(nd.sources, nd.weights))
            k0 = 0
            while k0 < len(pairs) and pairs[k0][0] not in members:
                k0 += 1
            if k0:
                pre = np.zeros(T)
                for src, w in pairs[:k0]:
                    pre += source(src) * w
                ns[f"P{j}"] = pre.tolist()
                cols.append(f"P{j}")
                expr = f"p{j}"
            else:
                expr = "0.0"
            for k, (src, w) in enumerate(pairs[k0:], start=k0):
                if src in members:
                    ns[f"W{j}_{k}"] = w
                    expr += f" + {names[src]} * W{j}_{k}"
                else:
                    ns[f"E{j}_{k}"] = (source(src) * w).tolist()
                    cols.append(f"E{j}_{k}")
                    expr += f" + e{j}_{k}"
            ns[f"B{j}"] = nd.bias
            ns[f"R{j}"] = nd.response
            z = f"B{j} + R{j} * ({expr})"
            template = _INLINE.get(nd.activation)
            if template is None:
                ns[f"A{j}"] = SCALAR[nd.activation]
                lines.append(f"        n{j} = A{j}({z})")
            else:
                lines += ["        " + ln.format(z=z, n=f"n{j}") for ln in template]
        n = len(comp)
        ns.update(_LOOP_GLOBALS)
        params = sorted(ns)
        code = [f"def _loop(T, {', '.join(params)}):"]
        code += [f"    s{j} = 0.0" for j in range(n)]
        code += [f"    o{j} = []" for j in range(n)]
        code += [f"    a{j} = o{j}.append" for j in range(n)]
        if cols:
            code.append(f"    for {', '.join(c.lower() for c in cols)}, in zip({', '.join(cols)}):")
        else:
            code.append("    for _ in range(T):")
        code += lines
        code.append("        " + ", ".join(f"s{j}" for j in range(n)) + " = "
                    + ", ".join(f"n{j}" for j in range(n)))
        code += [f"        a{j}(s{j})" for j in range(n)]
        code.append("    return " + ", ".join(f"o{j}" for j in range(n)) + ",")
        env: dict[str, object] = {}
        exec(_compile_loop("\n".join(code)), env)
        outs = env["_loop"](T, *[ns[p] for p in params])  # type: ignore[operator]
        for nd, o in zip(comp, outs):
            series[nd.key] = np.array(o, dtype=np.float64)

    out = np.empty((T, len(program.output_keys)))
    for j, k in enumerate(program.output_keys):
        out[:, j] = series.get(k, zeros)
    return out


def run_recurrent(program: CompiledGenome, inputs: np.ndarray) -> np.ndarray:
    """Query a recurrent program once per row of ``inputs`` (shape (T, num_inputs)), in order,
    from a zero state, carrying the state between queries. Returns (T, num_outputs) float64.

    Bit-identical to calling RecurrentNetwork.activate on the rows in order (square/cube
    overflow gives inf instead of raising). Runs natively when ``native.to_native`` accepts the
    program, in Python otherwise (other activations; Python >= 3.12's compensated sum).
    """
    if not program.recurrent:
        raise ValueError(f"genome {program.genome_key!r}: program was compiled as feed-forward")
    arr = np.asarray(inputs, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != program.num_inputs:
        raise ValueError(
            f"inputs: expected shape (T, {program.num_inputs}), got {arr.shape}"
        )
    native = to_native(program)
    if native is not None:
        return _cppn.recurrent_rows(native, np.ascontiguousarray(arr))
    return _run_recurrent_python(program, arr)


def _run_recurrent_python(program: CompiledGenome, arr: np.ndarray) -> np.ndarray:
    """run_recurrent in Python (numpy over time where no cycle forces a loop, see above)."""
    if arr.shape[0] == 0:
        return np.empty((0, len(program.output_keys)))
    if _SEQUENTIAL_SUM:
        with np.errstate(all="ignore"):
            return _run_recurrent_scc(program, arr)
    return _run_recurrent_straight(program, arr)


def _run_recurrent_straight(program: CompiledGenome, arr: np.ndarray) -> np.ndarray:
    """Exact recurrent evaluation as one generated loop over all nodes (any Python version)."""
    cols = [arr[:, i].tolist() for i in range(arr.shape[1])]
    return np.array(_build_runner(program)(cols), dtype=np.float64).reshape(len(arr), -1)

