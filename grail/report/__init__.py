"""Figures and per-run reports."""
