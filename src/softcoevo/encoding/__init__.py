"""CPPN encodings: NEAT configs, activations and the body decoders (native, with neat's networks as fallback).

``decode_morphology(genome, config, mode)`` -> materials uint8 (20, 8, 8) [x, y, z];
``decode_controller(genome, config, materials, mode)`` -> phase offsets float64 (20, 8, 8).
``mode`` is ``"feedforward"`` (stateless) or ``"authors"`` (RecurrentNetwork
semantics and scan order of the authors' code).
"""

from .activations import SCALAR, register_activations
from .network import CompiledGenome, compile_genome
from .decode import (
    MODES,
    PHASE_CLAMP,
    decode_controller,
    decode_controllers,
    decode_morphologies,
    decode_morphology,
    materials_from_outputs,
    offsets_from_outputs,
    query_sites,
)
from .neatconfig import load_neat_config

__all__ = [
    "MODES",
    "PHASE_CLAMP",
    "SCALAR",
    "CompiledGenome",
    "compile_genome",
    "decode_controller",
    "decode_controllers",
    "decode_morphologies",
    "decode_morphology",
    "load_neat_config",
    "materials_from_outputs",
    "offsets_from_outputs",
    "query_sites",
    "register_activations",
]
