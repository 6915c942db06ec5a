"""Satellite model: parameters, flexible panel, assembly of the Exudyn system."""
