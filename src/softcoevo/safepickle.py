"""Loading the project's own pickles (``checkpoint.pkl``, ``genomes.pkl``) without running code from them.

Plain ``pickle.load`` builds whatever a file names, so a crafted file runs any function on load (its
``__reduce__`` can name ``os.system``). Run directories are shared between people and machines, so the
loader here builds only the classes a softcoevo file can hold: neat-python's genome, gene, species and
config types, numpy arrays, our AFPO individual and plain builtins. Anything else stops the load before
it is built, with an error naming the file and the refused name. docs/architecture.md says what is
trusted in a run directory.
"""

from __future__ import annotations

import io
import pickle
from pathlib import Path
from typing import Any

ALLOWED: frozenset[tuple[str, str]] = frozenset({
    # builtins that pickle references by name (inf/nan floats, sets)
    ("builtins", "float"), ("builtins", "int"), ("builtins", "complex"), ("builtins", "set"),
    ("builtins", "frozenset"), ("builtins", "bytearray"), ("builtins", "slice"), ("builtins", "range"),
    ("collections", "OrderedDict"), ("collections", "defaultdict"), ("itertools", "count"),
    # numpy arrays and scalars (numpy 1.x and 2.x module names)
    ("numpy", "dtype"), ("numpy", "ndarray"),
    ("numpy._core.numeric", "_frombuffer"), ("numpy.core.numeric", "_frombuffer"),
    ("numpy._core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "scalar"), ("numpy.core.multiarray", "scalar"),
    # neat-python: genomes, genes, populations' bookkeeping and their configs
    ("neat.genome", "DefaultGenome"), ("neat.genome", "DefaultGenomeConfig"),
    ("neat.genes", "DefaultNodeGene"), ("neat.genes", "DefaultConnectionGene"),
    ("neat.config", "ConfigParameter"), ("neat.config", "DefaultClassConfig"),
    ("neat.innovation", "InnovationTracker"), ("neat.reporting", "ReporterSet"),
    ("neat.species", "DefaultSpeciesSet"), ("neat.species", "Species"), ("neat.species", "GenomeDistanceCache"),
    ("neat.stagnation", "DefaultStagnation"), ("neat.reproduction", "DefaultReproduction"),
    ("neat.activations", "ActivationFunctionSet"), ("neat.aggregations", "AggregationFunctionSet"),
    # ours
    ("softcoevo.afpo.loop", "Individual"),
})
"""Every (module, name) a softcoevo pickle may refer to."""


class UnsafePickleError(ValueError):
    """A pickle names something outside :data:`ALLOWED`; nothing of it was built."""


class _Restricted(pickle.Unpickler):
    def __init__(self, data: bytes, source: str) -> None:
        super().__init__(io.BytesIO(data))
        self.source = source

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in ALLOWED:
            raise UnsafePickleError(
                f"{self.source}: refers to {module}.{name}, which no softcoevo file holds; refusing to load it "
                "(the file may have been crafted to run code). Delete it to start the run afresh."
            )
        return super().find_class(module, name)


def load(path: str | Path) -> Any:
    """Unpickle ``path`` building only :data:`ALLOWED` classes; ValueError naming the file otherwise."""
    path = Path(path)
    data = path.read_bytes()
    try:
        return _Restricted(data, str(path)).load()
    except UnsafePickleError:
        raise
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError, TypeError, ValueError) as exc:
        raise ValueError(
            f"{path}: not a readable softcoevo pickle ({type(exc).__name__}: {exc}); it may be truncated or "
            "from another program: delete it to start the run afresh"
        ) from None
