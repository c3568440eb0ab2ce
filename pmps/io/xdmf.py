"""state.xdmf: an XDMF 3 index of state.h5 so ParaView (Xdmf3 reader) opens the run.

Written by rank 0 after every frame, listing all frames so far, so the index is valid
whenever the run stops.  The form is the one both VTK's vtkXdmfReader and meshio's
TimeSeriesReader read: each frame a Uniform grid whose Polyvertex topology has its
connectivity (0..N-1, /connectivity/N of state.h5) as a DataItem.  meshio takes the mesh
of the first frame only, so the positions are an attribute of every frame too.
"""
from __future__ import annotations

import os
from xml.sax.saxutils import quoteattr

ATTRS = (("position", "Vector", "Float", 8), ("pressure", "Scalar", "Float", 8), ("velocity", "Vector", "Float", 8),
         ("kind", "Scalar", "Int", 1), ("id", "Scalar", "Int", 8), ("surface", "Scalar", "UChar", 1),
         ("wall", "Scalar", "Int", 4))


def write_xdmf(path, h5name, frames, dim):
    """frames: (group name, time, step, N, datasets) tuples of state.h5 (StateFile.frames);
    each frame lists the attributes it holds (older frames have no wall)."""
    geom = "XY" if dim == 2 else "XYZ"
    out = ['<?xml version="1.0" ?>', '<Xdmf Version="3.0">', '<Domain>',
           '<Grid Name="particles" GridType="Collection" CollectionType="Temporal">']
    for name, t, step, n, datasets in frames:
        base = f"{h5name}:/frames/{name}"
        out.append(f'<Grid Name={quoteattr("step " + str(step))} GridType="Uniform">')
        out.append(f'<Time Value="{t!r}"/>')
        out.append(f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1">'
                   f'<DataItem Dimensions="{n} 1" NumberType="Int" Precision="8" '
                   f'Format="HDF">{h5name}:/connectivity/{n}</DataItem></Topology>')
        out.append(f'<Geometry GeometryType="{geom}">')
        out.append(f'<DataItem Dimensions="{n} {dim}" NumberType="Float" Precision="8" '
                   f'Format="HDF">{base}/position</DataItem></Geometry>')
        for key, atype, ntype, prec in ATTRS:
            if key not in datasets:
                continue
            dims = f"{n} {dim}" if atype == "Vector" else f"{n}"
            out.append(f'<Attribute Name="{key}" AttributeType="{atype}" Center="Node">'
                       f'<DataItem Dimensions="{dims}" NumberType="{ntype}" Precision="{prec}" '
                       f'Format="HDF">{base}/{key}</DataItem></Attribute>')
        out.append('</Grid>')
    out += ['</Grid>', '</Domain>', '</Xdmf>', '']
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(out))
    os.replace(tmp, path)
