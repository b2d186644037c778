"""The output-relevant network of a neat-python genome, read and checked in Python.

``compile_genome`` reads a genome the way neat-python's ``FeedForwardNetwork.create`` (or
``RecurrentNetwork.create``) does and keeps the nodes that can influence an output: topologically
ordered for feed-forward programs, every node with an enabled incoming link for recurrent ones. It
is the Python counterpart of the native reader (src/cppn/genome.cpp): when the native reader
rejects a genome, this one says why (a ValueError naming the genome key), and it rejects cyclic
genomes in feed-forward mode, where neat's network would silently return 0.0 behind the cycle.

Only the ``sum`` aggregation is supported (the study's configs use nothing else).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

__all__ = ["CompiledGenome", "CompiledNode", "compile_genome"]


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
    the config (wrong input or output counts, dangling connections, an activation the config does
    not register, an aggregation other than ``sum``).
    """
    try:
        gkey, nodes, connections = genome.key, genome.nodes, genome.connections  # type: ignore[attr-defined]
    except AttributeError:
        raise TypeError(f"genome must be a neat DefaultGenome, got {type(genome).__name__}") from None
    try:
        n_in = int(genome_config.num_inputs)  # type: ignore[attr-defined]
        n_out = int(genome_config.num_outputs)  # type: ignore[attr-defined]
        registered = genome_config.activation_defs  # type: ignore[attr-defined]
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
        if not registered.is_valid(act) or ng.aggregation != "sum":
            if not registered.is_valid(act):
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
