"""The scene document: objects, lights, material, camera and the app's views (no VTK, no Qt)."""
