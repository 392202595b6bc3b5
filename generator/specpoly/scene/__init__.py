"""Scenes: the native JSON format, Mitsuba XML import, shapes, meshes and built-in scenes."""
