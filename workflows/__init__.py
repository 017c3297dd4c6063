"""Lattices, decks, running LAMMPS, sweeps and the command line of viscocrack."""

from .launch import open_lammps, plugin_dir, plugin_path

__all__ = ["open_lammps", "plugin_dir", "plugin_path"]
