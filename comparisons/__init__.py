"""Comparisons: the seed's figures regenerated (figures.py) and cross-model checks."""
