"""Age-Fitness Pareto Optimisation baseline: (morphology, controller) genome pairs as one individual.

Modules: ``pareto`` (front-by-front selection), ``loop`` (the generational run).
"""
