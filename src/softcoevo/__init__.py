"""softcoevo: coevolution of soft-actuator voxel morphologies and their controllers."""

__version__ = "0.1.0"
