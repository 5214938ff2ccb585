"""Shader composition: effect sets and shader keys, GLSL, the NumPy shading equation."""
