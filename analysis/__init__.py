"""Readers and analyses of viscocrack runs: crack tips, velocities, stress, energy."""
