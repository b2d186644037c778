"""Cooperative coevolution of SAM (morphology) and controller NEAT populations.

Modules: ``collaborators`` (NF/NW/NFW/NR choice), ``aggregation`` (collaborator results -> fitness),
``neatpop`` (neat-python driven step by step, checkpointable), ``loop`` (the round-robin run).
"""
