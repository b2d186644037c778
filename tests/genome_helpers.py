"""Hand-built NEAT genomes shared by the encoding tests (not a test module)."""

from __future__ import annotations

import neat


def hand_genome(key, nodes, conns):
    """Hand-built genome: nodes {key: (activation, bias)}, conns [(in, out, weight[, enabled])] (enabled by default)."""
    g = neat.DefaultGenome(key)
    for k, (act, bias) in nodes.items():
        ng = neat.genes.DefaultNodeGene(k)
        ng.activation, ng.aggregation, ng.bias, ng.response = act, "sum", bias, 1.0
        g.nodes[k] = ng
    for n, (i, o, w, *en) in enumerate(conns):
        cg = neat.genes.DefaultConnectionGene((i, o), innovation=n)
        cg.weight, cg.enabled = w, (en[0] if en else True)
        g.connections[(i, o)] = cg
    return g
