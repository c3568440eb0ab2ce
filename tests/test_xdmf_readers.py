"""state.xdmf opens in real XDMF readers: meshio's TimeSeriesReader (which refused the
Polyvertex topology without a DataItem) and VTK's vtkXdmfReader (ParaView's), each
skipped when not installed.  Every frame's positions and fields read back as state.h5
holds them; a run directory written before /connectivity (or /wall) existed gets it on
restart, and its index names only the datasets each frame holds."""
import h5py
import numpy as np
import pytest

from helpers import small_tank
from pmps.case import from_dict
from pmps.io.hdf5 import read_frames
from pmps.run import Run


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("xdmf") / "run"
    raw = small_tank(l0=0.02, width=0.2, depth=0.1, end=0.02, preset="improved")
    raw["output"]["interval"] = 0.01
    Run(from_dict(raw), str(out), quiet=True).run()
    return out


def test_meshio_reads_every_frame(run_dir):
    meshio = pytest.importorskip("meshio")
    frames = read_frames(run_dir / "state.h5")
    with meshio.xdmf.TimeSeriesReader(str(run_dir / "state.xdmf")) as r:
        points, cells = r.read_points_cells()
        n = len(frames[0]["id"])
        assert np.array_equal(points, frames[0]["position"])
        assert [c.type for c in cells] == ["vertex"]
        assert np.array_equal(cells[0].data.ravel(), np.arange(n))
        assert r.num_steps == len(frames) == 3
        for k, f in enumerate(frames):
            t, point_data, _ = r.read_data(k)
            assert t == f["time"]
            for key in ("position", "velocity", "pressure", "kind", "id", "surface", "wall"):
                assert np.array_equal(point_data[key], f[key]), key


def test_vtk_reads_every_frame(run_dir):
    pytest.importorskip("vtkmodules.vtkIOXdmf2")
    from vtkmodules.vtkIOXdmf2 import vtkXdmfReader
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
    from vtkmodules.util.numpy_support import vtk_to_numpy
    frames = read_frames(run_dir / "state.h5")
    r = vtkXdmfReader()
    r.SetFileName(str(run_dir / "state.xdmf"))
    r.UpdateInformation()
    times = r.GetOutputInformation(0).Get(sddp.TIME_STEPS())
    assert list(times) == [f["time"] for f in frames]
    for t, f in zip(times, frames):
        r.UpdateTimeStep(t)
        grid = r.GetOutputDataObject(0)
        assert grid.GetNumberOfCells() == grid.GetNumberOfPoints() == len(f["id"])
        assert np.allclose(vtk_to_numpy(grid.GetPoints().GetData())[:, :2], f["position"])
        assert np.array_equal(vtk_to_numpy(grid.GetPointData().GetArray("pressure")),
                              f["pressure"])


def _hdf_paths(xdmf):
    """The (frame group, dataset) pairs state.xdmf points into, per frame in order."""
    import xml.etree.ElementTree as ET
    out = []
    for grid in ET.parse(xdmf).getroot().iter("Grid"):
        if grid.get("GridType") == "Uniform":
            out.append([d.text.split(":", 1)[1] for d in grid.iter("DataItem")])
    return out


def test_the_index_names_every_dataset_and_only_those(run_dir):
    with h5py.File(run_dir / "state.h5", "r") as f:
        for paths in _hdf_paths(run_dir / "state.xdmf"):
            assert all(p in f for p in paths), paths
            frame = paths[1].rsplit("/", 1)[0]
            assert {p.rsplit("/", 1)[1] for p in paths[1:]} == set(f[frame]), frame


def test_a_restart_adds_the_connectivity_an_older_file_lacks(tmp_path):
    raw = small_tank(l0=0.02, width=0.2, depth=0.1, end=0.01, preset="improved")
    out = tmp_path / "run"
    Run(from_dict(raw), str(out), quiet=True).run()
    with h5py.File(out / "state.h5", "r+") as f:
        del f["connectivity"]                      # as written before it existed
        for g in f["frames"].values():
            del g["wall"]                          # so was /wall
    raw["time"]["end"] = 0.02
    Run(from_dict(raw), str(out), quiet=True, restart=True).run()
    with h5py.File(out / "state.h5", "r") as f:
        n = {int(f["frames"][g]["id"].shape[0]) for g in f["frames"]}
        assert set(f["connectivity"]) == {str(k) for k in n}
        for k in n:
            assert np.array_equal(f["connectivity"][str(k)][:, 0], np.arange(k))
        # the index points at what each frame holds: the old frames without wall
        listed = _hdf_paths(out / "state.xdmf")
        assert [any(p.endswith("/wall") for p in ps) for ps in listed] == [False, False, True]
        for paths in listed:
            assert all(p in f for p in paths), paths
