"""Reading snapshot files back with real readers: VTK's XML PolyData reader
(the one ParaView uses for .vtp), the .pvd collection as ParaView reads it
(an XML list of datasets by time step and part), and ASE's LAMMPS text-dump
reader (the format OVITO reads)."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ElementTree

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def read_vtp(path: str):
    """The vtkPolyData in ``path``; fails on a file VTK cannot read."""
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0, f"VTK could not read {path}"
    data = reader.GetOutput()
    assert data.GetNumberOfPoints() > 0, f"{path}: no points"
    return data


def point_array(data, name: str) -> np.ndarray:
    array = data.GetPointData().GetArray(name)
    assert array is not None, f"no point array {name}"
    return vtk_to_numpy(array)


def cell_array(data, name: str) -> np.ndarray:
    array = data.GetCellData().GetArray(name)
    assert array is not None, f"no cell array {name}"
    return vtk_to_numpy(array)


def time_value(data) -> float:
    return float(vtk_to_numpy(data.GetFieldData().GetArray("TimeValue"))[0])


def points(data) -> np.ndarray:
    return vtk_to_numpy(data.GetPoints().GetData())


def read_pvd(path: str) -> list[tuple[float, int, object]]:
    """(time step, part, vtkPolyData) of every dataset a .pvd lists."""
    root = ElementTree.parse(path).getroot()
    assert root.get("type") == "Collection"
    folder = os.path.dirname(path)
    return [(float(d.get("timestep")), int(d.get("part")), read_vtp(os.path.join(folder, d.get("file"))))
            for d in root.iter("DataSet")]


def read_lammps(path: str) -> list:
    """Every frame of a LAMMPS text dump, as ASE reads it (positions in the
    file's units, atoms sorted by id)."""
    import ase.io

    frames = ase.io.read(str(path), format="lammps-dump-text", index=":")
    assert frames, f"ASE read no frame from {path}"
    return frames


def read_lammps_local(path: str) -> list[np.ndarray]:
    """The entries of each frame of a LAMMPS "dump local" (OVITO's bonds):
    the layout LAMMPS writes, checked line by line."""
    frames = []
    with open(path) as file:
        lines = file.read().splitlines()
    k = 0
    while k < len(lines):
        assert lines[k] == "ITEM: TIMESTEP", lines[k]
        int(lines[k + 1])
        assert lines[k + 2] == "ITEM: NUMBER OF ENTRIES"
        count = int(lines[k + 3])
        assert lines[k + 4].startswith("ITEM: BOX BOUNDS")
        assert lines[k + 8].startswith("ITEM: ENTRIES index id1 id2 normal_force")
        rows = np.array([[float(v) for v in line.split()] for line in lines[k + 9:k + 9 + count]]).reshape(-1, 4)
        frames.append(rows)
        k += 9 + count
    return frames
