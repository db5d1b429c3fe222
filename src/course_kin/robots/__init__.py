"""Robots described as data (kinematic schemes) for the generic chain code."""
