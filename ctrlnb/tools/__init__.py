"""Maintenance tools for the course repository (not needed by students)."""
