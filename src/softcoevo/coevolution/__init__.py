"""Cooperative coevolution of SAM (morphology) and controller NEAT populations.

Modules: ``collaborators`` (NF/NW/NFW/NR choice), ``aggregation`` (collaborator results -> fitness),
``neatpop`` (neat-python driven step by step, checkpointable), ``loop`` (the round-robin run).
"""

STRATEGIES: tuple[str, ...] = ("NF", "NW", "NFW", "NR")
"""The collaborator strategies (``collaborators`` implements them). Here, in a package that imports nothing, so that
`softcoevo coevolve --help` lists them without loading numpy."""
