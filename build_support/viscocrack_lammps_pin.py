"""scikit-build-core dynamic-metadata provider: which PyPI ``lammps`` wheel the plugin
is compiled against, and the runtime pin to that same wheel.

The plugin is compiled against the headers of one LAMMPS and refuses to register in
any other, so the wheel it was built with must be the one installed with it.  Pick it
at install time with one variable (default: the version tested most)::

    VISCOCRACK_LAMMPS=2024.8.29.3.0 pip install .
    VISCOCRACK_LAMMPS=">=2023.8.2"  pip install . --build-constraint c.txt   # pip >= 25.3

The build environment gets ``lammps<spec>`` (a bare version means ``==``), and the
wheel's ``Requires-Dist`` pins ``lammps==`` the version that was really installed in
the build environment, whatever resolved it.
"""
from __future__ import annotations

import os

DEFAULT = "2025.7.22.4.0"
# LAMMPS wheels this source has been built and tested against
SUPPORTED = ("2023.8.2.3.1", "2024.8.29.3.0", "2025.7.22.4.0")


def _spec() -> str:
    spec = os.environ.get("VISCOCRACK_LAMMPS", "").strip() or DEFAULT
    return spec if spec[0] in "<>=!~" else f"=={spec}"


def get_requires_for_dynamic_metadata(settings=None) -> list[str]:
    return [f"lammps{_spec()}", "mpich>=4,<6"]


def dynamic_metadata(field, settings=None, project=None):
    if field != "dependencies":
        raise RuntimeError(f"viscocrack_lammps_pin provides 'dependencies', not {field!r}")
    from importlib import metadata

    try:
        built = metadata.version("lammps")
    except metadata.PackageNotFoundError:  # metadata without a build env (rare)
        built = None
    pin = f"lammps=={built}" if built else f"lammps{_spec()}"
    base = list((settings or {}).get("base", []))
    return [pin] + base
