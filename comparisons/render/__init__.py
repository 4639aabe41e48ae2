"""Offscreen pictures of finished runs: frames, montages and movies (pyvista/VTK through EGL).

A render reads what ``taperchain run --out`` wrote and never reruns a simulation:

| module | concept |
|---|---|
| ``xdmf.py`` | the FEM field files (``fields.xdmf`` + ``.h5``) read with h5py: mesh, times, arrays (no DOLFINx) |
| ``fields.py`` | FEM frames: deformed spheres coloured by a field; side view, 3-D cut-away, revolved axisymmetric |
| ``chain.py`` | discrete frames: spheres at their positions coloured by speed or force |
| ``frame.py`` | one frame of either kind drawn on a plotter with a fixed colour range, colour bar and time stamp |
| ``montage.py`` | frames at chosen times stacked in one picture (seed Fig. 4.5) |
| ``movie.py`` | GIF and MP4 animations |
| ``source.py`` | which of the above a run folder holds |

The chain axis is drawn along the picture's x axis in every view.
"""
