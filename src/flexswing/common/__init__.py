"""Helpers without physics that every layer may use: numerics (NaN to null, roots, line fits) and files (atomic writes, located file errors)."""
