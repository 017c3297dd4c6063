"""Print the PyPI lammps wheel's header folder, its version and the MPICH header
folder, one per line, without importing lammps (that needs libmpi at import time)."""
import importlib.metadata as md
import importlib.util
import pathlib
import sys

spec = importlib.util.find_spec("lammps")
if spec is None or not spec.submodule_search_locations:
    sys.exit("the Python package 'lammps' is not installed for " + sys.executable)
root = pathlib.Path(list(spec.submodule_search_locations)[0])
inc = root / "include" / "lammps"
if not (inc / "bond.h").is_file():
    sys.exit(f"no LAMMPS headers in {inc}")
try:
    mpich = md.distribution("mpich")
except md.PackageNotFoundError:
    sys.exit("the Python package 'mpich' (MPI headers the wheel was built with) is not installed")
mpi_h = [f for f in (mpich.files or []) if f.name == "mpi.h"]
if not mpi_h:
    sys.exit("the mpich package has no mpi.h")
print(inc)
print(md.version("lammps"))
print(pathlib.Path(mpich.locate_file(mpi_h[0])).resolve().parent)
