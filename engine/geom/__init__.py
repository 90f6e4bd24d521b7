"""Curves for hw2: cubic Bezier splines, arc-length tables and ease (speed) curves."""
