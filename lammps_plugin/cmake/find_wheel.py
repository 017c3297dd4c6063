"""Print what the plugin build needs from the PyPI ``lammps`` wheel, one item per line:
its header folder, its version, the MPICH header folder and the C++ string ABI of its
liblammps (1: std::__cxx11, 0: the old one), without importing lammps (that needs
libmpi at import time).  Called by LammpsWheel.cmake."""
import importlib.metadata as md
import importlib.util
import mmap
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

# wheels up to 2024.8.29 were built on manylinux2014 with _GLIBCXX_USE_CXX11_ABI=0, 2025.7.22
# with the new ABI: a plugin built with the other one misses symbols at dlopen time
lib = next((p for p in (root / "liblammps.so", *sorted(root.glob("liblammps*.so*"))) if p.is_file()),
           None)
if lib is None:
    sys.exit(f"no liblammps.so in {root}")
with open(lib, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as m:
    if m.find(b"_ZN9LAMMPS_NS5utils8strmatchERKNSt7__cxx11") >= 0:
        abi = 1
    elif m.find(b"_ZN9LAMMPS_NS5utils8strmatchERKSs") >= 0:
        abi = 0
    else:
        sys.exit(f"cannot tell the C++ string ABI of {lib}")

print(inc)
print(md.version("lammps"))
print(pathlib.Path(mpich.locate_file(mpi_h[0])).resolve().parent)
print(abi)
