"""Compiled numerics: numba's options, vector intrinsics, the book's formulas, random streams."""
