"""Shader composition: effect sets and the shader key, GLSL composition, the NumPy shading equation."""
