"""The 3D view of a run (a viser page served from its own process), recordings of it, and the
worst episode's plot; see docs/viewer.md."""
