"""Run output: state.h5 (collective parallel HDF5), state.xdmf (ParaView), probes.csv."""
from .hdf5 import StateFile
from .probes import ProbeTable
from .xdmf import write_xdmf

__all__ = ["StateFile", "ProbeTable", "write_xdmf"]
