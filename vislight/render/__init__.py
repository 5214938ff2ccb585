"""Rendering with VTK: shading actors, meshes, image files, cameras, scene views, off-screen
renderers."""
